# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # NAO in DART: unknown ramps, nominal vs robust
#
# Stand-alone dashboard (serve with `voila notebooks/dashboards/dart_ramps.ipynb`).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.dart_dashboard import DartComparison

dashboard = DartComparison("ramps", duration=3.0 if TEST_MODE else 10.0)
dashboard.widget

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
# # ZMP restriction, robust region (21), Props. 1-2
#
# Stand-alone dashboard (serve with `voila notebooks/dashboards/restriction.ipynb`).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.restriction_dashboard import RestrictionDashboard

dashboard = RestrictionDashboard(duration=4.0 if TEST_MODE else 5.0)
dashboard.widget

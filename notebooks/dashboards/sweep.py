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
# # Props. 1-2 put to the test
#
# Stand-alone dashboard (serve with `voila notebooks/dashboards/sweep.ipynb`).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.sweep_dashboard import SweepDashboard

small = {"seeds": 1, "dm_factors": (0.5, 2.0), "r_factors": (0.0, 1.0), "duration": 3.0}
dashboard = SweepDashboard(**(small if TEST_MODE else {}))
dashboard.widget

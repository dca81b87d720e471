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
# # The LIP and its divergent component (Eqs. 1-3)
#
# Stand-alone dashboard (serve with `voila notebooks/dashboards/lip.ipynb`).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.lip_dashboard import LipDashboard

dashboard = LipDashboard()
dashboard.widget

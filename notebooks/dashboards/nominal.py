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
# # Nominal IS-MPC (Eqs. 4-8)
#
# Stand-alone dashboard (serve with `voila notebooks/dashboards/nominal.ipynb`).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.nominal_dashboard import NominalDashboard

dashboard = NominalDashboard(duration=4.0 if TEST_MODE else 6.0)
dashboard.widget

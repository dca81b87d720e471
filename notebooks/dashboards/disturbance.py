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
# # Disturbances (11)-(12) and the robust stability constraint (15)
#
# Stand-alone dashboard (serve with `voila notebooks/dashboards/disturbance.ipynb`).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.disturbance_dashboard import DisturbanceDashboard

dashboard = DisturbanceDashboard(duration=4.5 if TEST_MODE else 6.0)
dashboard.widget

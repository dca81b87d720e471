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
# # Push the NAO yourself: live DART walk, nominal and robust IS-MPC
#
# Stand-alone dashboard (serve with `voila notebooks/dashboards/dart_live.ipynb`). Press
# **walk**, then **push left / right / forward**.

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.dart_live import DartLive

live = DartLive("both", duration=12.0)
if TEST_MODE:
    live.walk_for(0.5)
live.widget

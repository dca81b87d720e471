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
# # 01 · The LIP and its divergent component (Eqs. 1–3)
#
# *Robust IS-MPC course — Smaldone, Scianca, Modugno, Lanari, Oriolo, "ZMP Constraint
# Restriction for Robust Gait Generation in Humanoids".*
#
# A humanoid's CoM at constant height $\bar z_c$ over a ZMP $x_z$ obeys the
# **Linear Inverted Pendulum** (LIP)
#
# $$\ddot x_c = \eta^2 (x_c - x_z), \qquad \eta = \sqrt{g/\bar z_c}. \tag{1}$$
#
# The ZMP is the input. The change of coordinates
#
# $$x_u = x_c + \dot x_c/\eta \quad (2) \qquad\qquad x_s = x_c - \dot x_c/\eta \quad (3)$$
#
# splits (1) into a **stable** part, $\dot x_s = -\eta (x_s - x_z)$, and an **unstable**
# one, $\dot x_u = \eta (x_u - x_z)$: the *divergent component of motion* (or *capture
# point*). With the ZMP held still, $x_u - x_z$ grows like $e^{\eta t}$: unless the ZMP is
# put exactly on $x_u$, the CoM runs away from it. Keeping $x_u$ bounded is what the
# **stability constraint** of IS-MPC (notebook 02) is for.

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"  # CI: shorter runs, same code

# %matplotlib widget

# %%
from ismpc_edu.core.lip import convergent_component, divergent_component, natural_frequency
from ismpc_edu.core.params import preset

gait = preset("paper")
eta = natural_frequency(gait.com_height)
print(f"paper's NAO: z_c = {gait.com_height} m -> eta = {eta:.3f} 1/s")
x_c, xdot_c = 0.0, 0.1
x_u, x_s = divergent_component(x_c, xdot_c, eta), convergent_component(x_c, xdot_c, eta)
print(f"x_c = {x_c}, xdot_c = {xdot_c}: x_u = {x_u:.4f} m, x_s = {x_s:.4f} m")

# %% [markdown]
# ## Dashboard: the CoM with a still ZMP
#
# Left: $x_c$, $x_u$, $x_s$ and the ZMP against time. Right: the phase plane
# $(x_c - x_z, \dot x_c/\eta)$; the two dashed lines are the eigen-directions.
#
# **Try:** move the ZMP $x_z$ and watch $x_u$ run away to one side or the other;
# press **x_z ← x_u(0)**: the CoM comes to rest on the ZMP (the trajectory slides along
# the line $x_u = x_z$). Raise $z_c$: a taller pendulum (smaller $\eta$) falls more slowly.

# %%
from ismpc_edu.widgets.lip_dashboard import LipDashboard

lip = LipDashboard()
lip.widget

# %% [markdown]
# The dashboard is plain Python: the same buttons and sliders can be driven from code.
# Here the capture button is pressed and the numbers are read back.

# %%
gap_before = lip.last.final_gap
lip.capture.click()
print(f"|x_c(T) - x_z| with the ZMP where it was: {gap_before:.3g} m (the CoM has run "
      f"away: the gap grows as e^(eta t)); with the ZMP on x_u(0): "
      f"{lip.last.final_gap * 1e3:.3f} mm")
# the text's claims on this run: the CoM ran away, and now comes to rest on the ZMP
assert gap_before > 0.1 and lip.last.final_gap < 1e-4

# %% [markdown]
# ## Exercise 1.1 — the divergent component (Eq. 2)
#
# Write `divergent_component(x_c, xdot_c, eta)` (it must work on numbers and on numpy
# arrays), then run the check.

# %%
from ismpc_edu.course.exercises import check_divergent_component, check_doubling_time


def divergent_component_student(x_c, xdot_c, eta):
    # YOUR CODE HERE
    raise NotImplementedError


check_divergent_component(divergent_component_student)

# %% [markdown]
# ## Exercise 1.2 — how fast does the CoM run away?
#
# With the ZMP still, $x_u(t) - x_z = (x_u(0) - x_z)\,e^{\eta t}$. Write
# `doubling_time(eta)`: the time after which $x_u - x_z$ has doubled.

# %%
def doubling_time(eta):
    # YOUR CODE HERE
    raise NotImplementedError


check_doubling_time(doubling_time)

# %% [markdown]
# **Take-away.** Only $x_u$ diverges. IS-MPC (next notebook) chooses the ZMP trajectory so
# that $x_u$ stays consistent with it forever — the boundedness condition (6).

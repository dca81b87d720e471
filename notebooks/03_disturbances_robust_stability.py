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
# # 03 · Disturbances (11)–(12), robust stability constraint (15), leaning
#
# An additive disturbance enters the LIP as $\ddot x_c = \eta^2(x_c - x_z) + w$ (9), so
# $\dot x_u = \eta(x_u - x_z) + w/\eta$ (10). The paper's **class**:
#
# $$w(t) = w_m^k + \Delta w(t),\ |\Delta w| \le \Delta^{max}\ \text{on}\ [t_k, t_{k+1})
# \quad (11) \qquad |w_m^{k+1} - w_m^k| \le \Delta^{max} \quad (12)$$
#
# The mid-range $w_m^k$ is known (in Sect. IV: estimated by an observer); only the range
# amplitude $\Delta^{max}$ of the rest is known (Fig. 1).
#
# **Robust stability constraint.** Replacing the unknown future $w$ in the boundedness
# condition (13) by $w_m^k$ gives (14) and, for the piecewise-linear ZMP,
#
# $$\sum_{i=0}^{C-1} e^{-i\eta\delta}\dot x_z^{k+i} = -\sum_{i=C}^{P-1} e^{-i\eta\delta}
# \dot x_z^{k+i} + \frac{\eta}{1 - e^{-\eta\delta}}\Big(x_u^k - x_z^k +
# \frac{w_m^k}{\eta^2}\Big). \tag{15}$$
#
# It moves the feasibility region by $-w_m/\eta^2$: under a constant push the CoM settles
# at $x_c - x_z = -w_m/\eta^2$, **leaning against the disturbance** (*indirect
# compensation*).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
import numpy as np

from ismpc_edu.core.disturbances import RandomClassDisturbance, check_membership
from ismpc_edu.core.params import preset

gait = preset("paper")
w = RandomClassDisturbance(delta_max=0.08, delta=gait.delta, duration=2.0, seed=3)
t = np.arange(0.0, 2.0, 0.005)
samples = np.array([w.value(x)[0] for x in t])
print(check_membership(t, samples, 0.08, gait.delta, w_m=np.array([w.midrange(x)[0] for x in t])))
print("a 0.71 m/s^2 step (the paper's push) with Delta^max = 0.08:",
      check_membership(t, np.where(t > 1.0, 0.71, 0.0), 0.08, gait.delta))

# %% [markdown]
# The paper's push is *not* a member of the class at its onset: Eq. (12) lets the
# mid-range move by $\Delta^{max} = 0.08$ per $\delta$, the step needs 0.71.
#
# ## Dashboard: the class, and what (15) does with $w_m$
#
# (a) a class member (Fig. 1); (b) a lateral push $w_m$ from $t = 2.5$ s, with nominal
# IS-MPC (7) (dashed) and with (15) (solid, no restriction); (c) $x_u$ against each
# feasibility region; (d) the measured lean against $-w_m/\eta^2$.
#
# **Try:** tick *worst case* and raise $\Delta^{max}$; change the push; switch to the
# observer estimate of $w_m$ (what Sect. IV uses).

# %%
from ismpc_edu.widgets.disturbance_dashboard import DisturbanceDashboard

dist = DisturbanceDashboard(duration=4.5 if TEST_MODE else 6.0)
dist.widget

# %%
s = dist.last
print(f"nominal (7): internally stable = {s.nominal.summary()['internally_stable']}")
print(f"robust (15): internally stable = {s.robust.summary()['internally_stable']}, lean "
      f"{s.lean_robust * 1e3:+.1f} mm vs -w_m/eta^2 = {s.lean_theory * 1e3:+.1f} mm")

# %% [markdown]
# ## Exercise 3.1 — the right-hand side of (15)

# %%
from ismpc_edu.course.exercises import check_lean, check_robust_rhs


def robust_rhs(x_u, x_z, w_m, tail, eta, delta):
    # YOUR CODE HERE
    raise NotImplementedError


check_robust_rhs(robust_rhs)

# %% [markdown]
# ## Exercise 3.2 — how much does the NAO lean?
#
# With $\ddot x_c = 0$ in (9), what is $x_c - x_z$ (in metres) under the paper's push
# $w = 0.71$ m/s² with $z_c = 0.33$ m? Replace `...` by your number.

# %%
my_lean = ...  # metres

check_lean(my_lean)

# %% [markdown]
# **Take-away.** (15) compensates the *known* part $w_m$; the unknown part $\Delta w$ can
# still push $x_u$ out of the region. Restricting the ZMP constraint (next notebook) keeps
# a margin for it.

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
# It moves the feasibility region by $-w_m/\eta^2$.
#
# **What leans, and what (15) changes.** Averaged over a stride, a gait that stays up has
# no mean CoM acceleration, so (9) gives a mean $x_c - x_z = -w/\eta^2$ for *any* gait
# under a constant push $w$: that lean against the disturbance is physics, not (15). What
# (15) changes is *where in the box the ZMP sits*: knowing $w_m$, robust IS-MPC keeps the
# ZMP centred and shifts the CoM away from the feet (*indirect compensation*); nominal
# IS-MPC (7) does not know $w$ and lets the ZMP drift towards the edge of the box — where a
# larger push leaves it no room (the section after the dashboard).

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
step = check_membership(t, np.where(t > 1.0, 0.71, 0.0), 0.08, gait.delta)
print("a 0.71 m/s^2 step (the paper's push) with Delta^max = 0.08:", step)
print(f"its mid-range jumps by {step.max_midrange_jump:.3f} m/s^2 in one interval "
      f"(Eq. (12) allows 0.08), first at t = {step.first_violation_time:g} s")
assert not step.member and step.max_midrange_jump > 0.08  # what the text below says

# %% [markdown]
# The paper's push is *not* a member of the class at its onset: Eq. (12) lets the
# mid-range move by $\Delta^{max} = 0.08$ per $\delta$, and the step's mid-range jumps by
# far more than that (printed above: the 0.71 step is split over two intervals).
#
# ## Dashboard: the class, and what (15) does with $w_m$
#
# (a) a class member (Fig. 1); (b) a lateral push $w$ from $t = 2.5$ s, with nominal
# IS-MPC (7) (dashed) and with (15) (solid, no restriction; it is told $w_m = w$); (c)
# $x_u$ against each feasibility region; (d) the measured mean $x_c - x_z$ against
# $-w/\eta^2$. The status lists where each controller keeps the ZMP in the box.
#
# **Try:** tick *worst case* and raise $\Delta^{max}$ (it changes the class member of
# panel (a) only: the push runs of (b)-(d) take $w_m = w$ and no restriction, so
# $\Delta^{max}$ does not enter them); change the push; switch to the
# observer estimate of $w_m$ (what Sect. IV uses).

# %%
from ismpc_edu.widgets.disturbance_dashboard import DisturbanceDashboard

dist = DisturbanceDashboard(duration=5.0 if TEST_MODE else 6.0)
dist.widget

# %%
from ismpc_edu.widgets.disturbance_dashboard import offset_text

s = dist.last
print(f"nominal (7): internally stable = {s.nominal.summary()['internally_stable']}, "
      f"mean x_c - x_z {offset_text(s.lean_nominal, s.nominal)}")
print(f"robust (15): internally stable = {s.robust.summary()['internally_stable']}, "
      f"mean x_c - x_z {offset_text(s.lean_robust, s.robust)} "
      f"(-w/eta^2 = {s.lean_theory * 1e3:+.1f} mm)")

# %% [markdown]
# A push small enough for nominal IS-MPC to walk on shows the difference: the same lean,
# the ZMP in another place.

# %%
with dist.hold():
    dist.w_m.value = 0.05
small = dist.last
for name, run, lean, zmp in (("nominal (7)", small.nominal, small.lean_nominal,
                              small.zmp_nominal),
                             ("robust (15)", small.robust, small.lean_robust,
                              small.zmp_robust)):
    print(f"w = 0.05: {name}: mean x_c - x_z {offset_text(lean, run)}, "
          f"ZMP from box centre {offset_text(zmp, run)}")
print(f"-w/eta^2 = {small.lean_theory * 1e3:+.1f} mm; half the box d/2 = "
      f"{gait.zmp_box / 2 * 1e3:.0f} mm")
# the claims of the text above, checked on this run
assert abs(small.lean_nominal - small.lean_theory) < 0.2e-3
assert abs(small.lean_robust - small.lean_theory) < 0.2e-3
assert abs(small.zmp_robust) < 2e-3 < 10e-3 < small.zmp_nominal
with dist.hold():
    dist.w_m.value = 0.71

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
# ## Why nominal IS-MPC falls, and how soon
#
# Nominal IS-MPC (7) plans as if $w = 0$. Keep the ZMP of the unpushed walk in (10): from
# the onset of a constant push, $x_u$ moves away from the unpushed run by the solution of
# $\dot e = \eta e + w/\eta$, $e(0) = 0$. The controller can move the ZMP after it, but
# at most across the whole box, its width $d$: once $e$ exceeds $d$ no ZMP in the box keeps
# $x_u$ bounded, and the QP of (7) is infeasible.
#
# ## Exercise 3.3 — the time to the first infeasible QP
#
# Solve for the time $t$ at which $e(t) = d$. Write `nominal_drift_time(w, eta, d)` (s;
# $w$ in m/s², $\eta$ in 1/s, $d$ in m). The check compares it with the LIP closed loop.

# %%
from ismpc_edu.course.exercises import check_nominal_drift


def nominal_drift_time(w, eta, d):
    # YOUR CODE HERE
    raise NotImplementedError


check_nominal_drift(nominal_drift_time)

# %% [markdown]
# The library's prediction against nominal IS-MPC on the LIP (paper gait, push from
# 2.5 s), for pushes from just below the threshold to above the paper's:

# %%
import pandas as pd

from ismpc_edu.studies.lip_runs import nominal_drift

drift = nominal_drift(gait)
print(pd.DataFrame(drift.rows()).to_string(index=False))
ok, bad = drift.threshold
print(f"nominal IS-MPC keeps every QP feasible at w = {ok:g}, not at {bad:g} m/s^2")
# the text below, checked on this table: close well above the threshold, off near it
assert all(abs(p.error) < 0.2 for p in drift.points if p.w >= 2 * bad)
assert any(p.error is not None and p.error < -0.5 for p in drift.points if p.w < 2 * bad)

# %% [markdown]
# Well above the threshold the first-order time is close to the LIP's (the column
# *error*): the push is too fast for the controller to do more than chase $x_u$. Near the
# threshold it fails: there the controller re-plans while the deviation builds up and
# absorbs most of the push by keeping the ZMP off-centre (the small push above) — until the
# gait's own sway no longer fits in what is left of the box. Notebook 07 reads the same
# times on the DART NAO.

# %% [markdown]
# **Take-away.** (15) compensates the *known* part $w_m$; the unknown part $\Delta w$ can
# still push $x_u$ out of the region. Restricting the ZMP constraint (next notebook) keeps
# a margin for it.

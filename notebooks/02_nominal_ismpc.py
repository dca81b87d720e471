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
# # 02 · Nominal IS-MPC (Eqs. 4–8)
#
# **Prediction model.** The LIP is extended with the ZMP as a state and its velocity
# $\dot x_z$ as input (Eq. 4), piecewise constant over sampling intervals $\delta$. The
# control horizon is $T_c = C\delta$: the decision variables are
# $\dot X_z^k = (\dot x_z^k, \dots, \dot x_z^{k+C-1})$.
#
# **ZMP constraint (5).** $x_z^m(t) \le x_z(t) \le x_z^M(t)$ on $[t_k, t_{k+C}]$: a box of
# side $d$ around the footstep, moving continuously between feet in double support.
#
# **Stability constraint (7).** The boundedness condition (6),
# $x_u^k = \eta\int_{t_k}^\infty e^{-\eta(\tau - t_k)} x_z(\tau)\,d\tau$, is made causal by
# splitting the future ZMP into the part inside $T_c$ (decided by the QP) and the
# **anticipative tail** from $T_c$ to $T_p = P\delta$ (conjectured from the footstep plan):
#
# $$\sum_{i=0}^{C-1} e^{-i\eta\delta}\dot x_z^{k+i} = -\sum_{i=C}^{P-1} e^{-i\eta\delta}
# \dot x_z^{k+i} + \frac{\eta}{1 - e^{-\eta\delta}}(x_u^k - x_z^k). \tag{7}$$
#
# **Feasibility (8).** The QP is feasible iff $x_u^k$ lies in the *feasibility region*
# $[x_u^{k,m}, x_u^{k,M}]$, the values of the right-hand side reachable with a ZMP inside
# the box. This library computes it exactly for the QP as implemented (sampled box,
# $x_z^k$ a state) — see `ismpc_edu.core.feasibility`.

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
import numpy as np

from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import preset

gait = preset("paper")
plan = FootstepPlan.generate(gait)
ctrl = ISMPC(gait, plan, None)  # nominal: constraints (5) and (7)
c0 = plan.zmp_centre(0.0)
state = np.array([c0, [0.0, 0.0], c0])  # (x_c, xdot_c, x_z) rows, (x, y) columns
out = ctrl.step(0.0, state)
print(f"C = {gait.C}, P = {gait.P}; first ZMP velocity {out.zmp_velocity} m/s")
print(f"feasibility region (8) on y at t = 0: [{out.x_u_lower[1]:.4f}, {out.x_u_upper[1]:.4f}] m, "
      f"x_u = {out.x_u[1]:.4f} m")

# %% [markdown]
# ## Dashboard: horizons and step timing
#
# (a) the QP at $t_k$: the predicted ZMP inside $T_c$ (black) and the anticipative tail up
# to $T_p$ (orange); (b), (d) the closed loop with $x_u$ and the feasibility region (8);
# (c) the ground plane. Sliders update on release (each change re-runs the whole loop).
#
# **Try:** shrink $T_c$ to 0.3 s: infeasible QPs appear (pink ticks) — where, and does
# the loop stay internally stable? Set $T_p = T_c$ (no tail: the conjectured ZMP stops
# where the horizon ends); lengthen the single support.

# %%
from ismpc_edu.widgets.nominal_dashboard import NominalDashboard

nominal = NominalDashboard(duration=4.0 if TEST_MODE else 6.0)
nominal.widget

# %%
for tc in (1.0, 0.5, 0.3):
    nominal.control_horizon.value = tc
    s = nominal.last.result.summary()
    print(f"T_c = {tc:.1f} s: {s['infeasible_steps']} infeasible QPs (ticks), internally "
          f"stable: {s['internally_stable']}, ZMP outside the box (5) by up to "
          f"{s['max_zmp_violation'] * 1e3:.1f} mm, ZMP left the real sole: {s['zmp_left_foot']}")
events = nominal.last.result.events
if events:
    e = events[0]
    print(f"first infeasible QP: t = {e.t:.2f} s on {e.axis}: {e.reason} (x_u = {e.x_u:.4f} m, "
          f"region [{e.x_u_lower:.4f}, {e.x_u_upper:.4f}] m); bounds relaxed by "
          f"{e.relaxation * 1e3:.3f} mm")
nominal.control_horizon.value = 1.0

# %% [markdown]
# **How can a loop with hundreds of infeasible QPs be "internally stable"?** An infeasible
# QP is never a crash: it is recorded as an event (time, axis, reason, $x_u$ and the
# region's limits, printed above) and the controller applies its declared **fallback**
# (README, *Definitions*): samples whose restricted box is empty shrink to their
# midpoint; then the ZMP bounds are relaxed by the *smallest* uniform amount that makes
# the QP feasible again, capped at the real sole's margin; only beyond that cap does the
# stability constraint become a penalty. So with $T_c = 0.3$ s the ZMP is allowed a few
# millimetres outside the box (5) — still on the real sole, as printed — and $x_u$ stays
# bounded (*internally stable*: $|x_u - x_z| \le 0.25$ m). What the infeasible QPs tell
# you is that IS-MPC *as posed* has no solution there: the guarantee is gone, and the
# fallback, not the theory, keeps the robot up.

# %% [markdown]
# ## Exercise 2.1 — the right-hand side of (7)
#
# Write `stability_rhs(x_u, x_z, tail, eta, delta)` where `tail` is
# $\sum_{i=C}^{P-1} e^{-i\eta\delta}\dot x_z^{k+i}$.

# %%
from ismpc_edu.course.exercises import check_stability_rhs


def stability_rhs(x_u, x_z, tail, eta, delta):
    # YOUR CODE HERE
    raise NotImplementedError


check_stability_rhs(stability_rhs)

# %% [markdown]
# **Take-away.** The QP is feasible exactly when $x_u$ is inside the region (8); IS-MPC
# with the anticipative tail is recursively feasible for $T_p$ long enough, and recursive
# feasibility implies internal stability. Next: what a disturbance does to all this.

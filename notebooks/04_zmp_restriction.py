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
# # 04 · ZMP constraint restriction, robust feasibility region, Props. 1–2
#
# **Restriction (17)–(19).** A non-decreasing $R(t)$ on $[0, T_c]$ with $|R| \le d/2$ (17)
# shrinks the box *inside the control horizon only*:
#
# $$x_z^m(t) + R(t - t_k) \le x_z(t) \le x_z^M(t) - R(t - t_k),\quad t\in[t_k, t_{k+C}]
# \tag{18}$$
#
# The paper uses $R(t) = r t$ (19), which needs $r \le d/(2T_c)$ (20). Since $R(0) = 0$,
# the current ZMP still uses the whole box (Fig. 2); the margin created further ahead is
# what absorbs the unknown $\Delta w$.
#
# **Robust feasibility region (21).** With (14) and (18), the region (8) becomes
# $\bar x_u^{k,m/M} = x_u^{k,m/M} \pm \eta\int_{t_k}^{t_{k+C}} e^{-\eta(\tau-t_k)}
# R(\tau - t_k)\,d\tau - w_m^k/\eta^2$ — *note the factor $\eta$*, missing in the printed
# Eq. (21) (notebook 06).
#
# **Props. 1–2.** Recursive feasibility holds if
#
# $$\frac{1}{\delta(1 - e^{-\eta T_c})}\Big(\frac{\Delta^{max} e^{\eta\delta}}{\eta^2} +
# \mu^{max}\Big) \le r \le \frac{d}{2T_c} \quad (22)$$
#
# for a mid-range that changes (Prop. 1), and with $e^{\eta\delta} - 1$ instead of
# $e^{\eta\delta}$ when it is constant (Prop. 2, Eq. 23).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.params import preset

gait = preset("paper")
for dm, prop in ((0.08, 1), (0.28, 2)):
    b = restriction_slope_bounds(gait, dm, prop)
    print(f"Prop. {prop}, Delta^max = {dm}: r_min = {b.r_min:.4f}, r_max = {b.r_max:.4f}, "
          f"satisfiable: {b.satisfiable}, tolerable Delta^max = {b.delta_max_tolerable:.4f}")

# %% [markdown]
# ## Dashboard
#
# Sliders $\Delta^{max}$, $r$, $w_m$ (a known constant mid-range on $y$), the kind of
# $R(t)$, the proposition (which also sets the disturbance: varying or constant
# mid-range), the form of the bound and the instant $t_k$ drive
# (a) Fig. 2 at $t_k$ and $t_{k+1}$ with the ZMP the QP predicts,
# (b) the bounds (22)/(23) and $r_{max}$ (20) with your $(\Delta^{max}, r)$ — green when
# the guarantee holds, red otherwise,
# (c) the LIP closed loop under a class member: is $x_u$ inside the robust region (21)?
# (pink ticks: infeasible QPs), (d) the disturbance. The 3D view shows the LIP at $t_k$:
# footsteps, CoM, ZMP, the current box (yellow) and the restricted one (orange), the push.
#
# **Try:** (1) set $r = 0$ and raise $\Delta^{max}$: infeasible QPs appear around 0.1
# m/s², and near 0.3 $x_u$ leaves the region for good (the CoM diverges); the guarantee
# of (22) is lost much earlier (0.028): the bound is sufficient, not necessary.
# (2) Go past the tolerable $\Delta^{max}$: $r_{min} > r_{max}$, the restricted box
# closes before $T_c$ (17) and every QP is infeasible. (3) Move $w_m$: the region moves
# by $-w_m/\eta^2$. (4) Switch to *exact bound*: $r_{min}$ grows by 14 % (the QP keeps
# $x_z^k$ as a state).

# %%
from ismpc_edu.widgets.restriction_dashboard import RestrictionDashboard

dash = RestrictionDashboard(duration=4.0 if TEST_MODE else 5.0)
dash.widget

# %% [markdown]
# The same from code: the paper's push setting, $\Delta^{max} = 0.08$ and $r$ from (22).

# %%
with dash.hold():
    dash.proposition.value = 1
    dash.delta_max.value = 0.08
    dash.set_r_min.click()
s = dash.last
print(f"r = {dash.r.value:.4f} (r_max = {s.bounds.r_max:.3f}): restricted box non-empty: "
      f"{s.margin.respects_17}; {s.infeasible_steps} of {s.result.t.size} QPs infeasible")
with dash.hold():
    dash.delta_max.value = 0.02
    dash.set_r_min.click()
s = dash.last
print(f"Delta^max = 0.02, r = {dash.r.value:.4f}: guarantee holds: {s.guaranteed}; "
      f"{s.infeasible_steps} infeasible QPs; region shift {s.region_shift * 1e3:+.1f} mm")

# %% [markdown]
# ## Exercise 4.1 — how much does $R(t) = rt$ shrink the region?
#
# Write the closed form of $\eta\int_0^{T_c} e^{-\eta\tau}\, r\tau\, d\tau$ as
# `restriction_shrink(r, eta, Tc)`.

# %%
from ismpc_edu.course.exercises import check_r_min, check_restriction_shrink


def restriction_shrink(r, eta, Tc):
    # YOUR CODE HERE
    raise NotImplementedError


check_restriction_shrink(restriction_shrink)

# %% [markdown]
# ## Exercise 4.2 — the lower bound of Prop. 1
#
# Write `r_min(gait, delta_max, v_max)`, the left side of (22), with
# $\mu^{max} = e^{-\eta T_p}\frac{1 - e^{-\eta\delta}}{\eta} v_z^{max}$
# (`gait.eta`, `gait.delta`, `gait.control_horizon`, `gait.preview_horizon`).

# %%
def r_min(gait, delta_max, v_max):
    # YOUR CODE HERE
    raise NotImplementedError


check_r_min(r_min)

# %% [markdown]
# **Take-away.** The restriction buys robustness with room in the box: with the paper's
# $d = 5$ cm and $T_c = 1$ s the room runs out at $\Delta^{max} \approx 0.028$ m/s² (Prop. 1).
# Notebook 05 tests whether the bound is *sufficient* in closed loop.

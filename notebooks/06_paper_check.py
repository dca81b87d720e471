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
# # 06 · Paper check: every number of Sect. IV recomputed
#
# Sect. IV uses $\bar z_c = 0.33$ m, $d = 0.05$ m, $\delta = 0.05$ s, $T_c = 1$ s,
# $T_p = 2$ s, 100 Hz; a 3.2 N push $\leftrightarrow$ $w = 0.71$ m/s² with
# $\Delta^{max} = 0.08$ and $r = 0.071$ from (22); ramps of $\pm 1.6°$ with
# $\Delta^{max} = 0.28$ and $r = 0.035$ from (23). Each row below is recomputed by
# `ismpc_edu.studies.paper_check` and marked as agreeing or not.

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from IPython.display import HTML, display

from ismpc_edu.sim.tables import checks_html, rows_html
from ismpc_edu.studies.paper_check import claim_study, section_iv_checks, worst_case_study

checks = section_iv_checks()
display(HTML(checks_html(checks)))
print(f"{sum(c.agrees for c in checks)} of {len(checks)} agree")

# %% [markdown]
# ## What would it take? The same checks for other $d$, $T_c$, $\delta$
#
# Move the sliders: with $d = 5$ cm the paper's $r = 0.071$ respects (20) only for
# $T_c \le d/(2r) = 0.35$ s — or with a 14 cm box at $T_c = 1$ s.

# %%
from ismpc_edu.widgets.paper_check_dashboard import PaperCheckExplorer

explorer = PaperCheckExplorer()
explorer.widget

# %%
explorer.control_horizon.value = 0.35
print(f"T_c = 0.35 s: r_min (22) = {explorer.last.r_push:.4f}, r_max = {explorer.last.r_max:.4f}")
explorer.control_horizon.value = 1.0

# %% [markdown]
# ## The factor $\eta$ of Eq. (21), seen in the exact region
#
# The library's feasibility region is exact for the QP. Restricting the box with
# $R = rt$ shrinks each side of it by the *$\eta$-weighted* integral (sampled at the
# prediction grid), not by the printed $\int e^{-\eta\tau}R\,d\tau$:

# %%
import numpy as np

from ismpc_edu.core.feasibility import feasibility_region_at
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.params import preset
from ismpc_edu.core.qp import HorizonMatrices
from ismpc_edu.core.restriction import LinearRestriction

gait = preset("paper")
plan = FootstepPlan.generate(gait)
r = 0.02
t_k, zmp = 3.0, plan.zmp_centre(3.0)
free = feasibility_region_at(gait, plan, t_k, zmp)
restricted = feasibility_region_at(gait, plan, t_k, zmp, restriction=LinearRestriction(r))
shrink = (free.upper - restricted.upper)[1]
mats = HorizonMatrices.build(gait)  # the QP's weights of the ZMP samples in (7)/(15)
R = LinearRestriction(r)(gait.delta * np.arange(1, gait.C + 1))
sampled = float(mats.zmp_weights @ R / mats.gain)  # what (21) is for the sampled QP
eta = gait.eta
with_eta = LinearRestriction(r).weighted_integral(eta, gait.control_horizon)
print(f"exact region shrinks by {shrink * 1e3:.3f} mm")
print(f"eta * integral = {with_eta * 1e3:.3f} mm (sampled as in the QP: {sampled * 1e3:.3f} mm)")
print(f"printed (21), without eta: {with_eta / eta * 1e3:.3f} mm")

# %% [markdown]
# ## The claims in closed loop
#
# Nominal vs robust with the paper's parameters, and with the parameters under which
# (22)–(23) can hold. `infeasible` counts ticks with an infeasible QP; the controller's
# declared fallback (`ismpc_edu.core.ismpc`) keeps the loop going.

# %%
runs = claim_study(duration=3.0 if TEST_MODE else 10.0)
display(HTML(rows_html([r.__dict__ for r in runs])))

# %%
rows = worst_case_study(seeds=1 if TEST_MODE else 12, duration=3.0 if TEST_MODE else 8.0)
display(HTML(rows_html(rows)))

# %% [markdown]
# ## Exercise 6.1 — the mass behind "3.2 N ↔ 0.71 m/s²"

# %%
from ismpc_edu.course.exercises import check_gamma_prop2, check_implied_mass

implied_mass = ...  # kg

check_implied_mass(implied_mass)

# %% [markdown]
# ## Exercise 6.2 — the bound on $\gamma$ in the proof of Prop. 2
#
# With a constant mid-range,
# $\gamma \le \frac1\eta\int_{t_k}^{t_{k+1}} e^{\eta(t_{k+1}-\tau)}\Delta^{max}\,d\tau$.
# Write its closed form `gamma_prop2(delta_max, eta, delta)` and compare it with the
# printed one.

# %%
def gamma_prop2(delta_max, eta, delta):
    # YOUR CODE HERE
    raise NotImplementedError


check_gamma_prop2(gamma_prop2)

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
# # 08 · NAO in DART on unknown ramps (Sim. 2, Fig. 4)
#
# The NAO walks over a sequence of ramps of random slope in $[-1.6°, 1.6°]$ (real sloped
# boxes under its feet, footsteps at the terrain's height and pitch). The slope is
# unknown to the controller: a slope $\theta$ is a sagittal disturbance
# $w = -g\sin\theta$, so $\Delta^{max} = g\sin 1.6° \approx 0.28$ m/s² with $w_m = 0$
# (footnote 4: then (7) and (15) coincide, and robustness comes from the restriction
# alone, $r$ from (23)).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.params import preset
from ismpc_edu.scenarios import make_scenario
from ismpc_edu.widgets.dart_dashboard import DartComparison, dart_available

ok, why = dart_available()
print("DART plant available:", ok, "" if ok else why)
terrain = make_scenario("ramps", preset("nao_dart"), seed=0).disturbance
print("ramp slopes [deg]:", [round(float(s), 2) for s in terrain.slopes_deg[1:9]], "...")

# %% [markdown]
# ## Nominal vs robust on the same ramps

# %%
ramps = DartComparison("ramps", duration=3.0 if TEST_MODE else 10.0)
ramps.widget

# %%
if ok:
    snap = ramps.run()
    for kind, s in snap.summaries.items():
        print(f"{kind:8s}: fell {s['fell']} (t = {s['fall_time']}), infeasible QPs "
              f"{s['infeasible_steps']}, steps {s['steps_completed']}, "
              f"max |x_u - x_z| {s['max_divergence']:.3f} m")

# %% [markdown]
# **Compare with the paper.** Sect. IV reports that nominal IS-MPC fails on the ramps. Read
# the printout above: in this DART loop the kinematic controller tracks the CoM reference
# of the prediction model almost exactly, so the slope does not move the CoM: it moves
# the *measured* ZMP, and with $w_m = 0$ (unknown slope) nothing of the disturbance reaches
# either controller. Here the nominal robot may well walk the ramps; on the LIP (where the
# slope does accelerate the CoM) nominal IS-MPC loses internal stability — see the
# `ramps` rows of the claim study in notebook 06. The robust run's infeasible QPs come from
# $r = 0.059 > r_{max}$: its restricted box is empty and the fallback drives it.
#
# ## Exercise 8.1 — the disturbance of a slope
#
# Write `ramp_disturbance(slope_deg, gravity)`: the sagittal $w$ on a ramp of slope
# `slope_deg` (degrees, positive uphill when walking towards $+x$).

# %%
from ismpc_edu.exercises import check_ramp_disturbance


def ramp_disturbance(slope_deg, gravity):
    # YOUR CODE HERE
    raise NotImplementedError


check_ramp_disturbance(ramp_disturbance)

# %% [markdown]
# ## Drive the NAO yourself: Δmax, r and R(t) on the ramps
#
# Sim. 2 uses Prop. 2 (constant mid-range, Eq. (23)) with $\Delta^{max} = 0.28$ m/s²,
# the largest slope term $g \sin 1.6° \approx 0.27$ m/s². The sliders of the dashboard
# above drive the robust robot in DART: the status of Props. 1-2 changes at once, DART
# re-runs on release (the nominal run, which does not depend on them, is kept).
#
# **Try:** r = 0.02 m/s (below $d/(2T_c)$): the restricted box is not empty and the
# robust run has far fewer infeasible QPs; then Δmax down to 0.05: which proposition is
# satisfied now?

# %%
ramps.auto.value = False
ramps.r.value = 0.02
ramps.auto.value = True
if ok:
    snap = ramps.run()
    print("robust:", snap.results["robust"].extra["r"], "m/s,",
          snap.summaries["robust"]["infeasible_steps"], "infeasible QPs; re-run:", snap.rerun)

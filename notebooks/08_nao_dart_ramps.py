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
# The NAO walks over a course of ramps (real sloped boxes under its feet) that it does
# not know: the walker (`ismpc_edu.dart.blind_walker.BlindWalker`) plans flat, its swing
# feet land by contact (early on a higher ground, going on down on a lower one), an ankle
# compliance turns a foot that lands on an edge flat onto the ground, and the support
# sole sets the frame. IS-MPC's LIP is written in that frame: a slope $\theta$ appears
# as the gravity component $w = -g\sin\theta$ along the sole, so
# $\Delta^{max} = g\sin 1.6° \approx 0.28$ m/s² with $w_m = 0$ (footnote 4: (7) and (15)
# coincide, robustness comes from the restriction alone, $r$ from (23)).
#
# The DART course: ramps 0.2 m long, $|\theta|$ in $[1.5°, 1.6°]$, alternating signs, so
# that a 10 s walk meets both signs (the paper: "always in the range $-1.6° \div 1.6°$").
# The loop is closed on the robot as in notebook 07 (IS-MPC fed the observer's estimate,
# CoM admittance to $\hat w$; the certified configuration below keeps the blend its
# certificate was measured with).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.core.params import preset
from ismpc_edu.sim.scenarios import make_scenario
from ismpc_edu.widgets.dart_dashboard import DartComparison, dart_available

ok, why = dart_available()
print("DART plant available:", ok, "" if ok else why)
from ismpc_edu.sim.scenarios import DART_DEFAULTS

terrain = make_scenario("ramps", preset("nao_dart"), seed=0, options=DART_DEFAULTS).disturbance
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
# ## Fig. 4 from these DART runs
#
# Per controller: the terrain of the whole course, one scale on both axes, with the
# touch-downs and the CoM path (top); the sagittal CoM and ZMP as in Fig. 3 (middle);
# $w$, $\hat w$, $w_m$ (bottom). The time plots are in the
# support-sole frame. `ismpc-edu simulate --plant dart --scenario
# ramps --figure fig4.png` writes the same figure.

# %%
if ok:
    from ismpc_edu.dart.scene import terrain_from_disturbance
    from ismpc_edu.viz.paper_figures import figure4

    fig4 = figure4(snap.results["nominal"], snap.results["robust"],
                   terrain=terrain_from_disturbance(terrain))
    r = snap.results["robust"]
    import numpy as np

    print("correlation of w_hat with the slope's w (x):",
          round(float(np.corrcoef(r.w[:, 0], r.w_hat[:, 0])[0, 1]), 2))

# %% [markdown]
# ## Pass/fail map: 5 course seeds
#
# One row per controller: did the robot walk the 10 s on the course of each seed? The
# committed `data/dart_ramps_map.parquet` (10 runs, `ismpc-edu sweep
# data/dart_ramps_map.toml --out data/dart_ramps_map.parquet`); a reduced sweep in CI.

# %%
from ismpc_edu.sweep import load_or_run, plot_map
from ismpc_edu.sweep.dart_maps import cache_path, pass_rates, ramps_map_spec

ramps_table = load_or_run(ramps_map_spec(), cache_path("dart_ramps_map.parquet"),
                          test_spec=ramps_map_spec(test=True), progress=False)
ramps_table["course"] = "zigzag 1.5-1.6 deg"
fig_map = plot_map(ramps_table, x="seed", y="course", metric="fell",
                   facet="controller", title="fell within 10 s (1 = fell)")
from IPython.display import HTML, display

from ismpc_edu.sim.tables import details_html, rows_html

display(HTML(details_html("every run", rows_html(
    ramps_table[["controller", "seed", "fell", "fall_time", "steps_completed",
                 "infeasible_steps"]].to_dict("records")))))
pass_rates(ramps_table)

# %% [markdown]
# *History: the committed ramps map was made at commit 4957137 (2026-12-15), before
# issue 18; this paragraph and the next two are that code's numbers. Today's outcomes
# per seed: `docs/dart_outcomes.md`.*
#
# **What the full body shows** (the committed table): both controllers fall on all 5
# courses, nominal at 2.9-3.4 s, robust at 3.4-4.5 s, on the first ramps. The paper
# reports that nominal fails and robust walks; with a walker that does not read the
# terrain and IS-MPC closed on the measured robot, robust IS-MPC does not walk these
# ramps either. (The earlier open loop, whose walker read the terrain and whose MPC never
# saw the robot, walked them with both controllers: the slope never reached the
# controller.)
#
# **The observer sees the slope.** The LIP leaves out what the full body does: the swing
# leg's angular momentum, and a normal contact force that is not exactly $m g$. The
# robot measures both (force sensors under the soles; the centroidal angular momentum
# from its joint encoders and mass model), and the observer takes the acceleration they
# account for as a known input (`ismpc_edu/dart/centroidal.py`). Its $\hat w$ then
# correlates with the slope's $w$ by 0.92 pooled over the 5 seeds (robust; nominal 0.82;
# the plain LIP observer, which the swing leg swung by about ±0.5 m/s² at each step,
# gave 0.47 and 0.62). The price is a slower estimate: 63 % of a step of $w$ after
# 0.09 s. On the push it helps robust IS-MPC: 67 of the 81 push cells walked (53 before).
#
# **Why it still falls** (measured, `robots/README.md`, "Why it falls on the ramps" and
# "Contact on slopes"). On flat ground the same blind walker walks 10 s with both
# controllers. At the course's 1.5-1.6° it falls even when IS-MPC is told the true $w$
# (oracle $w_m$). IS-MPC plans with $w_m = 0$ (as in the paper), on its fallback (the
# paper's $r$ is above $d/(2T_c)$), while the CoM reference yields to $\hat w$: the CoM
# drifts from the fixed footstep plan, 2 cm behind it on an upslope, 5 cm ahead on a
# downslope, until the capture point leaves the sole. A 0.14 m sole on 0.2 m ramps lies
# across a kink 7 times in 10, a convex one (the top of a ramp) about 1 time in 3: there
# only half of the sole touches, and no ankle compliance can lay it flat (turning the
# longer half, or the half towards the capture point, down was tried: no change). Yet
# with the certified preset's loop (notebook 07: QPs re-solved every $\delta$, feasible;
# the reference on $w_m$) the same walker walks all 5 courses with robust IS-MPC, its
# soles as often half-supported: the loop decides, not the contact.
#
# ## One gait for both controllers on the ramps
#
# The `one_gait` preset of notebook 07 (re-solved every 0.01 s, $T_c$ = 0.45 s, the
# shortest horizon on which nominal IS-MPC walks undisturbed; $r$ within Eq. (20),
# $\Delta^{max}$ = 0.28 m/s², Prop. 2), both controllers fed the observer's estimate:
# 5 courses x 5 sensor-noise seeds, 10 s each (the committed
# `ismpc_edu/share/dart_outcome_maps.json`, `python -m ismpc_edu.dart.outcome_maps
# --write`; a test re-runs cells of it).

# %%
from ismpc_edu.dart.outcome_maps import describe_map, load_maps
from ismpc_edu.viz.outcome_maps import plot_outcome_map

maps = load_maps()
fig_ramps_map = plot_outcome_map(maps["one_gait_ramps"])
print("\n".join(describe_map(maps["one_gait_ramps"])))

# %% [markdown]
# **What it shows**: fed its own sensors, neither controller walks these ramps. The
# paper's Sim. 2 outcome (nominal falls, robust walks) is not reproduced on this gait and
# loop. The next map asks whether that is the loop: rows, the loop fed the estimate and
# then the blend of the model towards the measurements at decreasing gains; columns,
# the course (noise seed 0).

# %%
fig_ramps_gain = plot_outcome_map(maps["one_gait_ramps_gain"])
print("\n".join(describe_map(maps["one_gait_ramps_gain"])))

# %% [markdown]
# **Read-out: on the ramps the loop decides.** Robust IS-MPC walks every course only
# with the blend at 0.02 or 0.01 per tick: time constants of 0.5 s and 1 s, three to
# six times $1/\eta$, so IS-MPC sees mostly its own model and the measurements only
# slowly. Fed the estimate, or blended faster, it falls on the first ramps like
# nominal. What the estimate passes to IS-MPC at each tick is larger than any band
# (11) these bounds can absorb (notebook 07 prints what they absorb at $T_c$ = 0.45 s;
# the "largest band" column of `docs/dart_outcomes.md`, rows `one_gait` and `ramps`,
# what the robot fed IS-MPC).
# This is not the paper's mechanism, and we say so: on this model the robust
# controller's advantage on unknown ramps needs a slow loop around it.
#
# The stabilizer's parts and the observer's rate, each moved (rows), per course:

# %%
fig_ramps_gains = plot_outcome_map(maps["one_gait_ramps_gains"])
print("\n".join(describe_map(maps["one_gait_ramps_gains"])))

# %% [markdown]
# **Read-out**: fed the estimate, no part of the stabilizer and no observer rate makes
# either controller walk the ramps: both fall on every course with every setting. On
# this model the slow loop of the map above, not the stabilizer, is what carries
# robust IS-MPC over the ramps.

# %% [markdown]
# ## The certified preset on the ramps: in-sample and held-out courses
#
# The same courses under `--preset certified` (notebook 07: the QP re-solved every
# $\delta$ = 0.01 s, $T_c$ = 0.15 s, $w_m$ rate-limited, blend 0.02, $\Delta^{max}$ = 1.2
# x the band measured in DART), nominal against robust. Its band was measured on course
# seeds 0-4 (in-sample); seeds 5-9 are held out. The committed
# `data/dart_ramps_map_certified.parquet` (`ismpc-edu sweep
# data/dart_ramps_map_certified.toml --workers 2 --out
# data/dart_ramps_map_certified.parquet`).

# %%
from ismpc_edu.sweep.dart_maps import HELD_OUT_RAMP_SEEDS, MAP_SEEDS, outcome_counts, run_rows

cert_ramps = load_or_run(ramps_map_spec(preset="certified",
                                        seeds=MAP_SEEDS + HELD_OUT_RAMP_SEEDS),
                         cache_path("dart_ramps_map_certified.parquet"),
                         test_spec=ramps_map_spec(test=True, preset="certified"),
                         progress=False)
cert_ramps["course"] = ["in-sample" if s in MAP_SEEDS else "held out"
                        for s in cert_ramps["seed"]]
fig_cert_map = plot_map(cert_ramps, x="seed", y="course", metric="fell", facet="controller",
                        title="certified preset: fell within 10 s (1 = fell)")
display(HTML(details_html("every run", rows_html(run_rows(cert_ramps).to_dict("records")))))
outcome_counts(cert_ramps)

# %% [markdown]
# *History: made at commit 66d8da0 (2026-12-15), before issue 18; today's outcomes per
# seed: `docs/dart_outcomes.md`, whose `certified` rows also show nominal IS-MPC falling
# undisturbed (`none`): its falls on the ramps are not the slope's doing.*
#
# **What the certified preset shows** (the committed 20-run table, made at the commit in
# its TOML's `[meta]`): **robust IS-MPC walks all 10 courses** the 10 s (18 steps,
# 0.70 m) **with 0 infeasible QPs**, the 5 in-sample seeds and the 5 held-out ones alike.
# The largest band it saw (`seen_band_max`) was 0.33-0.41 m/s² in-sample and 0.37-0.41
# held out (seed 7: 0.411, a little above the largest in-sample 0.407), all under
# $\Delta^{max}$ = 0.489. **Nominal IS-MPC falls on all 10**, at 3.74-4.49 s in-sample and
# 3.37-4.36 s held out, with 213-324 infeasible QPs per run from 0.93-1.58 s on (onsets:
# measurement kicks, a few the model's own step). Under the certified preset nominal
# fails and robust walks, which the paper's preset does not show (both fall, above). But
# this is **not** the paper's outcome: nominal IS-MPC falls under the certified preset on
# flat ground too, undisturbed (`docs/dart_outcomes.md`, scenario `none`), because its
# short $T_c$ = 0.15 s leaves the nominal QP infeasible even on the exact LIP. What
# separates the two controllers here is the restriction repairing a short $T_c$, not the
# handling of the ramps; a gait on which both walk undisturbed and the bound of (23)
# covers what the robot feeds IS-MPC was not found (`docs/stabilizer.md`). The
# certificate is empirical in one
# place: its band is the largest measured on seeds 0-4 times 1.2, and the held-out
# courses stayed inside it, the tightest (seed 7) with 16 % to spare.
#
# ## Exercise 8.1 — the disturbance of a slope
#
# Write `ramp_disturbance(slope_deg, gravity)`: the sagittal $w$ on a ramp of slope
# `slope_deg` (degrees, positive uphill when walking towards $+x$).

# %%
from ismpc_edu.course.exercises import check_ramp_disturbance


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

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
# # 07 · NAO in DART under a lateral push (Sim. 1, Fig. 3)
#
# The same IS-MPC object that drove the LIP now drives a full-body NAO in DART, **closed on
# the robot** (`ismpc_edu.dart.closed_loop.DartClosedLoop`). At every 100 Hz tick:
#
# 1. the sensors give the CoM position and velocity (DART's, plus seeded noise: 0.5 mm,
#    5 mm/s) and the ZMP of the contact forces (mean over the tick, plus 3 mm noise);
# 2. the observer (`ismpc_edu.core.observer.StateObserver`, a Kalman filter on
#    $(x_c, \dot x_c, x_z, w)$ as in [28]) estimates $\hat w$; for the push
#    $w_m^k = \hat w(t_k)$, as in the paper;
# 3. IS-MPC is fed the robot's state as the observer estimates it: the CoM position and
#    velocity are the observer's, and its ZMP state is its own last commanded ZMP (not
#    the noisy measured one; the stabilizer, `ismpc_edu.dart.stabilizer`, stands between
#    IS-MPC and the joints: `docs/stabilizer.md`). `--set feedback=blend` gives instead
#    the "blend" of the authors' DART code, the model pulled towards the measurements;
# 4. the whole-body layer integrates the LIP (9) with $\hat w$ over the tick and the
#    kinematic controller tracks that CoM: the CoM yields to the estimated external force
#    (an admittance), so the contact ZMP stays where IS-MPC puts it and the push moves the
#    CoM, which the next tick measures.
#
# From $t = 2.5$ s a constant lateral push acts on the robot; the controller never reads
# it. Our NAO model weighs 5.1954 kg, so the paper's $w = 0.71$ m/s² is a 3.69 N push
# (the paper's 3.2 N implies 4.5 kg, notebook 06); it walks at $\bar z_c = 0.26$ m
# ($\eta = 6.14$ 1/s; 0.33 m is out of the model's reach).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.dart_dashboard import DartComparison, dart_available

ok, why = dart_available()
print("DART plant available:", ok, "" if ok else why)

# %% [markdown]
# ## Nominal vs robust, side by side
#
# The button runs both controllers (a few seconds each) and then shows a MeshCat
# animation of the two robots side by side (red: nominal, blue: robust; use the
# *Animations* panel to pause or scrub) and the CoM/ZMP on the lateral axis. In CI the
# runs are shortened (`TEST_MODE`).

# %%
push = DartComparison("push", duration=4.0 if TEST_MODE else 10.0)
push.widget

# %%
if ok:
    snap = push.run()
    for kind, s in snap.summaries.items():
        print(f"{kind:8s}: fell {s['fell']} (t = {s['fall_time']}), infeasible QPs "
              f"{s['infeasible_steps']}, steps {s['steps_completed']}, lateral CoM offset "
              f"after the push {s['mean_lateral_com_offset'] * 1e3:+.1f} mm")

# %% [markdown]
# ## Fig. 3 from these DART runs
#
# Per controller: the ground plane (footstep ZMP boxes, ZMP and CoM; the red tick is the
# push start), the lateral CoM and ZMP against time (the box (5), the QP's restricted
# bounds at $t + T_c$, IS-MPC's own ZMP and the measured one; infeasible QPs ticked on the
# time axis), and below them $w$, $\hat w$ and $w_m$.
# `ismpc-edu simulate --plant dart --scenario push --figure fig3.png` writes the same
# figure from the command line.

# %%
if ok:
    from ismpc_edu.viz.paper_figures import figure3

    fig3 = figure3(snap.results["nominal"], snap.results["robust"])

# %% [markdown]
# The robust robot leans to the right, against the push ($-w_m/\eta^2 \approx -19$ mm at
# $\eta = 6.14$); the nominal one is pushed off its feet and falls. Both controllers run
# with infeasible QPs (the declared fallback): the robust one with the paper's recipe
# because its $r$ is above $d/(2T_c)$ (Eq. (20) fails, notebook 06), both because the real
# robot is not a LIP (the swing leg moves the contact ZMP by about 1 cm).
#
# ## Pass/fail map: force x onset x point of application
#
# One map per controller: did the robot walk the 10 s? Forces 0-8 N, the push starting at
# lift-off (phase 0), mid single support (0.3) or mid double support (0.8) of the step
# after 2.5 s, applied at the whole-body CoM, at the torso's own CoM (9 cm higher) or at
# the pelvis. The table is the committed `data/dart_push_map.parquet` (162 runs, made
# with `ismpc-edu sweep data/dart_push_map.toml --out data/dart_push_map.parquet`
# through Dask); in CI a reduced sweep runs instead.

# %%
from ismpc_edu.sweep import load_or_run, plot_map
from ismpc_edu.sweep.dart_maps import cache_path, pass_rates, push_cases, push_map_spec

push_table = load_or_run(push_map_spec(), cache_path("dart_push_map.parquet"),
                         test_spec=push_map_spec(test=True), progress=False)
fig_map = plot_map(push_cases(push_table), x="push_force_n", y="case", metric="fell",
                   facet="controller", title="fell within 10 s (1 = fell)")
pass_rates(push_table)

# %% [markdown]
# *History: the committed push map was made at commit 4957137 (2026-12-15), before issue
# 18's stabilizer and `feedback="estimate"`; the sweep command above re-makes it.
# Today's outcomes per seed: `docs/dart_outcomes.md`
# (`python -m ismpc_edu.dart.outcomes --markdown docs/dart_outcomes.md`).*
#
# **What the full body shows** (the committed 162-run table): nominal IS-MPC walked 9 of
# 81 runs, exactly the 0 N ones: it falls at every force from 1 N, at every onset and
# point. Robust IS-MPC walked 67 of 81 (53 with the earlier LIP-only observer, see
# notebook 08): every cell up to 3 N, up to 7-8 N at the pelvis and at the whole-body
# CoM, 3-5 N at the torso's CoM (9 cm higher, whose moment shifts the ZMP 35 % more). At
# the paper's 3.69 N the paper's outcome holds: nominal falls, robust walks. Two cells
# are not monotonic (torso's CoM, mid single and mid double support: falls at 4 N, walks
# at 5 N): near the edge the outcome is sensitive.
#
# ## One gait for both controllers
#
# Under the paper's preset every robust QP is infeasible as posed ($r > d/(2T_c)$, the
# fallback decides), so the run above does not show the restriction at work. A fair
# test needs one gait on which **nominal IS-MPC walks undisturbed** and the robust $r$
# satisfies Eq. (20). The map below (grey: control horizons where nominal IS-MPC's QPs
# are infeasible undisturbed, on the exact LIP, re-solved every 0.01 s) shows where
# that is possible: from $T_c$ = 0.45 s on (the dash-dotted line, the `one_gait` preset,
# `--preset one_gait`). The cell prints the shortest such $T_c$ and the band (11) that
# $r = 0.97\,d/(2T_c)$ can absorb there by the exact Props. 1-2.

# %%
from ismpc_edu.core.params import preset
from ismpc_edu.dart.certification import nominal_infeasible_by_horizon, satisfiability_map
from ismpc_edu.viz.certification_map import plot_certification_map

horizons = (0.15, 0.3, 0.4, 0.45, 0.5) if TEST_MODE else None
nominal_rows = nominal_infeasible_by_horizon(control_horizons=horizons)
fig_gait = plot_certification_map(nominal_rows=nominal_rows)
one = preset("one_gait")
shortest = min(r["control_horizon"] for r in nominal_rows if r["infeasible_steps"] == 0)
tol = next(r for r in satisfiability_map(one, control_horizons=(one.control_horizon,),
                                         deltas=(one.delta,), delta_max_values=(0.08,)))
print(f"shortest T_c with nominal feasible undisturbed: {shortest:g} s; at T_c = "
      f"{one.control_horizon:g} s the exact bounds absorb a band of "
      f"{tol['band_tolerable']:.2f} m/s^2 (w_m constant), "
      f"{tol['band_tolerable_limited']:.2f} m/s^2 (w_m rate-limited)")

# %% [markdown]
# On that gait, both controllers fed the observer's estimate (the default loop), the
# paper's push (0.71 m/s², 3.69 N, from 2.5 s) begun at five phases of the step cycle,
# each with five sensor-noise seeds: 25 runs per controller, 10 s each. The committed
# maps are `ismpc_edu/share/dart_outcome_maps.json`, made by
# `python -m ismpc_edu.dart.outcome_maps --write` (a test re-runs cells of it).

# %%
from ismpc_edu.dart.outcome_maps import describe_map, load_maps
from ismpc_edu.viz.outcome_maps import plot_outcome_map

maps = load_maps()
fig_push_map = plot_outcome_map(maps["one_gait_push"])
print("\n".join(describe_map(maps["one_gait_push"])))

# %% [markdown]
# **What the map shows**: on one gait, fed its own sensors, nominal IS-MPC falls at
# every phase and seed, and robust IS-MPC walks at every one, almost always with every
# QP feasible as posed (the printed count; a yellow square gives the number of
# infeasible QPs): the paper's outcome of Sim. 1, with the QPs posed as the
# propositions ask. The phase at which the push begins changes *when* nominal falls
# (the printed range), not *whether*.
#
# The same map under the paper's preset (the run at the top of this notebook): the same
# outcome, but every robust QP is infeasible as posed (the count in each square), the
# fallback carries the robust robot.

# %%
fig_paper_map = plot_outcome_map(maps["paper_push"])
print("\n".join(describe_map(maps["paper_push"])))

# %% [markdown]
# **Does the outcome hinge on one setting of the loop?** Rows: the loop fed the
# estimate (the default), then the "blend" of the model towards the measurements at
# decreasing gains (0.02 per tick is a 0.5 s time constant: IS-MPC then sees mostly its
# own model). Columns: the push phase (noise seed 0).

# %%
fig_push_gain = plot_outcome_map(maps["one_gait_push_gain"])
print("\n".join(describe_map(maps["one_gait_push_gain"])))

# %% [markdown]
# **Read-out**: the push separates the controllers with the estimate and with the blend
# at 0.1 per tick and below. At 0.2 and 0.5 the blend itself upsets the loop (it pulls
# the model halfway to noisy measurements every tick: nominal falls sooner there, robust
# runs into infeasible QPs or falls). On the push the outcome does not hinge on a
# well-chosen blend.

# %% [markdown]
# And the stabilizer's parts and the observer's rate (rows; `docs/stabilizer.md` gives
# each part's derivation): the chosen loop, the observer's disturbance rate at half and
# 1.5 times its value, and each part that is off by default turned on.

# %%
fig_push_gains = plot_outcome_map(maps["one_gait_push_gains"])
print("\n".join(describe_map(maps["one_gait_push_gains"])))

# %% [markdown]
# **Read-out**: no setting of the observer or of the stabilizer turns the outcome
# round: nominal falls in every square, robust walks in all but one (the printed
# count). The stabilizer's parts are off by default because on this model they do not
# help (`docs/stabilizer.md` derives each one and says why: the DART NAO has stiff
# servo joints and rigid soles, no compliance for foot damping to act through).

# %% [markdown]
# ## A certified configuration
#
# Props. 1-2 promise 0 infeasible QPs when the disturbance the controller sees stays in
# the class (11)-(12). `ismpc_edu.dart.infeasibility` says why each QP of a run was
# infeasible: between two ticks the margin of $x_u$ in the region (21) changes by four
# exact terms, the model's own step (16), the reference the loop carries, the
# measurement kick, and the change of $w_m$. On the earlier certified preset
# ($T_c = 0.25$ s on the 0.05 s grid, solved at 100 Hz, $w_m = \hat w$) every one of
# the 140 onsets of the push run was a jump of $w_m$: $\hat w$ moves by 0.10 m/s² per
# tick (median), up to 0.45, while (12) allows 0.08 per $\delta$. And at 100 Hz on a
# 0.05 s grid the recursion itself is not proven (the model's own step left the region
# at 3 ticks).
#
# The certified preset is designed as the theorem needs: the QP is re-solved every
# $\delta$ ($\delta$ = control period = 0.01 s, $T_c = 0.15$ s), $w_m$ follows
# $\hat w$ at most 1 m/s³ (so (12) holds with a known jump, counted separately from the
# band), the reference integrates that $w_m$, the measurement blend is 0.02 per tick,
# and $\Delta^{max}$ is the band the loop was **measured** to inject (push and ramps,
# 8 runs) times 1.2. Then $r = 0.97\,d/(2T_c)$ satisfies (20) and the exact (22)/(23).

# %%
from IPython.display import HTML, display

from ismpc_edu.dart.certification import certified_gait
from ismpc_edu.sim.tables import details_html, rows_html
from ismpc_edu.viz.certification_map import plot_certification_map

gait, cert = certified_gait()
display(HTML(rows_html(cert.rows())))
fig_cert = plot_certification_map(other_band=("ramps band, blend 0.1", 0.92))

# %% [markdown]
# The map: for each $\delta$ the largest band any $r \le d/(2T_c)$ can absorb. The
# star is the certified preset (its ramps band, measured x 1.2, 0.49 m/s², under the
# 0.55 the setting tolerates). With the earlier blend 0.1 the loop injects up to
# 0.92 m/s² on the ramps: above every setting of the map (at most 0.61), so with that
# loop no setting can be certified. Now the certified run in DART (shortened in CI):

# %%
if ok:
    from ismpc_edu.dart.certification import certified_dart_options, certified_robust
    from ismpc_edu.dart.simulate_dart import run_dart_scenario

    cert_run = run_dart_scenario("push", "robust", gait=gait,
                                 robust=certified_robust("push", gait),
                                 duration=3.0 if TEST_MODE else 10.0,
                                 options=certified_dart_options())
    from ismpc_edu.sim.tables import dict_html

    s = cert_run.summary()
    display(HTML(dict_html({**{k: s[k] for k in ("infeasible_steps", "fell",
                                                 "steps_completed")},
                            "infeasibility": cert_run.extra["infeasibility"]})))

# %% [markdown]
# *Measured at commit a1857dc (2026-12-15); today's: the `certified` rows of
# `docs/dart_outcomes.md`.*
#
# Measured (10 s, `ismpc-edu simulate --plant dart --scenario push|ramps --controller
# robust --preset certified --json`): **0 infeasible QPs** on the push and on the ramps
# (both walk the 10 s, 18 steps); over seeds 0-2 (push) and the 5 course seeds (ramps)
# too (`python -m ismpc_edu.dart.certification`). The band is the largest measured one, not a
# proven bound on the robot: the certificate is exact given that band.

# %% [markdown]
# ## Pass/fail maps under the certified preset
#
# One run is not evidence. The same map as above (force 0-8 N x 3 onsets x 3 points,
# seed 0, 10 s), now under `--preset certified` (its gait, $r$, $\Delta^{max}$ and loop
# options), nominal against robust: the committed `data/dart_push_map_certified.parquet`
# (`ismpc-edu sweep data/dart_push_map_certified.toml --workers 2 --out
# data/dart_push_map_certified.parquet`). Left: did it fall; right: how many QPs were
# infeasible. The band $\Delta^{max}$ was measured on the default push (3.69 N at
# 2.5 s, whole-body CoM) with noise seeds 0-2: every other cell of the map is held out.

# %%
from ismpc_edu.sweep.dart_maps import infeasibility_onset, outcome_counts, push_seeds_spec, run_rows

cert_push = load_or_run(push_map_spec(preset="certified"),
                        cache_path("dart_push_map_certified.parquet"),
                        test_spec=push_map_spec(test=True, preset="certified"),
                        progress=False)
fig_cert_fell = plot_map(push_cases(cert_push), x="push_force_n", y="case", metric="fell",
                         facet="controller", title="certified preset: fell within 10 s")
fig_cert_inf = plot_map(push_cases(cert_push), x="push_force_n", y="case",
                        metric="infeasible_steps", facet="controller",
                        title="certified preset: infeasible QPs per run")
pass_rates(cert_push)

# %% [markdown]
# Where does infeasibility start, and what band did the controller see there? Per
# case: the smallest force with an infeasible QP, the largest band seen
# (`seen_band_max`, the margin lost per tick as a constant disturbance, the quantity the
# certificate bounds) at the forces below it and at it, against $\Delta^{max}$:

# %%
onset = infeasibility_onset(cert_push)
onset["robust"]

# %% [markdown]
# And the push the certificate was measured on, over noise seeds: 0-2 in-sample, 3-7
# held out (`data/dart_push_seeds_certified.parquet`):

# %%
cert_seeds = load_or_run(push_seeds_spec(), cache_path("dart_push_seeds_certified.parquet"),
                         test_spec=push_seeds_spec(test=True), progress=False)
display(HTML(details_html("every run", rows_html(run_rows(cert_seeds).to_dict("records")))))
outcome_counts(cert_seeds)

# %% [markdown]
# *History: made at commit 66d8da0 (2026-12-15), before issue 18; today's outcomes per
# seed: `docs/dart_outcomes.md`.*
#
# **What the certified preset shows** (the committed tables, made at the commit in their
# TOMLs' `[meta]`):
#
# * **Robust IS-MPC walked 70 of 81** map runs (67 of 81 under the paper's preset, above),
#   every one of the 70 with **0 infeasible QPs**; every cell up to 5 N, up to 8 N at the
#   pelvis and at the CoM in mid double support. It fell in 11: at the whole-body CoM at
#   8 N (lift-off and mid single support) and at the torso's CoM from 6 N at every onset.
#   Each of the 11 had infeasible QPs (25-69), starting at a measurement kick (1-2
#   onsets) 0.24-1.0 s after the push began (once 4.4 s: torso's CoM, 6 N, mid double
#   support), and fell 0.25-0.75 s later.
# * **Infeasibility and the band.** In all 45 robust runs whose seen band stayed under
#   $\Delta^{max}$ = 0.160 m/s² every QP was feasible, as the certificate claims. The
#   band was exceeded in 36 runs (from 3-5 N on): 25 of them stayed feasible all the
#   same (seen band up to 0.40 m/s², the certificate is sufficient, not necessary), the
#   other 11 went infeasible at seen bands of 0.39-0.73 m/s², 2.5-4.5 x $\Delta^{max}$:
#   those pushes are outside the class. The true $|w - w_m|$ is no guide: it reached
#   up to 1.6 m/s² in runs that stayed feasible, because the push reaches the model only
#   through the measurement kick.
# * **Nominal IS-MPC walked 0 of 81**, also at 0 N: under this preset it falls without
#   any push (3.79 s, infeasible from 0.84 s on), so the map says nothing about the
#   push for nominal; under the paper's preset it walked the 9 cells at 0 N.
# * **The push of the certificate over noise seeds**: robust walks 3 of 3 in-sample and
#   5 of 5 held-out seeds with 0 infeasible QPs (seen band 0.046-0.135 m/s², under 0.160);
#   nominal falls on all 8 (2.85-3.51 s).

# %% [markdown]
# ## Exercise 7.1 — the push force
#
# Eq. (9) is per unit mass. Write `push_force(mass, w)`: the force that produces the
# disturbance $w$ on a robot of mass `mass`.

# %%
from ismpc_edu.course.exercises import check_push_force


def push_force(mass, w):
    # YOUR CODE HERE
    raise NotImplementedError


check_push_force(push_force)

# %% [markdown]
# ## Drive the NAO yourself
#
# ### The sliders drive DART
#
# The dashboard above has the paper's knobs: **Δmax** (the range of the disturbance
# class (11)), **r** (the slope of the restriction (19)), the kind of **R(t)**, and
# **w**, the push's acceleration (the paper's $w$: 0.71 m/s² in Sim. 1; the controller's
# $w_m$ is the observer's estimate $\hat w$, plot (b)). $\Delta^{max}$ enters the QP only
# through $r$: with $r$ fixed, a new $\Delta^{max}$ changes the status, not the run (the
# status says so); tick **r = r_min(Δmax)** to let $r$ follow it. Move one:
# the status of Props. 1-2 beside the sliders changes at once (is $r \ge r_{min}$ of (22)
# and (23)? is $r \le d/(2T_c)$, Eq. (20)? for another R(t): the condition (24)); on
# release DART re-runs — only the robust robot, unless w changed — with the progress
# bar moving, and the plots and the 3D robots are replaced together when it ends (about
# 1-2 s for a 10 s run on an idle laptop).
#
# **Try:** lower r below $d/(2T_c) = 0.025$ m/s — the restricted box is no longer empty,
# and the infeasible QPs of the robust run drop from every tick (1000 in 10 s) to the few
# the run's status counts (r = 0.02); raise w until the robust robot falls too (try
# 1.5 m/s²); set R(t) to *none* (robust stability constraint only).
#
# The same from code (several values, then one run):

# %%
push.auto.value = False  # change several values, then run once
push.r.value = 0.02
push.delta_max.value = 0.02
push.auto.value = True
if ok:
    snap = push.run()
    for kind, s in snap.summaries.items():
        print(f"{kind:8s}: fell {s['fell']}, infeasible QPs {s['infeasible_steps']} "
              f"({'simulated now' if kind in snap.rerun else 'cached'})")

# %% [markdown]
# ### Push it live
#
# Press **walk**: the NAO walks in DART, live in the 3D view (over the notebook's own
# connection, at real time or slower: the *speed* slider), nominal and robust side by
# side (or one of them). Press **push left / right / forward**: a force of the chosen
# size acts on the CoM for the chosen time. The controller is not told — the observer
# estimates it ($\hat w$, plot (b)) and robust IS-MPC uses that estimate as $w_m$. The
# plots scroll with the walk; a fall is listed as an event and marked on the plots.
#
# **When you push matters.** A short push does not do the same at every instant of the
# step. The map below ran this live walk (no buttons: a script, noise seed 0) with a
# 0.3 s push to the left begun at five phases of the first step cycle after 2 s (rows),
# at five forces (columns); the cell prints, per controller and phase, the smallest
# force that made it fall.
#
# **Try:** a push of the force the printout gives as safe for robust at every phase
# and fatal for nominal (4 N for 0.3 s to the left, once each robot has taken a few
# steps): only nominal falls, whatever the phase. Then push harder, and watch the
# phase decide whether the robust robot survives.

# %%
from ismpc_edu.dart.outcome_maps import smallest_falling

fig_live_map = plot_outcome_map(maps["live_push"])
for kind, per_phase in smallest_falling(maps["live_push"]).items():
    print(f"{kind:8s} smallest force that fell, per phase:",
          ", ".join(f"{p:g}: {'-' if f is None else f'{f:g} N'}" for p, f in per_phase.items()))

# %%
from ismpc_edu.widgets.dart_live import DartLive

live = DartLive("both", duration=12.0)
live.widget

# %%
if TEST_MODE:  # in CI: a short scripted walk with one push (students press the buttons)
    live.walk_for(1.0)
    live.push("left", 4.0, 0.3)
    live.walk_for(0.5)
    print("lateral CoM [m]:", live.lateral_com())

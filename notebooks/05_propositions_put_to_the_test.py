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
# # 05 · Props. 1–2 put to the test
#
# Props. 1–2 give a **sufficient** condition: with $r_{min} \le r \le r_{max}$, a QP that
# is feasible now stays feasible at the next step, for *every* disturbance of the class.
# Is the condition sufficient for the QP as it is implemented (ZMP sampled every $\delta$,
# $x_z^k$ a state of model (4), the MPC re-solved at 100 Hz on a grid that slides by
# 0.01 s)? And how conservative is it?
#
# We run many LIP closed loops with random and **worst-case** members of the class
# (bang-bang: $\Delta w = \pm\Delta^{max}$, mid-range steps of $\pm\Delta^{max}$), the
# mid-range known to the controller, over a grid of $(\Delta^{max}, r)$ below, at and
# above $r_{min}$, and count
#
# * runs with an infeasible QP, and
# * runs that **lose** feasibility (a feasible QP followed by an infeasible one) although
#   the first QP was feasible and $r_{min} \le r \le r_{max}$: counterexamples to the
#   proposition for this implementation.
#
# The sweep is `ismpc_edu.experiments.infeasibility_sweep` (plain library code).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from IPython.display import HTML, display

from ismpc_edu.experiments import infeasibility_sweep, rows_html
from ismpc_edu.params import preset

# %% [markdown]
# ## 1. The paper's setting ($T_c = 1$ s, 100 Hz), Prop. 1
#
# Only $\Delta^{max} \le 0.028$ m/s² can be guaranteed at all. Counts per position of
# $r$ relative to $r_{min}$, and whether $r$ respects (20):

# %%
paper = preset("paper")
sweep_paper = infeasibility_sweep(
    paper, delta_max=(0.02, 0.05) if TEST_MODE else (0.01, 0.02, 0.028, 0.05, 0.1),
    r_factors=(0.0, 1.0) if TEST_MODE else (0.0, 0.5, 1.0, 1.2),
    seeds=(0,) if TEST_MODE else (0, 1, 2), proposition=1,
    duration=3.0 if TEST_MODE else 8.0)
display(HTML(rows_html(sweep_paper.table())))
ce = sweep_paper.counterexamples()
print(f"{sweep_paper.n_runs} runs in {sweep_paper.wall_s:.1f} s")
print(f"guaranteed runs (r_min <= r <= r_max, first QP feasible) that lost feasibility: "
      f"{len(ce)}")
display(HTML(rows_html(ce)))

# %% [markdown]
# Read the table: below $r_{min}$ the worst case produces infeasible QPs; above $r_{max}$
# the restricted box is empty and *every* QP is infeasible; the guarantee covers only tiny
# disturbances here. With the full sweep (not in CI's short one) a worst-case run at
# $\Delta^{max} = 0.028$, $r = r_{min} \approx r_{max}$ loses feasibility: at the
# edge, the printed bound is not sufficient for this implementation.
#
# ## 2. Where the propositions can bite: $T_c = 0.2$ s, MPC re-solved every $\delta$
#
# With a short horizon (22)–(23) can be met for much larger $\Delta^{max}$. The dashboard
# runs the sweep from a button (with a progress bar). Choose the bound **as printed** or
# **exact** (the latter accounts for $x_z^{k+1}$ being fixed by the model: see
# `ismpc_edu.feasibility.beta_per_unit_slope`). Blue-edged points are guaranteed.

# %%
from ismpc_edu.widgets.sweep_dashboard import SweepDashboard

if TEST_MODE:
    sweep = SweepDashboard(dm_factors=(0.5, 2.0), r_factors=(0.0, 1.0), seeds=1, duration=3.0)
else:
    sweep = SweepDashboard()
sweep.widget

# %%
results = {}
for form in ("paper", "exact"):
    sweep.form.value = form
    results[form] = sweep.run()
    ce = results[form].counterexamples()
    print(f"r_min {form:5s}: {len(ce)} guaranteed runs lost feasibility "
          f"({results[form].n_runs} runs, {results[form].wall_s:.1f} s)")
display(HTML(rows_html(results["paper"].counterexamples()[:8])))

# %% [markdown]
# With $r_{min}$ as printed, some runs that the proposition covers do lose feasibility;
# with the exact form none does. (Try the 100 Hz setting in the dropdown: the recursion
# of the proof assumes the MPC is re-solved every $\delta$.)
#
# ## Exercise 5.1 — the tolerable $\Delta^{max}$
#
# Equate both sides of (22)/(23) ($r = d/(2T_c)$) and solve for $\Delta^{max}$; write
# `tolerable_delta_max(gait, proposition)` (use
# `FootstepPlan.generate(gait).max_centre_speed().max()` as $v_z^{max}$).

# %%
from ismpc_edu.exercises import check_tolerable_delta_max
from ismpc_edu.footsteps import FootstepPlan  # noqa: F401 - for your solution


def tolerable_delta_max(gait, proposition):
    # YOUR CODE HERE
    raise NotImplementedError


check_tolerable_delta_max(tolerable_delta_max)

# %% [markdown]
# ## Robustness maps from a sweep
#
# The sweeps above run in one process and live in memory. For maps over more parameters,
# `ismpc_edu.sweep` runs the same closed loops on Dask (an embedded cluster with one
# worker process per core, or a cluster you point it to), and keeps one row per run —
# every parameter, every metric of `simulate --json` — in a Parquet table that a later
# run resumes.
#
# The map below: the paper's push scenario (a constant lateral push from $t = 2.5$ s,
# the mid-range estimated by the observer) with the push's magnitude and the restriction
# slope $r$ as axes ($r_{max} = d/(2T_c) = 0.025$ m/s here), walked by the nominal and the
# robust IS-MPC. The nominal controller has no restriction: its panel repeats the same
# run along $r$. (Why not $\Delta^{max}$ on an axis? With $r$ given, $\Delta^{max}$ only
# enters IS-MPC through $r_{min}$, Eq. (22), which is then unused: a
# $\Delta^{max} \times r$ map is constant along $\Delta^{max}$.) The same sweep from a
# terminal:
#
# ```toml
# # maps.toml
# scenario = "push"
# controller = ["nominal", "robust"]   # a list at the top level is an axis too
# duration = 8.0
# [axes]
# push_acceleration = [0.2, 0.4, 0.6, 0.8, 1.0, 1.2]
# r = [0.005, 0.01, 0.015, 0.02, 0.025]
# ```
#
# `ismpc-edu sweep maps.toml --out maps.parquet`, then
# `ismpc-edu map maps.parquet --x push_acceleration --y r --metric internally_stable
# --figure map.png`.
#
# `load_or_run` reads the table committed next to this notebook
# (`sweeps/05_robustness_map.parquet`, made by the two commands above) and runs only the
# runs it lacks; in test mode it runs a reduced sweep instead. The progress widget shows
# the runs as they finish.

# %%
from ismpc_edu.sweep import SweepSpec, load_or_run, plot_map

map_spec = SweepSpec(scenario="push", controller=["nominal", "robust"], duration=8.0,
                     axes={"push_acceleration": [0.2, 0.4, 0.6, 0.8, 1.0, 1.2],
                           "r": [0.005, 0.01, 0.015, 0.02, 0.025]})
reduced = SweepSpec(scenario="push", controller=["nominal", "robust"], duration=4.0,
                    axes={"push_acceleration": [0.4, 1.2], "r": [0.01, 0.025]})
table = load_or_run(map_spec, "sweeps/05_robustness_map.parquet", test_spec=reduced)
print(f"{len(table)} runs ({table.attrs['sweep']['source']}); statuses "
      f"{table['status'].value_counts().to_dict()}")
table[["controller", "push_acceleration", "r", "internally_stable", "infeasible_steps",
       "zmp_left_foot", "max_divergence"]].head()

# %% [markdown]
# Internal stability (the fraction of runs in which $|x_u - x_z|$ stayed bounded; one run
# per cell here, the push being deterministic) and the number of controller ticks with an
# infeasible QP:

# %%
fig_stable = plot_map(table, x="push_acceleration", y="r", metric="internally_stable")

# %%
fig_ticks = plot_map(table, x="push_acceleration", y="r", metric="infeasible_steps")

# %% [markdown]
# With the committed table: the nominal controller diverges under every push of the
# map (its count of infeasible ticks *falls* with the push only because the run stops
# earlier); the robust one stays internally stable up to 1.0 m/s² for every $r$, with
# infeasible QPs from 0.8 m/s² on (a push far outside the class
# $\Delta^{max} = 0.08$ m/s² at its onset). Try `metric="zmp_left_foot"`, or another
# axis: any `GaitParams`, `RobustParams` or `ScenarioOptions` field.

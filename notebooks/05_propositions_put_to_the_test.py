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
# The sweep is `ismpc_edu.studies.lip_runs.infeasibility_sweep` (plain library code).
#
# Random and bang-bang members are weak tests of a *sufficient* condition. Sections 3-4
# attack it with **adversaries** that choose the disturbance against the controller, and
# show that only the condition re-derived for the QP as posed
# (`docs/theorem_derivation.md`, Eq. (A12)) survives them.

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from IPython.display import HTML, display

from ismpc_edu.core.params import preset
from ismpc_edu.sim.tables import rows_html
from ismpc_edu.studies.lip_runs import infeasibility_sweep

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
# `ismpc_edu.core.feasibility.beta_per_unit_slope`). Blue-edged points are guaranteed.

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
# the exact form survives these (weak) members; sections 3-4 try harder
assert not results["exact"].counterexamples()

# %% [markdown]
# With $r_{min}$ as printed, some runs that the proposition covers do lose feasibility;
# with the exact form none does. (Try the 100 Hz setting in the dropdown: the recursion
# of the proof assumes the MPC is re-solved every $\delta$.)
#
# ## 3. The adversary at work
#
# The **greedy adversary** (`ismpc_edu.studies.adversaries.GreedyAdversary`) knows the
# controller: at every $t_k$ it computes the input the QP will apply, and picks
# $\Delta w^k = \pm\Delta^{max}$ (and, under Prop. 1, the next mid-range step) that
# brings $x_u^{k+1}$ closest to the edge of the region (21). Every signal it makes is a
# member of the class (11)-(12) (checked below). The proof says (Eq. (A6) of the
# derivation): the margin at $t_{k+1}$ is
# $m_{k+1} = \beta + \sigma_k + \mu_k - \gamma_k$, with $\sigma_k \ge 0$ vanishing on the
# edge. So an adversary that holds $x_u$ on the edge breaks any $r$ with
# $\beta < \gamma^{max} + \mu^{max}$, and no $r$ that satisfies it.
#
# Cell: $T_c = 0.2$ s, $T_p = 1$ s, $\delta = 0.05$ s (MPC every $\delta$),
# $\Delta^{max} = 0.05$ m/s², constant mid-range (Prop. 2). Lateral axis.

# %%
from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.studies.adversarial_study import MARGIN_TOL, run_adversary, theorem_gait
from ismpc_edu.studies.adversaries import make_adversary

cell_gait = theorem_gait(0.2, 1.0, 0.05)
cell_plan = FootstepPlan.generate(cell_gait)
bounds = {form: restriction_slope_bounds(cell_gait, 0.05, 2, form=form)
          for form in ("paper", "exact")}
duration = 4.0 if TEST_MODE else 8.0
adv_runs = {form: run_adversary(cell_gait, b.r_min,
                                make_adversary("greedy", cell_plan, 0.05, 0.05, 2),
                                duration, plan=cell_plan, label=f"greedy vs r {form}")
            for form, b in bounds.items()}
for form, run in adv_runs.items():
    s = run.summary()
    print(f"r from the {form:5s} bound = {run.r:.5f} m/s: smallest margin "
          f"{s['min_margin']:.2e} m, infeasible QPs {s['infeasible']}, violations "
          f"{s['violations']}, noise allowance up to {s['max_allowance']:.1e} m, "
          f"in the class: {s['member']}")

# %%
fig_paper = adv_runs["paper"].plot(axis=1)

# %%
fig_exact = adv_runs["exact"].plot(axis=1)

# %% [markdown]
# With the printed $r$ the adversary pushes $x_u$ out of the region at the first change
# of support (the QP is infeasible; the fallback takes over). With the exact $r$ it holds
# $x_u$ **on** the edge -- the margin stays within $10^{-16}$ m of zero -- and never
# beyond: the condition is sufficient, and tight. The noise allowance is Eq. (A14): what
# the solver's residuals (measured at every step) could explain; a violation is a margin
# below $-(10^{-9}\,\mathrm{m} + \text{allowance})$.

# %%
exact_run, paper_run = adv_runs["exact"], adv_runs["paper"]
assert exact_run.membership() and paper_run.membership()
assert exact_run.infeasible == 0 and exact_run.violations == 0
assert exact_run.min_margin >= -(MARGIN_TOL + exact_run.max_allowance)
assert exact_run.min_margin < 1e-9  # the adversary does reach the edge
assert paper_run.violations > 0 and paper_run.min_margin < -1e-6

# %% [markdown]
# ## 4. Three adversaries over a grid
#
# Greedy (one $\delta$ ahead), receding-horizon (three $\delta$ ahead, simulating the
# controller's answers) and footstep-timed bang-bang (sign flipped at every change of
# support), against $r$ from both forms, over cells of $(T_c, T_p, \delta,
# \Delta^{max}, \text{Prop.})$. Cells where the exact $r_{min}$ exceeds $d/(2T_c)$ are
# unsatisfiable: reported, not run. The whole grid (288 cells, 1.5 min here) runs below
# outside of CI (the same as `ismpc-edu theorem --save grid.json`); CI runs 3 cells.

# %%
from ismpc_edu.sim.tables import details_html
from ismpc_edu.studies.adversarial_study import (
    QUICK_CELLS,
    grid_cells,
    grid_rows,
    grid_summary,
    sweep_verdict,
    theorem_sweep,
)

grid = theorem_sweep(QUICK_CELLS[:3] if TEST_MODE else grid_cells(),
                     duration=3.0 if TEST_MODE else 6.0)
display(HTML(rows_html(grid_summary(grid))))
verdict = sweep_verdict(grid)
print(f"{verdict['satisfiable']} of {verdict['cells']} cells satisfiable; runs with the "
      f"exact r that failed: {verdict['exact_runs_failing']}; cells where the printed r "
      f"is broken: {verdict['paper_cells_broken']} of {verdict['paper_cells']}")
display(HTML(details_html(f"every cell ({len(grid)}): smallest margin per adversary (m), "
                          "infeasible QPs in brackets", rows_html(grid_rows(grid)))))
assert verdict["exact_runs_failing"] == 0
assert verdict["paper_cells_broken"] == verdict["paper_cells"] > 0

# %% [markdown]
# The short table is the claim: with the exact $r$ no adversary run breaks the margin;
# with the printed one, every cell where the two differ is broken. The cells themselves
# are in the collapsed block.
#
# ## Exercise 5.1 — the tolerable $\Delta^{max}$
#
# Equate both sides of (22)/(23) ($r = d/(2T_c)$) and solve for $\Delta^{max}$; write
# `tolerable_delta_max(gait, proposition)` (use
# `FootstepPlan.generate(gait).max_centre_speed().max()` as $v_z^{max}$).

# %%
from ismpc_edu.course.exercises import check_tolerable_delta_max

# FootstepPlan (imported in section 3) is there for your solution


def tolerable_delta_max(gait, proposition):
    # YOUR CODE HERE
    raise NotImplementedError


check_tolerable_delta_max(tolerable_delta_max)

# %% [markdown]
# ## Exercise 5.2 — $r_{min}$ by bisection against the adversary
#
# Find the smallest slope $r$ that the greedy adversary cannot break, by bisection:
# start from $[0, 2\,r^{exact}_{min}]$, run
# `run_adversary(gait, r, make_adversary("greedy", plan, delta_max, gait.delta,
# proposition), 4.0, plan=plan)` and look at `.violations`; halve the interval about 12
# times. Compare your number with the exact formula (A12) and with the printed (23).

# %%
from ismpc_edu.course.exercises import check_r_min_by_bisection


def find_r_min(gait, delta_max, proposition):
    # YOUR CODE HERE
    raise NotImplementedError


check_r_min_by_bisection(find_r_min)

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

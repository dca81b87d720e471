"""Benchmarks: QP backends side by side on one recorded QP sequence, and closed loops.

``ismpc-edu bench`` records the QPs of a LIP closed loop (push scenario, robust and
nominal, both axes), then solves the same sequence with each backend, interleaved in
rounds so that machine noise hits all of them alike, and reports medians and the largest
difference of the solutions from the cvxpy reference.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.core.solvers import BACKENDS, QPProblem, make_backend
from ismpc_edu.sim.scenarios import make_scenario
from ismpc_edu.sim.simulate import LoopOptions, simulate_lip


def record_qps(gait: GaitParams, duration: float = 10.0) -> list[QPProblem]:
    """QPs met by the nominal push closed loop (feasible ones, both axes), in order."""
    plan = FootstepPlan.generate(gait)
    ctrl = ISMPC(gait, plan, None)
    ctrl.qp_log = []
    sc = make_scenario("push", gait)
    simulate_lip(gait, ctrl, sc.disturbance, LoopOptions(duration=duration,
                                                         midrange_source="observer"))
    return ctrl.qp_log


def bench_solvers(problems: list[QPProblem], rounds: int = 3) -> dict[str, Any]:
    """Median solve time per backend and max |x - x_cvxpy| over the sequence."""
    C = problems[0].a.size
    a, G = problems[0].a, problems[0].G
    backends = {name: make_backend(name, C, a, G) for name in BACKENDS}
    times: dict[str, list[float]] = {n: [] for n in backends}
    sols: dict[str, list[np.ndarray]] = {n: [] for n in backends}
    # rounds alternate the backends (A B A B ...): each backend solves the whole sequence
    # in turn, so noise is shared while caches are not polluted solve by solve
    for rnd in range(rounds):
        order = list(backends.items())
        if rnd % 2:
            order.reverse()
        for name, be in order:
            for p in problems:
                t0 = time.perf_counter()
                res = be.solve(p)
                times[name].append(time.perf_counter() - t0)
                if rnd == 0:
                    sols[name].append(res.x if res.ok else np.full(C, np.nan))
    ref = np.array(sols["cvxpy"])
    out = {}
    for name in backends:
        diff = float(np.nanmax(np.abs(np.array(sols[name]) - ref)))
        out[name] = {"median_us": float(np.median(times[name]) * 1e6), "max_abs_diff": diff,
                     "n": len(problems)}
    return out


#: Target of the LIP closed loop (issue 2): 10 s at 100 Hz, both axes.
CLOSED_LOOP_TARGET_S = 0.050


def bench_closed_loop(gait: GaitParams, duration: float = 10.0,
                      repeats: int = 7) -> dict[str, Any]:
    """Wall time of 10 s LIP closed loops at 100 Hz, both axes, observer on.

    Entries: ``daqp`` (robust push, the paper's r: every QP goes through the fallback,
    the slowest path), ``daqp_nominal_walk`` (undisturbed nominal walk: every QP
    feasible), ``daqp_nominal_push`` (nominal push until it diverges), ``cvxpy``
    (robust push, once: it is slow). The cases alternate within each repeat so machine
    noise hits them alike; each reports the median and the minimum over the repeats,
    the median per controller tick, and whether that meets the target per tick,
    :data:`CLOSED_LOOP_TARGET_S` over 1000 ticks (a nominal push diverges and stops
    early, so it is compared per tick).
    """
    push = RobustParams(delta_max=0.08)
    cases = [("daqp", "daqp", "push", push, repeats),
             ("daqp_nominal_walk", "daqp", "none", None, repeats),
             ("daqp_nominal_push", "daqp", "push", None, repeats),
             ("cvxpy", "cvxpy", "push", push, 1)]
    walls: dict[str, list[float]] = {c[0]: [] for c in cases}
    steps: dict[str, int] = {}
    for rep in range(repeats):
        for key, solver, scen, robust, n in cases:
            if rep >= n:
                continue
            plan = FootstepPlan.generate(gait)
            ctrl = ISMPC(gait, plan, robust, solver=solver)
            sc = make_scenario(scen, gait)
            res = simulate_lip(gait, ctrl, sc.disturbance,
                               LoopOptions(duration=duration, midrange_source="observer",
                                           solver=solver))
            walls[key].append(res.wall_s)
            steps[key] = int(res.t.size)
    target_us = CLOSED_LOOP_TARGET_S / 1000 * 1e6
    out: dict[str, Any] = {}
    for key, v in walls.items():
        med = float(np.median(v))
        per_tick = med / steps[key] * 1e6
        out[key] = {"wall_s": med, "min_s": float(np.min(v)), "repeats": len(v),
                    "steps": steps[key], "us_per_tick": per_tick,
                    "within_target": bool(per_tick <= target_us)}
    return out


def run_bench(duration: float = 10.0, include_dart: bool = False) -> dict[str, Any]:
    """Everything ``ismpc-edu bench`` prints."""
    gait = preset("paper")
    problems = record_qps(gait, duration)
    solvers = bench_solvers(problems)
    loop = bench_closed_loop(gait, duration)
    speedup = solvers["cvxpy"]["median_us"] / solvers["daqp"]["median_us"]
    result: dict[str, Any] = {
        "reference": "cvxpy", "solvers": solvers, "closed_loop": loop,
        "speedup_daqp_vs_cvxpy": speedup,
    }
    if include_dart:
        try:
            from ismpc_edu.bench.dart import bench_dart  # type: ignore[import-not-found]

            result["dart"] = bench_dart()
            from ismpc_edu.viz.dart_recording import bench_recorded_page

            result["dart"]["recorded_page"] = bench_recorded_page()
        except ImportError as exc:  # the DART benchmark lands with the DART plant
            result["dart"] = {"error": f"not available: {exc}"}
    try:
        from ismpc_edu.bench.widgets import bench_widget_update  # type: ignore[import-not-found]

        result["widget"] = bench_widget_update()
    except ImportError:
        pass
    return result

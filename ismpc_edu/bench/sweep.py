"""``ismpc-edu bench --sweep``: how a sweep scales with Dask workers, and what it costs.

The same 200-run LIP sweep (:func:`bench_spec`: random class members, nominal and robust
IS-MPC, 5 Delta^max x 4 r x 5 seeds, 10 s each) is run

* as a **bare loop** in this process (``run_scenario(...).summary()`` per run: no rows,
  no table, no Dask),
* with :func:`~ismpc_edu.sweep.run_sweep` on a LocalCluster of **1** worker process, and
* on one of **2** worker processes,

each writing its Parquet table, interleaved over ``repeats`` rounds (the order alternates)
so that the load of the machine hits all three alike; medians are reported. The clusters
are started once (their start-up time is reported apart: it does not grow with the
sweep). ``overhead`` is the 1-worker sweep's time over the bare loop's, minus 1 (target
<= 10 %); ``cpu_overhead_vs_bare_loop`` the same with CPU time (all threads of the
worker, its nanny and this process, which holds the scheduler and the client) instead of
wall time: CPU time does not count the waits for a core that other jobs cause;
``time_outside_runs_1_worker`` is the 1-worker sweep's wall time over the sum
of its runs' own times (``elapsed_s``), minus 1: the engine's share (scheduling,
transfers, the table), less sensitive to other jobs than two separate timings;
``ratio`` is runs/s with 2 workers over runs/s with 1 (target >= 1.7 on 2 cores; a
machine shared with other jobs gives less, see ``loadavg``).
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from ismpc_edu.sweep.engine import default_workers, local_cluster, run_sweep
from ismpc_edu.sweep.spec import SweepSpec

RATIO_TARGET = 1.7
OVERHEAD_TARGET = 0.10


def bench_spec(duration: float = 10.0) -> SweepSpec:
    """The benchmark's 200-run LIP sweep."""
    return SweepSpec(plant="lip", scenario="random", controller=["nominal", "robust"],
                     duration=duration, seed=[0, 1, 2, 3, 4], name="bench",
                     axes={"delta_max": [0.02, 0.04, 0.06, 0.08, 0.1],
                           "r": [0.01, 0.02, 0.03, 0.04]})


def bare_loop(spec: SweepSpec) -> tuple[float, float]:
    """Wall and CPU time (s) of the spec's runs as a plain loop of ``run_scenario``."""
    from ismpc_edu.sim.simulate import run_scenario

    t0, c0 = time.perf_counter(), time.process_time()
    for c in spec.runs():
        run_scenario(c.scenario, c.controller, gait=c.gait, robust=c.robust,
                     duration=c.duration, seed=c.seed, scenario_options=c.options).summary()
    return time.perf_counter() - t0, time.process_time() - c0


def process_cpu_seconds() -> float:
    """CPU time (user + system, all threads) of the calling process so far (s)."""
    import psutil

    t = psutil.Process().cpu_times()
    return float(t.user + t.system)


def cluster_cpu_seconds(client: Any) -> float:
    """CPU time of every worker and nanny process of a cluster plus this process (which
    holds the LocalCluster's scheduler and the client) (s)."""
    workers = client.run(process_cpu_seconds)
    nannies = client.run(process_cpu_seconds, nanny=True)
    return sum(workers.values()) + sum(nannies.values()) + process_cpu_seconds()


def bench_sweep(repeats: int = 3, duration: float = 10.0) -> dict[str, Any]:
    """Everything ``ismpc-edu bench --sweep`` prints (see the module docstring)."""
    from distributed import Client

    spec = bench_spec(duration)
    n = spec.n_runs
    load0 = os.getloadavg()
    clients: dict[str, Any] = {}
    clusters = []
    start_s: dict[str, float] = {}
    walls: dict[str, list[float]] = {"bare": [], "1": [], "2": []}
    cpus: dict[str, list[float]] = {"bare": [], "1": [], "2": []}
    in_runs: dict[str, list[float]] = {"1": [], "2": []}
    tasks: dict[str, int] = {}
    try:
        for k in ("1", "2"):
            t0 = time.perf_counter()
            cl = local_cluster(int(k))
            clusters.append(cl)
            clients[k] = Client(cl, set_as_default=False)
            start_s[k] = time.perf_counter() - t0
        # warm-up: this process's lazy imports, the batching's cost estimate, the workers
        warm = SweepSpec(plant="lip", scenario="random", duration=1.0, seed=[0, 1])
        bare_loop(warm)
        for k in ("1", "2"):
            run_sweep(warm, scheduler=clients[k], progress=False)
        with tempfile.TemporaryDirectory(prefix="ismpc_sweep_bench_") as tmp:
            for rep in range(repeats):
                order = ["bare", "1", "2"] if rep % 2 == 0 else ["2", "1", "bare"]
                for k in order:
                    if k == "bare":
                        wall, cpu = bare_loop(spec)
                        walls[k].append(wall)
                        cpus[k].append(cpu)
                        continue
                    out = Path(tmp) / f"sweep_{k}_{rep}.parquet"
                    c0 = cluster_cpu_seconds(clients[k])
                    t0 = time.perf_counter()
                    table = run_sweep(spec, out=out, scheduler=clients[k], progress=False)
                    walls[k].append(time.perf_counter() - t0)
                    cpus[k].append(cluster_cpu_seconds(clients[k]) - c0)
                    in_runs[k].append(float(table["elapsed_s"].sum()))
                    tasks[k] = int(table.attrs["sweep"]["tasks"])
                    if int((table["status"] != "ok").sum()):
                        raise RuntimeError(f"bench sweep had failed runs: "
                                           f"{table['error'].dropna().iloc[0]}")
    finally:
        for c in clients.values():
            c.close()
        for cl in clusters:
            cl.close()
    med = {k: float(np.median(v)) for k, v in walls.items()}
    rps = {k: n / med[k] for k in ("1", "2")}
    ratio = rps["2"] / rps["1"]
    overhead = med["1"] / med["bare"] - 1.0
    # load-robust views of the same: CPU time of all processes, and wall time outside runs
    cpu = {k: float(np.median(v)) for k, v in cpus.items()}
    cpu_overhead = cpu["1"] / cpu["bare"] - 1.0
    outside = float(np.median([w / r - 1.0 for w, r in zip(walls["1"], in_runs["1"],
                                                             strict=True)]))
    return {
        "runs": n, "run_duration_s": duration, "repeats": repeats,
        "runs_per_s": rps, "bare_loop_runs_per_s": n / med["bare"],
        "ratio_2_vs_1": ratio, "ratio_target": RATIO_TARGET,
        "ratio_meets_target": bool(ratio >= RATIO_TARGET),
        "overhead_vs_bare_loop": overhead, "overhead_target": OVERHEAD_TARGET,
        "overhead_meets_target": bool(overhead <= OVERHEAD_TARGET),
        "cpu_overhead_vs_bare_loop": cpu_overhead, "median_cpu_s": cpu,
        "time_outside_runs_1_worker": outside,
        "median_wall_s": med, "wall_s": walls, "cpu_s": cpus, "tasks": tasks,
        "cluster_start_s": start_s, "cores": default_workers(),
        "loadavg_1min_before_after": [load0[0], os.getloadavg()[0]],
    }

"""Run a sweep on Dask (``dask.distributed``): the same code on a laptop and on a cluster.

:func:`run_sweep` expands a :class:`~ismpc_edu.sweep.spec.SweepSpec`, skips the runs
already in the output table (resume), and runs the others:

* ``scheduler=None``: an embedded :class:`distributed.LocalCluster` sized to the machine
  (one single-threaded worker *process* per core; ``workers`` to choose), closed at the
  end;
* ``scheduler="tcp://host:8786"``: an existing cluster (``dask scheduler`` and
  ``dask worker`` started by hand, dask-jobqueue, Kubernetes: see the README), or a
  :class:`distributed.Client` / the address of a running ``LocalCluster``;
* ``scheduler="serial"``: in this process, no Dask (the reference path; tiny sweeps).

Tasks: LIP runs are batched so that each task lasts about ``spec.batch_seconds`` (>= 0.5
s by default: Dask's per-task overhead, about a millisecond, stays far below 1 %), from a
cost per simulated second measured on the first runs; DART runs are one task each.
Workers import the package once (a worker plugin imports it at start-up, and the task
functions are module functions, pickled by reference). A run that raises is a row with
``status="error"``; a task whose worker dies is recorded as rows with ``status="crashed"``
(retried by the next resume); neither stops the sweep. Rows reach the table as tasks
finish (:class:`~ismpc_edu.sweep.store.ResultStore`).

Progress: Dask's text progress bar in a terminal (tqdm on the serial path), a
:class:`~ismpc_edu.sweep.progress.SweepProgress` widget in a notebook, or any
object with ``start(total, skipped)``, ``update(done, failed)`` and ``close()``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import os
import threading
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.sweep.run import crashed_row, run_batch, run_one
from ismpc_edu.sweep.spec import RunConfig, SweepSpec
from ismpc_edu.sweep.store import ResultStore

#: Non-empty once this process has run a warm-up run (lazy imports paid).
_WARM: list[bool] = []


def default_workers() -> int:
    """Worker processes of the embedded LocalCluster: the cores this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not Linux
        return max(os.cpu_count() or 1, 1)


# --------------------------------------------------------------------------- batching


def make_batches(runs: Sequence[RunConfig], cost_per_sim_s: float, batch_seconds: float,
                 n_workers: int = 1) -> list[list[RunConfig]]:
    """Group runs into tasks: DART runs alone; consecutive LIP runs until their estimated
    cost (``cost_per_sim_s`` x simulated time) reaches ``batch_seconds`` -- or, when the
    LIP runs together cost less than ``batch_seconds`` per worker, an equal share per
    worker (every worker gets work; the tasks are then as long as the sweep allows)."""
    lip_cost = cost_per_sim_s * sum(r.estimated_sim_seconds for r in runs if r.plant == "lip")
    target = min(batch_seconds, lip_cost / max(n_workers, 1))
    out: list[list[RunConfig]] = []
    cur: list[RunConfig] = []
    cost = 0.0
    for r in runs:
        if r.plant != "lip":
            out.append([r])
            continue
        cur.append(r)
        cost += cost_per_sim_s * r.estimated_sim_seconds
        if cost >= target * (1 - 1e-9):
            out.append(cur)
            cur, cost = [], 0.0
    if cur:
        out.append(cur)
    return out


def _pilot(todo: list[RunConfig], metrics, store: ResultStore,
           on_rows: Callable[[list[dict[str, Any]]], None]) -> tuple[float, list[RunConfig]]:
    """Cost of one simulated second of this sweep's LIP runs (s), measured in this process
    on its first and last LIP runs (their rows are real rows of the table), after a short
    unrecorded warm-up run the first time (it pays for the lazy imports)."""
    lip = [r for r in todo if r.plant == "lip"]
    if not lip:
        return 0.0, todo
    if not _WARM:
        run_one(dataclasses.replace(lip[0], duration=min(lip[0].duration, 0.5)), metrics)
        _WARM.append(True)
    picked = [lip[0]] if len(lip) == 1 else [lip[0], lip[-1]]
    costs = []
    for r in picked:
        t0 = time.perf_counter()
        rows = [run_one(r, metrics)]
        costs.append((time.perf_counter() - t0) / max(r.estimated_sim_seconds, 1e-3))
        store.add(rows)
        on_rows(rows)
    done = {r.params_hash for r in picked}
    return float(sum(costs) / len(costs)), [r for r in todo if r.params_hash not in done]


# --------------------------------------------------------------------------- progress


def _in_notebook() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    ip = get_ipython()
    return ip is not None and "IPKernelApp" in getattr(ip, "config", {})


class _TqdmProgress:
    """Serial path in a terminal."""

    def start(self, total: int, skipped: int) -> None:
        from tqdm.auto import tqdm

        self._bar = tqdm(total=total, initial=skipped, unit="run", desc="sweep")
        self._done = skipped

    def update(self, done: int, failed: int) -> None:
        self._bar.update(done - self._done)
        self._done = done
        if failed:
            self._bar.set_postfix(failed=failed)

    def close(self) -> None:
        self._bar.close()


class _NullProgress:
    def start(self, total: int, skipped: int) -> None: ...

    def update(self, done: int, failed: int) -> None: ...

    def close(self) -> None: ...


def _make_progress(progress: Any, serial: bool) -> tuple[Any, bool]:
    """(progress object, whether to start Dask's text bar)."""
    if progress is False or progress is None:
        return _NullProgress(), False
    if progress is True:
        if _in_notebook():
            from ismpc_edu.sweep.progress import SweepProgress

            bar = SweepProgress()
            bar.display()
            return bar, False
        if serial:
            return _TqdmProgress(), False
        return _NullProgress(), True
    for m in ("start", "update", "close"):
        if not callable(getattr(progress, m, None)):
            raise ParameterError("progress must be True, False or an object with start(), "
                                 f"update() and close(); got {progress!r}")
    return progress, False


def _dask_text_bar(futures: list, address: str) -> threading.Thread:
    """Dask's TextProgressBar in a thread (it blocks until the futures are done)."""
    from distributed.diagnostics.progressbar import TextProgressBar

    def target() -> None:
        with contextlib.suppress(Exception):
            TextProgressBar(futures, scheduler=address, interval="200ms")

    th = threading.Thread(target=target, daemon=True, name="ismpc-sweep-progress")
    th.start()
    return th


# --------------------------------------------------------------------------- Dask


@contextlib.contextmanager
def connect(scheduler: Any = None, workers: int | None = None) -> Iterator[Any]:
    """A :class:`distributed.Client`: to ``scheduler`` (an address or a Client), or to an
    embedded LocalCluster of ``workers`` processes that is closed afterwards."""
    from distributed import Client

    if scheduler is not None and not isinstance(scheduler, str):
        if isinstance(scheduler, Client):
            yield scheduler
            return
        raise ParameterError(f"scheduler must be an address, 'serial' or a Client, "
                             f"got {scheduler!r}")
    if isinstance(scheduler, str):
        if not scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
            raise ParameterError(
                f"scheduler must be an address like tcp://host:8786 or 'serial', "
                f"got {scheduler!r}")
        with Client(scheduler, set_as_default=False) as client:
            yield client
        return
    n = workers or default_workers()
    if n < 1 or n > 1024:
        raise ParameterError(f"workers must be in [1, 1024], got {n!r}")
    with local_cluster(n) as cluster, Client(cluster, set_as_default=False) as client:
        yield client


#: Dask settings of the embedded cluster: no statistical profiler in the workers (it
#: samples every 10 ms under the GIL; only a dashboard shows it) and slower bookkeeping
#: ticks (event-loop check 20 ms -> 200 ms, system monitor 0.5 s -> 2 s, the nanny's
#: memory check 0.1 s -> 1 s): measured here, an idle 1-worker cluster then burns 0.3 s
#: of CPU per 10 s instead of 1.0 s, CPU that a loaded machine takes from the runs.
QUIET = {"distributed.worker.profile.enabled": False,
         "distributed.admin.tick.interval": "200ms",
         "distributed.admin.system-monitor.interval": "2s",
         "distributed.worker.memory.monitor-interval": "1s"}


def local_cluster(n_workers: int) -> Any:
    """The embedded cluster: ``n_workers`` single-threaded worker processes, no dashboard
    (the scheduler's HTTP server, for health and metrics, on a free port: never 8787),
    with the :data:`QUIET` settings."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(QUIET):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0", scheduler_kwargs={"dashboard": False},
                            silence_logs=logging.ERROR)


@dataclass
class _Tally:
    total: int
    done: int = 0
    failed: int = 0

    def count(self, rows: list[dict[str, Any]]) -> None:
        self.done += len(rows)
        self.failed += sum(r["status"] != "ok" for r in rows)


def _run_dask(client: Any, todo: list[RunConfig], spec: SweepSpec, store: ResultStore,
              tally: _Tally, bar: Any, text_bar: bool) -> tuple[int, int]:
    """Submit the batches, collect rows as tasks finish; returns the number of Dask tasks
    and of pilot runs (run in this process to measure the cost of a run)."""
    from distributed import as_completed

    def on_rows(rows: list[dict[str, Any]]) -> None:
        tally.count(rows)
        bar.update(tally.done, tally.failed)

    from ismpc_edu.sweep.workers import ImportPackage

    client.register_plugin(ImportPackage(dart=any(r.plant == "dart" for r in todo)),
                           name=ImportPackage.name)
    n_todo = len(todo)
    cost, todo = _pilot(todo, spec.metrics, store, on_rows)
    pilot = n_todo - len(todo)
    if not todo:
        return 0, pilot
    n_workers = max(len(client.scheduler_info().get("workers", {})), 1)
    batches = make_batches(todo, cost, spec.batch_seconds, n_workers)
    token = uuid.uuid4().hex[:8]
    futures = {}
    for i, b in enumerate(batches):
        fut = client.submit(run_batch, b, spec.metrics, key=f"sweep-{b[0].plant}-{token}-{i}",
                            retries=0)
        futures[fut.key] = (fut, b)
    th = _dask_text_bar([f for f, _ in futures.values()],
                        client.scheduler.address) if text_bar else None
    try:
        for fut in as_completed([f for f, _ in futures.values()], loop=client.loop):
            batch = futures[fut.key][1]
            if fut.status == "error":
                exc = fut.exception()
                rows = [crashed_row(c, f"{type(exc).__name__}: {exc}") for c in batch]
            else:
                rows = fut.result()
            store.add(rows)
            on_rows(rows)
            fut.release()
    finally:
        for f, _ in futures.values():
            f.cancel()
        if th is not None:
            th.join(timeout=2.0)
            print()
    return len(batches), pilot


def run_sweep(spec: SweepSpec, out: str | Path | None = None, scheduler: Any = None,
              workers: int | None = None, progress: Any = True,
              flush_every: float = 1.0) -> pd.DataFrame:
    """Run a sweep (see the module docstring); return its table, one row per run.

    Parameters
    ----------
    spec : SweepSpec
        What to run.
    out : path or None
        Parquet file of the results: rows already in it are kept and their runs skipped
        (resume); new rows are written as tasks finish. None: in memory only.
    scheduler : None, "serial", address or Client
        Where to run (see the module docstring).
    workers : int or None
        Worker processes of the embedded LocalCluster (default: one per core).
    progress : bool or progress object
        See the module docstring.
    flush_every : float
        Least time between two rewrites of ``out`` (s).

    Returns
    -------
    pandas.DataFrame
        The rows of this spec's runs, in the spec's order; ``.attrs["sweep"]`` says how
        many runs there were, were skipped, ran, failed, the Dask tasks, the pilot runs
        (run here to measure a LIP run's cost) and the wall time.
    """
    if not isinstance(spec, SweepSpec):
        raise ParameterError(f"spec must be a SweepSpec, got {type(spec).__name__}")
    runs = spec.runs()
    store = ResultStore(out, flush_every=flush_every)
    finished = store.finished()
    # (a value given twice on an axis gives the same run twice: it runs once)
    todo = list({r.params_hash: r for r in runs if r.params_hash not in finished}.values())
    serial = scheduler == "serial"
    bar, text_bar = _make_progress(progress, serial)
    tally = _Tally(total=len(runs), done=len(runs) - len(todo))
    t0 = time.perf_counter()
    tasks = pilot = 0
    bar.start(len(runs), tally.done)
    try:
        if todo and serial:
            for r in todo:
                rows = [run_one(r, spec.metrics)]
                store.add(rows)
                tally.count(rows)
                bar.update(tally.done, tally.failed)
            tasks = len(todo)
        elif todo:
            with connect(scheduler, workers) as client:
                tasks, pilot = _run_dask(client, todo, spec, store, tally, bar, text_bar)
    finally:
        store.order(r.params_hash for r in runs)
        store.flush(force=True)
        bar.close()
    table = store.frame(r.params_hash for r in runs)
    failed = int((table["status"] != "ok").sum()) if len(table) else 0
    table.attrs["sweep"] = {"runs": len(runs), "skipped": len(runs) - len(todo),
                            "ran": len(todo), "failed": failed, "tasks": tasks,
                            "pilot_runs": pilot, "wall_s": time.perf_counter() - t0,
                            "runs_per_task": ((len(todo) - pilot) / tasks) if tasks else None}
    return table

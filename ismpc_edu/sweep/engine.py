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

The embedded cluster listens on 127.0.0.1 only and keeps its scratch folders in a private
temporary folder (:mod:`~ismpc_edu.sweep.cluster`). The output table is locked while the
sweep runs (:mod:`~ismpc_edu.sweep.lock`: a second writer is refused, or waits with
``wait``), and a table holding other specs' runs or rows of another package version is
refused unless ``force`` (:mod:`~ismpc_edu.sweep.provenance`).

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
import sys
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.sweep.budget import cores
from ismpc_edu.sweep.cluster import QUIET, connect, local_cluster  # noqa: F401 - the API
from ismpc_edu.sweep.lock import TableLock
from ismpc_edu.sweep.provenance import TableInfo, check_resume, describe_spec, fingerprint
from ismpc_edu.sweep.run import crashed_row, package_version, run_batch, run_one
from ismpc_edu.sweep.spec import RunConfig, SweepSpec
from ismpc_edu.sweep.store import ResultStore, remove_stale_temporaries

#: Non-empty once this process has run a warm-up run (lazy imports paid).
_WARM: list[bool] = []


def default_workers() -> int:
    """Worker processes of the embedded LocalCluster: the cores this process may use."""
    return cores()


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


def _open_store(spec: SweepSpec, runs: list[RunConfig], out: str | Path | None,
                flush_every: float, force: bool, new: bool) -> ResultStore:
    """The store of ``out`` (the caller holds its lock), checked against ``spec``
    (:func:`~ismpc_edu.sweep.provenance.check_resume`), with this spec in its metadata."""
    store = ResultStore(out, flush_every=flush_every, read=not new)
    hashes = {r.params_hash for r in runs}
    if new:  # the old file (even one that is no sweep table) is replaced at the first write
        store.reset()
    elif store.path is not None:
        remove_stale_temporaries(store.path)
        check_resume(str(store.path), store.info, store.hashes(), store.versions(), spec,
                     hashes, package_version(), force=force)
    fp = fingerprint(spec)
    mine = all(h in hashes for h in store.hashes())
    specs = {} if mine or store.info is None else dict(store.info.specs)
    if not mine and store.info is None:
        specs["unrecorded"] = {"name": "rows written without a spec fingerprint"}
    specs[fp] = describe_spec(spec)
    store.info = TableInfo(specs=specs, package_version=package_version())
    return store


def run_sweep(spec: SweepSpec, out: str | Path | None = None, scheduler: Any = None,
              workers: int | None = None, progress: Any = True,
              flush_every: float = 1.0, force: bool = False, new: bool = False,
              wait: float | None = 0.0) -> pd.DataFrame:
    """Run a sweep (see the module docstring); return its table, one row per run.

    Parameters
    ----------
    spec : SweepSpec
        What to run.
    out : path or None
        Parquet file of the results: rows already in it are kept and their runs skipped
        (resume); new rows are written as tasks finish. None: in memory only. The file
        is locked while the sweep runs (:class:`~ismpc_edu.sweep.lock.TableLock`).
    scheduler : None, "serial", address or Client
        Where to run (see the module docstring).
    workers : int or None
        Worker processes of the embedded LocalCluster (default: one per core; at most
        :data:`~ismpc_edu.sweep.budget.WORKERS_PER_CORE` per core).
    progress : bool or progress object
        See the module docstring.
    flush_every : float
        Least time between two rewrites of ``out`` (s).
    force : bool
        Add this spec's runs to ``out`` even if it holds runs of another spec or rows of
        another package version (:func:`~ismpc_edu.sweep.provenance.check_resume`).
    new : bool
        Start ``out`` anew: its rows are dropped (the old file is replaced at the first
        write).
    wait : float or None
        Seconds to wait for another sweep writing ``out`` (0: refuse at once; None: no
        limit).

    Returns
    -------
    pandas.DataFrame
        The rows of this spec's runs, in the spec's order; ``.attrs["sweep"]`` says how
        many runs there were, were skipped, ran, failed, the Dask tasks, the pilot runs
        (run here to measure a LIP run's cost), the wall time and, if ``out`` could not
        be written at the end, ``kept`` (the fallback file holding the rows) and
        ``kept_message``.

    Raises
    ------
    ParameterError
        Before any run: a spec above :data:`~ismpc_edu.sweep.budget.MAX_RUNS` runs, an
        ``out`` that is no sweep table or holds other runs (see ``force``), another
        sweep writing ``out``, a scheduler that does not answer.
    """
    if not isinstance(spec, SweepSpec):
        raise ParameterError(f"spec must be a SweepSpec, got {type(spec).__name__}")
    runs = spec.runs()
    if out is not None:
        if Path(out).suffix != ".parquet":
            raise ParameterError(f"out must end in .parquet, got {str(out)!r}")
        Path(out).parent.mkdir(parents=True, exist_ok=True)
    lock = TableLock(out, wait=wait, notify=lambda text: print(f"ismpc-edu: {text}",
                                                               file=sys.stderr)) \
        if out is not None else contextlib.nullcontext()
    with lock:
        store = _open_store(spec, runs, out, flush_every, force, new)
        return _run_locked(spec, runs, store, scheduler, workers, progress)


def _run_locked(spec: SweepSpec, runs: list[RunConfig], store: ResultStore, scheduler: Any,
                workers: int | None, progress: Any) -> pd.DataFrame:
    finished = store.finished(spec.metrics)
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
    if store.kept is not None:
        table.attrs["sweep"].update(kept=str(store.kept.path),
                                    kept_message=store.kept.message())
    return table

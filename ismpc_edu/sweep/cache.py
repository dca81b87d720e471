"""Sweeps in the notebooks: a small committed table when it exists, else run (and keep).

:func:`load_or_run` is what a notebook calls: in test mode (``ISMPC_EDU_TEST=1``, the
notebooks' ``TEST_MODE``) it runs the reduced spec in memory, on the serial path (a
cluster's start-up would cost more than the few runs); otherwise it reads the committed
Parquet file and, if that lacks runs of the spec, runs only those. A committed table is
never written: the completed table goes to a per-user cache (:func:`user_cache_path`:
``$ISMPC_EDU_CACHE`` or ``~/.cache/ismpc_edu/sweeps``, one file per spec fingerprint),
so the first full run of a notebook builds that cache and later ones just read it, and
executing a notebook leaves the repository's files as they are. Two notebooks completing
the same cache wait for each other (the table's lock) instead of losing rows.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

import pandas as pd

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.sim.safe_files import check_writable
from ismpc_edu.sweep.engine import run_sweep
from ismpc_edu.sweep.lock import TableLock
from ismpc_edu.sweep.provenance import fingerprint
from ismpc_edu.sweep.spec import SweepSpec
from ismpc_edu.sweep.store import ResultStore

#: Environment variable naming the folder of the notebooks' completed tables.
CACHE_ENV = "ISMPC_EDU_CACHE"


def test_mode() -> bool:
    """Whether the notebooks run shortened (``ISMPC_EDU_TEST=1``)."""
    return os.environ.get("ISMPC_EDU_TEST") == "1"


def user_cache_path(cache_path: str | Path, spec: SweepSpec) -> Path:
    """Where :func:`load_or_run` keeps the table of ``spec`` completed from the committed
    ``cache_path``: ``NAME-FINGERPRINT.parquet`` in ``$ISMPC_EDU_CACHE`` (default
    ``~/.cache/ismpc_edu/sweeps``)."""
    root = os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "ismpc_edu" / "sweeps"
    p = Path(cache_path)
    return Path(root) / f"{p.stem}-{fingerprint(spec)}.parquet"


def _complete(store: ResultStore, hashes: set[str], metrics) -> bool:
    return hashes <= store.finished(metrics)


def _seed(local: Path, committed: ResultStore, hashes: set[str]) -> None:
    """Start the user's table with the committed rows of this spec (once)."""
    local.parent.mkdir(parents=True, exist_ok=True)
    with TableLock(local, wait=None):
        if local.exists():
            return
        mine = [h for h in committed.hashes() if h in hashes]
        if not mine:
            return
        seed = ResultStore(local)
        seed.add(committed.frame(mine).to_dict("records"))
        seed.flush(force=True)


def load_or_run(spec: SweepSpec, cache_path: str | Path, test_spec: SweepSpec | None = None,
                **kwargs: Any) -> pd.DataFrame:
    """The table of ``spec``: from ``cache_path`` as far as it has the runs, the rest run.

    Parameters
    ----------
    spec : SweepSpec
        The full sweep of the notebook.
    cache_path : path
        Parquet file (committed next to the notebook); read, never written (the runs it
        lacks go to :func:`user_cache_path`).
    test_spec : SweepSpec, optional
        The reduced sweep run in test mode (default: ``spec`` itself).
    **kwargs
        Passed to :func:`~ismpc_edu.sweep.run_sweep` (``scheduler``, ``workers``, ...).

    Returns
    -------
    pandas.DataFrame
        One row per run of the spec used; ``.attrs["sweep"]["source"]`` is ``"cache"``
        (every run was in the committed file or the user's cache), ``"cache+run"``,
        ``"run"`` (the cache folder is not writable: run in memory, with a warning) or
        ``"test"``; ``["path"]`` is the file read.
    """
    if test_mode():
        kwargs.setdefault("scheduler", "serial")
        table = run_sweep(test_spec or spec, out=None, **kwargs)
        table.attrs["sweep"]["source"] = "test"
        return table
    runs = spec.runs()
    hashes = {r.params_hash for r in runs}
    committed = ResultStore(cache_path if Path(cache_path).is_file() else None)
    local = user_cache_path(cache_path, spec)
    for source in (committed, ResultStore(local) if local.is_file() else None):
        if source is not None and _complete(source, hashes, spec.metrics):
            table = source.frame(r.params_hash for r in runs)
            table.attrs["sweep"] = {"runs": len(runs), "skipped": len(runs), "ran": 0,
                                    "failed": int((table["status"] != "ok").sum()),
                                    "source": "cache",
                                    "path": str(source.path or cache_path)}
            return table
    try:
        local.parent.mkdir(parents=True, exist_ok=True)
        check_writable(local, "sweep cache")
    except (OSError, ParameterError) as exc:
        warnings.warn(f"the sweep cache cannot be written ({exc}); the runs are done in "
                      f"memory and not kept (set {CACHE_ENV} to a writable folder)",
                      RuntimeWarning, stacklevel=2)
        table = run_sweep(spec, out=None, **kwargs)
        table.attrs["sweep"].update(source="run", path=None)
        return table
    _seed(local, committed, hashes)
    kwargs.setdefault("wait", None)
    table = run_sweep(spec, out=local, force=True, **kwargs)
    table.attrs["sweep"].update(source="cache+run", path=str(local))
    return table

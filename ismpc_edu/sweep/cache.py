"""Sweeps in the notebooks: a small committed table when it exists, else run (and keep).

:func:`load_or_run` is what a notebook calls: in test mode (``ISMPC_EDU_TEST=1``, the
notebooks' ``TEST_MODE``) it runs the reduced spec in memory, on the serial path (a
cluster's start-up would cost more than the few runs); otherwise it reads the cached
Parquet file and runs only what the file lacks (resume), writing the new rows into it, so
the first full run of a notebook builds the cache and later ones just read it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pandas as pd

from ismpc_edu.sweep.engine import run_sweep
from ismpc_edu.sweep.spec import SweepSpec
from ismpc_edu.sweep.store import ResultStore


def test_mode() -> bool:
    """Whether the notebooks run shortened (``ISMPC_EDU_TEST=1``)."""
    return os.environ.get("ISMPC_EDU_TEST") == "1"


def load_or_run(spec: SweepSpec, cache_path: str | Path, test_spec: SweepSpec | None = None,
                **kwargs: Any) -> pd.DataFrame:
    """The table of ``spec``: from ``cache_path`` as far as it has the runs, the rest run.

    Parameters
    ----------
    spec : SweepSpec
        The full sweep of the notebook.
    cache_path : path
        Parquet file (committed next to the notebook); created or completed if needed.
    test_spec : SweepSpec, optional
        The reduced sweep run in test mode (default: ``spec`` itself).
    **kwargs
        Passed to :func:`~ismpc_edu.sweep.run_sweep` (``scheduler``, ``workers``, ...).

    Returns
    -------
    pandas.DataFrame
        One row per run of the spec used; ``.attrs["sweep"]["source"]`` is ``"cache"``
        (every run was in the file), ``"cache+run"`` or ``"test"``.
    """
    if test_mode():
        kwargs.setdefault("scheduler", "serial")
        table = run_sweep(test_spec or spec, out=None, **kwargs)
        table.attrs["sweep"]["source"] = "test"
        return table
    store = ResultStore(cache_path)
    runs = spec.runs()
    if {r.params_hash for r in runs} <= store.finished():
        table = store.frame(r.params_hash for r in runs)
        table.attrs["sweep"] = {"runs": len(runs), "skipped": len(runs), "ran": 0,
                                "failed": int((table["status"] != "ok").sum()),
                                "source": "cache", "path": str(cache_path)}
        return table
    table = run_sweep(spec, out=cache_path, **kwargs)
    table.attrs["sweep"].update(source="cache+run", path=str(cache_path))
    return table

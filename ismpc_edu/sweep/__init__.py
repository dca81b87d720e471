"""Robustness maps at scale: sweeps of closed loops on Dask, as tidy Parquet tables.

=====================  ==========================================================
module                 concept
=====================  ==========================================================
:mod:`.spec`           :class:`SweepSpec` (TOML or dataclass) -> validated runs
:mod:`.run`            one run -> one row (parameters, ``simulate --json`` metrics)
:mod:`.store`          the Parquet table: incremental atomic writes, resume
:mod:`.provenance`     the specs and version that wrote a table; resume / map checks
:mod:`.lock`           one writer per table (:class:`TableLock` on ``--out``)
:mod:`.metric_names`   the metric names a spec may give (``simulate --json`` keys)
:mod:`.budget`         a sweep's size before expansion; the workers' bound
:mod:`.cluster`        the loopback-only LocalCluster, ``connect`` with a timeout
:mod:`.engine`         :func:`run_sweep` on dask.distributed (LocalCluster or a cluster)
:mod:`.maps`           :func:`plot_map`: a metric over two parameters, faceted
:mod:`.cache`          :func:`load_or_run` for the notebooks
:mod:`.bench`          ``ismpc-edu bench --sweep``: scaling with workers, overhead
:mod:`.workers`        the worker plugin (imports the package once per worker)
:mod:`.cli`            ``ismpc-edu sweep``, ``ismpc-edu map``, ``bench --sweep``
=====================  ==========================================================

Example::

    from ismpc_edu.sweep import SweepSpec, run_sweep, plot_map
    spec = SweepSpec(scenario="random", controller=["nominal", "robust"],
                     axes={"delta_max": [0.02, 0.05, 0.08], "r": [0.02, 0.05],
                           "seed": [0, 1]})  # 24 runs
    table = run_sweep(spec, out="maps.parquet")
    plot_map(table, x="delta_max", y="r", metric="infeasible_steps")
"""

from __future__ import annotations

import importlib
from typing import Any

from ismpc_edu.core.exceptions import require_installed

require_installed(("pandas", "pyarrow", "dask", "distributed"), "sweep",
                  "sweeps (ismpc_edu.sweep)")

#: public name -> submodule (imported on first use: ``import ismpc_edu.sweep`` stays cheap,
#: pandas and dask.distributed load when a sweep is run or a table read)
_EXPORTS = {"SweepSpec": "spec", "RunConfig": "spec", "run_sweep": "engine",
            "plot_map": "maps", "map_table": "maps", "load_or_run": "cache",
            "read_table": "store"}

__all__ = list(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

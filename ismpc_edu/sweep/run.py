"""One run of a sweep, as a row of the results table (what a Dask task executes).

:func:`run_one` builds the closed loop of a :class:`~ismpc_edu.sweep.spec.RunConfig`
(:func:`~ismpc_edu.sim.simulate.run_scenario` on the LIP,
:func:`~ismpc_edu.dart.simulate_dart.run_dart_scenario` on DART), and returns one flat
row: the run's hash and status, every parameter, every key of
``SimulationResult.summary()`` (the keys of ``simulate --json``), the package version and
timing. Any exception is caught and recorded in the row (``status="error"``, ``error``):
a failing run never stops a sweep. :func:`run_batch` runs several (one Dask task).

Columns
-------
``params_hash``, ``status`` (``ok`` / ``error`` / ``crashed``), ``error``
    Key of resume; outcome; ``"Type: message"`` of a failure.
parameters
    ``plant``, ``scenario``, ``controller``, ``preset``, ``seed``, ``duration``, every
    GaitParams, RobustParams and ScenarioOptions field, and any axis named by an alias.
metrics
    The summary's keys (``infeasible_steps``, ``internally_stable``, ``fell`` on DART,
    ...). Summary keys that only echo what the controller applied and would clash with a
    parameter column are prefixed: ``applied_delta_max`` (0 for the nominal controller),
    ``applied_r`` (the slope in use, e.g. Prop. 1's r_min when ``r`` is None),
    ``applied_restriction``, ``applied_push_start``.
DART metrics
    ``infeasible_onsets``, ``infeasible_outside_band``, ``infeasible_max_deficit_m``,
    ``infeasible_causes`` (the ``infeasibility`` digest, :func:`infeasibility_columns`);
    ``seen_band_max``, ``w_band_max`` when the spec's metrics name them
    (:func:`seen_band_columns`). The ``certified`` preset runs with its own loop options
    (:func:`~ismpc_edu.dart.certification.certified_dart_options`).
``metric_set``, ``version``, ``worker``, ``elapsed_s``
    The metrics the row holds (summary keys joined by commas: every key of the summary
    for a spec without ``metrics``; resume runs a row again when a spec asks for a
    metric it lacks, or a key was added to the summary since); ``ismpc_edu`` version;
    who ran it; wall time of the whole run (build + loop + summary).
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from collections.abc import Sequence
from typing import Any

from ismpc_edu.sweep.spec import RunConfig

#: Metadata columns, first in the table.
META = ("params_hash", "status", "error")
#: Metrics of a DART run computed only when a spec asks for them (:func:`seen_band_columns`).
BAND_METRICS = ("seen_band_max", "w_band_max", "w_m_jump_max")
#: Summary keys equal to a parameter column, with the same value: dropped.
SAME_AS_PARAMETER = ("plant", "scenario", "controller")


def package_version() -> str:
    """Installed version of ismpc_edu (the ``version`` column)."""
    try:
        from importlib.metadata import version

        return version("ismpc_edu")
    except Exception:  # noqa: BLE001 - not installed: a source checkout
        return "unknown"


_VERSION = package_version()


def worker_name() -> str:
    """``host:pid`` of the process running the run."""
    return f"{socket.gethostname()}:{os.getpid()}"


def _simulate(cfg: RunConfig, want_band: bool = False):
    if cfg.plant == "lip":
        from ismpc_edu.sim.simulate import run_scenario

        return run_scenario(cfg.scenario, cfg.controller, gait=cfg.gait, robust=cfg.robust,
                            duration=cfg.duration, seed=cfg.seed,
                            scenario_options=cfg.options)
    from ismpc_edu.dart.closed_loop import DartClosedLoop

    options = None
    if cfg.preset == "certified":  # its loop options belong to the certificate
        from ismpc_edu.dart.certification import certified_dart_options

        options = certified_dart_options()
    loop = DartClosedLoop(cfg.scenario, cfg.controller, gait=cfg.gait, robust=cfg.robust,
                          duration=cfg.duration, seed=cfg.seed, options=options,
                          scenario_options=cfg.options)
    res = loop.run()
    if want_band:
        res.extra.update(seen_band_columns(res, loop.controller))
    return res


def seen_band_columns(res, controller) -> dict[str, float]:
    """``seen_band_max``: the largest band the controller saw over the run, as the
    certificate measures it (:func:`ismpc_edu.dart.infeasibility.seen_disturbance`,
    m/s^2, both axes; compare with ``delta_max``); ``w_band_max``: the largest
    ``|w - w_m|`` (the true disturbance against the mid-range, m/s^2);
    ``w_m_jump_max``: the largest change of ``w_m`` in one tick (Eq. (12), m/s^2; the
    certified loop rate-limits it to ``MIDRANGE_RATE * control_dt``)."""
    import numpy as np

    from ismpc_edu.dart.infeasibility import seen_disturbance

    seen = seen_disturbance(res, controller)
    band = seen["band"][np.isfinite(seen["band"])]
    jump = seen["jump"][np.isfinite(seen["jump"])]
    gap = np.abs(res.w - (res.w_m if controller.use_midrange else 0.0))
    gap = gap[np.isfinite(gap)]
    return {"seen_band_max": float(band.max()) if band.size else None,
            "w_band_max": float(gap.max()) if gap.size else None,
            "w_m_jump_max": float(jump.max()) if jump.size else 0.0}


def infeasibility_columns(digest: dict[str, Any] | None) -> dict[str, Any]:
    """The ``infeasibility`` digest of a DART run
    (:meth:`ismpc_edu.dart.infeasibility.InfeasibilityReport.summary`) as flat columns:
    ``infeasible_onsets``, ``infeasible_outside_band`` (events with ``|w - w_m| >
    Delta^max``), ``infeasible_max_deficit_m`` and ``infeasible_causes`` (``"cause:n"``
    joined by commas; ``""`` when every QP was feasible)."""
    if digest is None:
        return {}
    causes = digest.get("by_cause", {})
    return {"infeasible_onsets": int(digest.get("onsets", 0)),
            "infeasible_outside_band": int(digest.get("outside_band", 0)),
            "infeasible_max_deficit_m": float(digest.get("max_deficit_m", 0.0)),
            "infeasible_causes": ",".join(f"{k}:{v}" for k, v in sorted(causes.items()))}


def metric_columns(summary: dict[str, Any], params: dict[str, Any],
                   keep: Sequence[str] | None = None) -> dict[str, Any]:
    """The summary's keys as metric columns (see the module docstring for clashes)."""
    out: dict[str, Any] = {}
    for k, v in summary.items():
        if keep is not None and k not in keep:
            continue
        if k in SAME_AS_PARAMETER:
            continue
        out[f"applied_{k}" if k in params else k] = v
    return out


def run_one(cfg: RunConfig, metrics: Sequence[str] | None = None) -> dict[str, Any]:
    """Run one configuration; return its row (never raises for a failing run)."""
    t0 = time.perf_counter()
    params = cfg.full_parameters()
    row: dict[str, Any] = {"params_hash": cfg.params_hash, "status": "ok", "error": None}
    row.update(params)
    computed: Sequence[str] = metrics or ()
    try:
        want_band = cfg.plant == "dart" and metrics is not None and any(
            m in metrics for m in BAND_METRICS)
        res = _simulate(cfg, want_band)
        summary = res.summary()
        summary.update(infeasibility_columns(res.extra.get("infeasibility")))
        row.update(metric_columns(summary, params, metrics))
        computed = list(summary) if metrics is None else list(metrics)
    except Exception as exc:  # noqa: BLE001 - recorded in the row, the sweep goes on
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" (at {tb[-1].name}, {os.path.basename(tb[-1].filename)}:{tb[-1].lineno})" \
            if tb else ""
        row.update(status="error", error=f"{type(exc).__name__}: {exc}{where}")
    row.update(metric_set=",".join(sorted(computed)), version=_VERSION,
               worker=worker_name(), elapsed_s=time.perf_counter() - t0)
    return row


def run_batch(cfgs: Sequence[RunConfig], metrics: Sequence[str] | None = None
              ) -> list[dict[str, Any]]:
    """Run several configurations one after the other (one Dask task)."""
    return [run_one(c, metrics) for c in cfgs]


def crashed_row(cfg: RunConfig, error: str) -> dict[str, Any]:
    """The row of a run whose task was lost (its worker died, or the task failed outside
    the run): parameters and the error, no metrics; resume runs it again."""
    row: dict[str, Any] = {"params_hash": cfg.params_hash, "status": "crashed",
                           "error": error}
    row.update(cfg.full_parameters())
    row.update(metric_set=None, version=_VERSION, worker=None, elapsed_s=None)
    return row

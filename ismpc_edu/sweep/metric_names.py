"""The names a sweep spec may give in ``metrics``: the keys of ``simulate --json``.

The LIP keys are read from the summary of a very short LIP run (so a key added to
:meth:`~ismpc_edu.sim.result.SimulationResult.summary` is known at once); the keys only a
DART run has are listed in :data:`DART_ONLY`. :func:`check_metrics` refuses an unknown
name before any run, with the closest known names ("did you mean").
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from functools import lru_cache

from ismpc_edu.core.exceptions import ParameterError

#: Keys of a DART run's summary beyond the LIP ones (the loop's record, the
#: infeasibility digest as columns, and the band metrics a spec may ask for).
DART_ONLY = ("fell", "fall_time", "distance_m", "push_force_n", "push_point",
             "total_mass_kg", "walking_height_m", "physics_dt", "collision_detector",
             "midrange_source", "feedback", "wholebody", "seed",
             "infeasible_onsets", "infeasible_outside_band", "infeasible_max_deficit_m",
             "infeasible_causes", "seen_band_max", "w_band_max", "w_m_jump_max",
             "zmp_outside_polygon_ticks", "zmp_outside_polygon_max_m",
             "zmp_at_polygon_edge_ticks", "zmp_polygon_margin_min_m")


@lru_cache(maxsize=1)
def lip_metrics() -> tuple[str, ...]:
    """Keys of a LIP run's summary (from a 0.05 s run without disturbance)."""
    from ismpc_edu.sim.simulate import run_scenario

    return tuple(run_scenario("none", "robust", duration=0.05).summary())


def known_metrics(plants: Iterable[str] = ("lip",)) -> tuple[str, ...]:
    """The metric names of a spec running on ``plants``, sorted."""
    names = set(lip_metrics())
    if "dart" in set(plants):
        names.update(DART_ONLY)
    return tuple(sorted(names))


def check_metrics(metrics: Sequence[str] | None, plants: Iterable[str]) -> None:
    """Refuse a metric name that no run of ``plants`` reports.

    Raises
    ------
    ParameterError
        Naming the unknown metric, the closest known ones and where the list comes from.
    """
    if metrics is None:
        return
    plants = tuple(plants)
    known = known_metrics(plants)
    for m in metrics:
        if m in known:
            continue
        close = difflib.get_close_matches(m, known, n=3, cutoff=0.6)
        hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else ""
        if m in DART_ONLY:
            hint = f"; {m!r} is a metric of plant 'dart' only (this spec runs {plants})"
        raise ParameterError(f"unknown metric {m!r} in metrics{hint} (metrics are keys of "
                             f"simulate --json: {', '.join(known)})")

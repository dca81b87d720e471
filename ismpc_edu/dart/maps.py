"""Pass/fail maps of the DART NAO, nominal against robust IS-MPC (issue 9, item 4).

The sweeps run through :mod:`ismpc_edu.sweep` (Dask); the specs here are the library's,
``notebooks/data/dart_*_map.toml`` are the same specs for the CLI::

    ismpc-edu sweep notebooks/data/dart_push_map.toml --out notebooks/data/dart_push_map.parquet
    ismpc-edu map notebooks/data/dart_push_map.parquet --x push_force_n --y case --metric fell

* Push: force 0-8 N (1 N steps, ``push_acceleration = F / m``) x onset (3 phases of the
  step cycle: 0 = lift-off, 0.3 = mid single support, 0.8 = mid double support) x point of
  application (whole-body CoM, torso CoM, pelvis), 10 s each.
* Ramps: the DART course (0.2 m ramps, |slope| 1.5-1.6 deg, alternating signs), 5 seeds.

:func:`push_cases` adds the ``case`` column (``point / phase``) that puts the two push
axes on one map axis; :func:`pass_rates` summarises a table per controller.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ismpc_edu.dart.nao_description import total_mass

__all__ = ["NAO_MASS_KG", "PUSH_ACCELERATIONS", "PUSH_FORCES_N", "PUSH_PHASES",
           "PUSH_POINTS", "push_map_spec", "ramps_map_spec", "push_cases", "pass_rates",
           "cache_path"]

NAO_MASS_KG = total_mass()
PUSH_FORCES_N = tuple(float(f) for f in range(9))
#: ``F / m`` for :data:`PUSH_FORCES_N` (5 decimals, as in ``dart_push_map.toml``)
PUSH_ACCELERATIONS = (0.0, 0.19248, 0.38496, 0.57743, 0.76991, 0.96239, 1.15487, 1.34735,
                      1.53983)
PUSH_PHASES = (0.0, 0.3, 0.8)
PUSH_POINTS = ("com", "torso_com", "pelvis")
METRICS = ("fell", "fall_time", "steps_completed", "infeasible_steps", "distance_m")


def push_map_spec(test: bool = False):
    """The push sweep (module docstring); ``test``: 2 forces x 1 phase x 1 point, 3.5 s."""
    from ismpc_edu.sweep import SweepSpec

    accelerations = (0.0, PUSH_ACCELERATIONS[-1]) if test else PUSH_ACCELERATIONS
    return SweepSpec(
        plant="dart", scenario="push", preset="nao_dart", controller=["nominal", "robust"],
        duration=3.5 if test else 10.0, seed=0,
        metrics=[*METRICS, "push_force_n", "mean_lateral_com_offset"],
        axes={"push_point": ["com"] if test else list(PUSH_POINTS),
              "push_phase": [0.0] if test else list(PUSH_PHASES),
              "push_acceleration": list(accelerations)},
        name="dart_push_map")


def ramps_map_spec(test: bool = False):
    """The ramps sweep (module docstring); ``test``: 1 seed, 3 s."""
    from ismpc_edu.sweep import SweepSpec

    return SweepSpec(
        plant="dart", scenario="ramps", preset="nao_dart", controller=["nominal", "robust"],
        duration=3.0 if test else 10.0, metrics=list(METRICS),
        axes={"seed": [0] if test else [0, 1, 2, 3, 4], "ramp_length": 0.2,
              "min_slope_deg": 1.5},
        name="dart_ramps_map")


def push_cases(table):
    """The table with a ``case`` column ``"<point> / phase <phase>"`` (one map row per
    point and onset) and ``push_force_n`` rounded to 0.1 N."""
    out = table.copy()
    out["case"] = [f"{p} / phase {ph:g}" for p, ph in zip(out["push_point"], out["push_phase"],
                                                         strict=True)]
    out["push_force_n"] = out["push_force_n"].astype(float).round(1)
    return out


def pass_rates(table) -> dict[str, dict[str, Any]]:
    """Per controller: runs, runs that walked the whole duration, fraction, and the
    largest force walked at every onset and point (push tables)."""
    out: dict[str, dict[str, Any]] = {}
    for ctrl, rows in table[table["status"] == "ok"].groupby("controller"):
        walked = ~rows["fell"].astype(bool)
        d: dict[str, Any] = {"runs": int(len(rows)), "walked": int(walked.sum()),
                             "fraction": round(float(walked.mean()), 3)}
        if "push_force_n" in rows:
            forces = rows["push_force_n"].astype(float).round(1)
            ok = [f for f in sorted(forces.unique()) if walked[forces == f].all()]
            d["max_force_walked_everywhere_n"] = max(ok) if ok else None
        out[str(ctrl)] = d
    return out


def cache_path(name: str) -> Path:
    """The committed table ``name`` (e.g. ``"dart_push_map.parquet"``): ``data/name`` under
    the working directory (a notebook's), else ``notebooks/data/name`` of the source tree."""
    here = Path.cwd() / "data" / name
    if here.exists():
        return here
    return Path(__file__).resolve().parents[2] / "notebooks" / "data" / name

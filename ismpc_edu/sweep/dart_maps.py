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

The same maps under ``preset="certified"`` (``dart_*_certified.toml``) add the
infeasibility digest and the band the controller saw (:data:`CERTIFIED_METRICS`), and
held-out seeds: the ramps map runs course seeds 0-9 (the band was measured on 0-4), and
:func:`push_seeds_spec` the certificate's own push over noise seeds 0-7 (measured on
0-2). :func:`outcome_counts` splits a table into in-sample and held-out runs
(:func:`in_sample`); :func:`infeasibility_onset` says per push case where infeasible QPs
start and what band was seen there.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ismpc_edu.dart.nao_description import total_mass

__all__ = ["committed_tables", "NAO_MASS_KG", "PUSH_ACCELERATIONS", "PUSH_FORCES_N", "PUSH_PHASES",
           "PUSH_POINTS", "CERTIFIED_METRICS", "MAP_SEEDS", "CERTIFICATE_PUSH_SEEDS",
           "CERTIFICATE_RAMP_SEEDS", "HELD_OUT_PUSH_SEEDS", "HELD_OUT_RAMP_SEEDS",
           "push_map_spec", "ramps_map_spec", "push_seeds_spec", "push_cases", "pass_rates",
           "in_sample", "outcome_counts", "infeasibility_onset", "run_rows", "cache_path"]

NAO_MASS_KG = total_mass()
PUSH_FORCES_N = tuple(float(f) for f in range(9))
#: ``F / m`` for :data:`PUSH_FORCES_N` (5 decimals, as in ``dart_push_map.toml``)
PUSH_ACCELERATIONS = (0.0, 0.19248, 0.38496, 0.57743, 0.76991, 0.96239, 1.15487, 1.34735,
                      1.53983)
PUSH_PHASES = (0.0, 0.3, 0.8)
PUSH_POINTS = ("com", "torso_com", "pelvis")
METRICS = ("fell", "fall_time", "steps_completed", "infeasible_steps", "distance_m")
#: What the certified maps add (ismpc_edu.sweep.run: the infeasibility digest, the band)
DIGEST_METRICS = ("first_infeasible_time", "infeasible_onsets", "infeasible_outside_band",
                  "infeasible_max_deficit_m", "infeasible_causes", "delta_max", "r")
#: The band the controller saw (ismpc_edu.sweep.run.seen_band_columns; costly, so the
#: reduced test sweeps leave it out)
BAND_METRICS = ("seen_band_max", "w_band_max", "w_m_jump_max")
CERTIFIED_METRICS = DIGEST_METRICS + BAND_METRICS
#: Columns of :func:`run_rows`
RUN_COLUMNS = ("controller", "seed", "push_force_n", "fell", "fall_time", "steps_completed",
               "infeasible_steps", "first_infeasible_time", "seen_band_max", "w_band_max",
               "delta_max")
#: Course seeds of the ramps maps
MAP_SEEDS = (0, 1, 2, 3, 4)
#: Seeds the certificate's band was measured on (ismpc_edu.dart.certification.measure)
CERTIFICATE_PUSH_SEEDS = (0, 1, 2)
CERTIFICATE_RAMP_SEEDS = (0, 1, 2, 3, 4)
#: Held-out seeds of the certified evidence (not used to measure the band)
HELD_OUT_PUSH_SEEDS = (3, 4, 5, 6, 7)
HELD_OUT_RAMP_SEEDS = (5, 6, 7, 8, 9)
#: The push scenario's own acceleration (m/s^2, ScenarioOptions.push_acceleration)
DEFAULT_PUSH = 0.71


def _certified_metrics(test: bool) -> tuple[str, ...]:
    return DIGEST_METRICS if test else CERTIFIED_METRICS


def push_map_spec(test: bool = False, preset: str = "nao_dart"):
    """The push sweep (module docstring) under ``preset`` (``"nao_dart"``: the paper's
    gait on the NAO; ``"certified"``: the certified configuration, its r, Delta and loop
    options); ``test``: 2 forces x 1 phase x 1 point, 3.5 s (certified: 8 N only, and
    without :data:`BAND_METRICS`)."""
    from ismpc_edu.sweep import SweepSpec

    certified = preset == "certified"
    accelerations = PUSH_ACCELERATIONS
    if test:
        accelerations = PUSH_ACCELERATIONS[-1:] if certified else (0.0, PUSH_ACCELERATIONS[-1])
    return SweepSpec(
        plant="dart", scenario="push", preset=preset, controller=["nominal", "robust"],
        duration=3.5 if test else 10.0, seed=0,
        metrics=[*METRICS, "push_force_n", "mean_lateral_com_offset",
                 *(_certified_metrics(test) if certified else ())],
        axes={"push_point": ["com"] if test else list(PUSH_POINTS),
              "push_phase": [0.0] if test else list(PUSH_PHASES),
              "push_acceleration": list(accelerations)},
        name="dart_push_map" + ("_certified" if certified else ""))


def ramps_map_spec(test: bool = False, preset: str = "nao_dart",
                   seeds: tuple[int, ...] = MAP_SEEDS):
    """The ramps sweep (module docstring) under ``preset`` over the course ``seeds``;
    ``test``: 1 seed, 3 s. The certified map adds the held-out seeds
    (:data:`HELD_OUT_RAMP_SEEDS`): ``ramps_map_spec(preset="certified",
    seeds=MAP_SEEDS + HELD_OUT_RAMP_SEEDS)``."""
    from ismpc_edu.sweep import SweepSpec

    certified = preset == "certified"
    return SweepSpec(
        plant="dart", scenario="ramps", preset=preset, controller=["nominal", "robust"],
        duration=3.0 if test else 10.0,
        metrics=[*METRICS, *(_certified_metrics(test) if certified else ())],
        axes={"seed": [seeds[0]] if test else list(seeds), "ramp_length": 0.2,
              "min_slope_deg": 1.5},
        name="dart_ramps_map" + ("_certified" if certified else ""))


def push_seeds_spec(test: bool = False, preset: str = "certified",
                    seeds: tuple[int, ...] = CERTIFICATE_PUSH_SEEDS + HELD_OUT_PUSH_SEEDS):
    """The push scenario as the certificate measured it (its default push, 0.71 m/s^2
    from 2.5 s at the whole-body CoM) over sensor-noise ``seeds``: the seeds the band was
    measured on (:data:`CERTIFICATE_PUSH_SEEDS`) and held-out ones
    (:data:`HELD_OUT_PUSH_SEEDS`); ``test``: 1 seed, 3.5 s."""
    from ismpc_edu.sweep import SweepSpec

    return SweepSpec(
        plant="dart", scenario="push", preset=preset, controller=["nominal", "robust"],
        duration=3.5 if test else 10.0,
        metrics=[*METRICS, "push_force_n", *_certified_metrics(test)],
        axes={"seed": [seeds[-1]] if test else list(seeds)},
        name="dart_push_seeds" + ("_certified" if preset == "certified" else ""))


def committed_tables() -> list[tuple[str, object]]:
    """``(file name in notebooks/data, spec factory)`` of every committed DART table the
    notebooks read."""
    return [
        ("dart_push_map.parquet", push_map_spec),
        ("dart_push_map_certified.parquet", lambda: push_map_spec(preset="certified")),
        ("dart_push_seeds_certified.parquet", push_seeds_spec),
        ("dart_ramps_map.parquet", ramps_map_spec),
        ("dart_ramps_map_certified.parquet",
         lambda: ramps_map_spec(preset="certified",
                                seeds=MAP_SEEDS + HELD_OUT_RAMP_SEEDS)),
    ]


def in_sample(table) -> list[bool]:
    """Per row: whether the certificate's band was measured on this run's scenario and
    seed (push seeds :data:`CERTIFICATE_PUSH_SEEDS` at the default push, ramps seeds
    :data:`CERTIFICATE_RAMP_SEEDS`). Push-map rows with another force, onset or point
    are held out even at seed 0."""
    import pandas as pd

    out = []
    for _, row in table.iterrows():
        if row["scenario"] == "ramps":
            out.append(int(row["seed"]) in CERTIFICATE_RAMP_SEEDS)
        else:
            default = (pd.isna(row.get("push_phase")) and row.get("push_point") == "com"
                       and abs(float(row["push_acceleration"]) - DEFAULT_PUSH) < 1e-9)
            out.append(bool(default) and int(row["seed"]) in CERTIFICATE_PUSH_SEEDS)
    return out


def outcome_counts(table) -> dict[str, dict[str, Any]]:
    """Per controller: runs, walked, runs with any infeasible QP, all infeasible QPs,
    and the runs that walked with 0 infeasible QPs (the certificate's claim), split into
    ``in_sample`` and ``held_out`` (:func:`in_sample`)."""
    t = table[table["status"] == "ok"].copy()
    t["_in"] = in_sample(t)
    out: dict[str, dict[str, Any]] = {}
    for ctrl, rows in t.groupby("controller"):
        d: dict[str, Any] = {}
        for part, sub in (("in_sample", rows[rows["_in"]]), ("held_out", rows[~rows["_in"]])):
            walked = ~sub["fell"].astype(bool)
            inf = sub["infeasible_steps"].astype(int)
            d[part] = {"runs": int(len(sub)), "walked": int(walked.sum()),
                       "runs_with_infeasible": int((inf > 0).sum()),
                       "infeasible_qps": int(inf.sum()),
                       "walked_all_feasible": int((walked & (inf == 0)).sum())}
        out[str(ctrl)] = d
    return out


def infeasibility_onset(table) -> dict[str, dict[str, Any]]:
    """Per controller and push case (point / phase): the smallest force with an infeasible
    QP (N, None if none), and the largest band seen (``seen_band_max``, m/s^2; None when
    the table lacks it) over the forces below it and at it, against the ``delta_max`` of
    the certificate."""
    t = push_cases(table[table["status"] == "ok"])
    if "seen_band_max" not in t:  # a reduced test sweep
        t["seen_band_max"] = float("nan")
    out: dict[str, dict[str, Any]] = {}
    for ctrl, rows in t.groupby("controller"):
        per: dict[str, Any] = {}
        for case, sub in rows.groupby("case"):
            sub = sub.sort_values("push_force_n")
            bad = sub[sub["infeasible_steps"].astype(int) > 0]
            f0 = float(bad["push_force_n"].iloc[0]) if len(bad) else None
            below = sub[sub["push_force_n"] < f0] if f0 is not None else sub
            per[str(case)] = {
                "first_infeasible_force_n": f0,
                "seen_band_below": _round(below["seen_band_max"].max()) if len(below) else None,
                "seen_band_at": _round(bad["seen_band_max"].iloc[0]) if len(bad) else None,
                "delta_max": _round(sub["delta_max"].iloc[0])}
        out[str(ctrl)] = per
    return out


def run_rows(table):
    """The table's :data:`RUN_COLUMNS` that it has (one line per run, for display)."""
    return table[[c for c in RUN_COLUMNS if c in table.columns]]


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


def _round(v: Any) -> float | None:
    return None if v is None or v != v else round(float(v), 4)


def cache_path(name: str) -> Path:
    """The committed table ``name`` (e.g. ``"dart_push_map.parquet"``): ``data/name`` under
    the working directory (a notebook's), else ``notebooks/data/name`` of the source tree."""
    here = Path.cwd() / "data" / name
    if here.exists():
        return here
    return Path(__file__).resolve().parents[2] / "notebooks" / "data" / name

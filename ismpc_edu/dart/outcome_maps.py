"""Outcome maps: who walks, nominal against robust IS-MPC on the DART NAO, over two axes
(``python -m ismpc_edu.dart.outcome_maps``).

A map is a grid of 10 s runs of one configuration of :mod:`ismpc_edu.dart.outcomes`
(:data:`~ismpc_edu.dart.outcomes.CONFIGS`) and one scenario, for both controllers:

* ``push``: rows the phase of the step cycle at which the paper's push (0.71 m/s^2 from
  2.5 s, Sim. 1) begins (``ScenarioOptions.push_phase``: 0 lift-off, 0.3 mid single
  support, 0.8 mid double support), columns the sensor-noise seed;
* ``ramps``: rows the course seed (the ramps), columns the noise seed;
* ``*_gains`` maps (sensitivity): rows a setting of the loop (``--set`` names of
  :mod:`ismpc_edu.dart.loop_sets`): the chosen one, the observer's rate at 0.5 x and
  1.5 x, and each stabilizer part that is off turned on (:data:`SENSITIVITY_SETTINGS`),
  columns the push phase or the course seed, noise seed 0;
* ``live_push``: the live walk of notebook 07 (``DartLive``'s gait, robust parameters and
  loop): a 0.3 s push to the left on the CoM, rows the phase of the step cycle after
  2 s at which it begins, columns its force (N), noise seed 0;
* ``*_gain`` maps: rows a loop setting (``feedback="estimate"``, or the blend of
  ``feedback="blend"`` at a gain), columns the course seed (ramps) or push phase (push),
  noise seed 0.

The committed maps (:data:`MAPS_PATH`, written by ``--write``) are read by notebooks 07
and 08 (:func:`load_maps`); ``tests/test_dart_outcome_maps.py`` re-runs cells of each and
fails when they differ.

Usage::

    python -m ismpc_edu.dart.outcome_maps                  # print every map
    python -m ismpc_edu.dart.outcome_maps --maps one_gait_push --workers 2
    python -m ismpc_edu.dart.outcome_maps --write          # the committed file
    python -m ismpc_edu.dart.outcome_maps --describe       # what the committed maps show
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.sim.safe_files import write_json

__all__ = ["MapSpec", "MAP_SPECS", "MAPS_PATH", "WRITE_COMMAND", "Cell", "map_cells",
           "run_cell", "run_map", "cell_kind", "outcome_counts", "describe_map",
           "smallest_falling", "load_maps",
           "run_live_push", "main"]

#: The committed maps.
MAPS_PATH = Path(__file__).resolve().parents[1] / "share" / "dart_outcome_maps.json"
#: The command that writes them.
WRITE_COMMAND = "python -m ismpc_edu.dart.outcome_maps --write"

PHASES = (0.0, 0.2, 0.4, 0.6, 0.8)
#: Forces (N) and duration (s) of the live walk's push map.
LIVE_FORCES = (4.0, 8.0, 12.0, 16.0, 20.0)
LIVE_PUSH_S = 0.3
SEEDS = (0, 1, 2, 3, 4)
#: The loop settings of the gain maps: ``"estimate"`` or a blend gain per tick.
LOOP_SETTINGS = ("estimate", 0.5, 0.2, 0.1, 0.05, 0.02, 0.01)
#: The settings of the sensitivity maps: "chosen" or ``--set`` items ``name=value``
#: (the observer's rate around its 5 m/s^2/sqrt(s); the stabilizer's parts that are off,
#: at the values of ``ismpc_edu.dart.sensitivity.ON_VALUES`` and ``zmp_feedback`` at its
#: tuning rule's 0.5).
SENSITIVITY_SETTINGS = ("chosen", "observer_rate=2.5", "observer_rate=7.5", "dcm_gain=1.5",
                        "cop_admittance=0.3", "force_admittance=2e-05", "zmp_feedback=0.5")


@dataclass(frozen=True)
class MapSpec:
    """One map: configuration, scenario, and what its rows and columns vary.

    Attributes
    ----------
    name : str
        Key of the map.
    config : str
        Configuration of :data:`~ismpc_edu.dart.outcomes.CONFIGS`.
    scenario : str
        ``"push"`` or ``"ramps"``.
    rows, cols : str
        What the rows / columns vary: ``"phase"`` (push phase), ``"noise_seed"``,
        ``"course_seed"``, ``"force"`` (N, the live push), ``"loop"``
        (:data:`LOOP_SETTINGS`) or ``"setting"``
        (:data:`SENSITIVITY_SETTINGS`).
    row_values, col_values : tuple
        Their values.
    """

    name: str
    config: str
    scenario: str
    rows: str
    row_values: tuple
    cols: str
    col_values: tuple


MAP_SPECS: dict[str, MapSpec] = {m.name: m for m in (
    MapSpec("one_gait_push", "one_gait", "push", "phase", PHASES, "noise_seed", SEEDS),
    MapSpec("one_gait_ramps", "one_gait", "ramps", "course_seed", SEEDS, "noise_seed",
            SEEDS),
    MapSpec("one_gait_push_gain", "one_gait", "push", "loop", LOOP_SETTINGS, "phase",
            PHASES),
    MapSpec("one_gait_ramps_gain", "one_gait", "ramps", "loop", LOOP_SETTINGS,
            "course_seed", SEEDS),
    MapSpec("paper_push", "paper", "push", "phase", PHASES, "noise_seed", SEEDS),
    MapSpec("live_push", "live", "impulse", "phase", PHASES, "force", LIVE_FORCES),
    MapSpec("one_gait_push_gains", "one_gait", "push", "setting", SENSITIVITY_SETTINGS,
            "phase", PHASES),
    MapSpec("one_gait_ramps_gains", "one_gait", "ramps", "setting", SENSITIVITY_SETTINGS,
            "course_seed", SEEDS),
)}


@dataclass(frozen=True)
class Cell:
    """One run of a map: its coordinates and outcome."""

    map: str
    controller: str
    row: object
    col: object
    fell: bool
    fall_time: float | None
    infeasible: int

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _setting(spec: MapSpec, row, col) -> dict:
    """The run's arguments of :func:`~ismpc_edu.dart.outcomes.run_outcome` for a cell."""
    kw: dict = {"course_seed": 0, "noise_seed": 0, "phase": None, "loop": None,
                "setting": None}
    for axis, value in ((spec.rows, row), (spec.cols, col)):
        kw[axis] = value
    return kw


def run_live_push(controller: str, phase: float, force_n: float, duration: float = 10.0
                  ) -> tuple[bool, float | None, int]:
    """The live walk of notebook 07 (:class:`~ismpc_edu.widgets.dart_live.DartLive`'s
    gait, robust parameters and loop) pushed to the left with ``force_n`` for
    :data:`LIVE_PUSH_S` from the ``phase`` of the first step cycle after 2 s.  Returns
    (fell, fall time, infeasible QPs)."""
    from ismpc_edu.core.params import RobustParams, preset
    from ismpc_edu.dart.closed_loop import DartClosedLoop
    from ismpc_edu.dart.options import DartOptions
    from ismpc_edu.sim.scenarios import DART_DEFAULTS

    gait = preset("nao_dart")
    robust = RobustParams(delta_max=0.08, restriction="linear", proposition=1)
    loop = DartClosedLoop("none", controller, gait=gait,
                          robust=robust if controller == "robust" else None,
                          duration=duration, options=DartOptions(midrange_source="observer",
                                                                 record_joints=False))
    onset = dataclasses.replace(DART_DEFAULTS, push_start=2.0,
                                push_phase=float(phase)).onset(gait)
    while not loop.done and loop.t < onset - 1e-9:
        loop.step()
    if not loop.done:
        loop.apply_push((0.0, float(force_n), 0.0), LIVE_PUSH_S)
    res = loop.run()
    return bool(res.extra["fell"]), res.extra["fall_time"], int(res.summary()["infeasible_steps"])


def run_cell(spec: MapSpec, controller: str, row, col, duration: float = 10.0) -> Cell:
    """Run one cell of ``spec`` (10 s)."""
    if spec.scenario == "impulse":
        kw = {spec.rows: row, spec.cols: col}
        fell, fall, infeasible = run_live_push(controller, kw["phase"], kw["force"], duration)
        fall = None if fall is None else round(float(fall), 2)
        return Cell(spec.name, controller, row, col, fell, fall, infeasible)
    from ismpc_edu.dart.outcomes import CONFIGS, run_outcome
    from ismpc_edu.sim.scenarios import DART_DEFAULTS

    kw = _setting(spec, row, col)
    options = None
    if kw["loop"] is not None:
        options = CONFIGS[spec.config].options()
        if kw["loop"] == "estimate":
            options = dataclasses.replace(options, feedback="estimate")
        else:
            g = float(kw["loop"])
            options = dataclasses.replace(options, feedback="blend", blend_gains=(g, g, g))
    if kw["setting"] not in (None, "chosen"):
        from ismpc_edu.dart.loop_sets import apply_loop_sets

        name, value = str(kw["setting"]).split("=")
        options = apply_loop_sets(CONFIGS[spec.config].options(), {name: value})
    scenario_options = None
    if kw["phase"] is not None:
        scenario_options = dataclasses.replace(DART_DEFAULTS, push_phase=float(kw["phase"]))
    o = run_outcome(spec.config, spec.scenario, controller, kw["course_seed"],
                    kw["noise_seed"], duration, options=options,
                    scenario_options=scenario_options)
    fall = None if o.fall_time is None else round(float(o.fall_time), 2)
    return Cell(spec.name, controller, row, col, o.fell, fall, o.infeasible)


def map_cells(spec: MapSpec, controllers: Sequence[str] = ("nominal", "robust")) -> list:
    """The (controller, row, col) of every cell of ``spec``."""
    return [(c, r, k) for c in controllers for r in spec.row_values for k in spec.col_values]


def _run(args) -> dict:
    name, controller, row, col, duration = args
    return run_cell(MAP_SPECS[name], controller, row, col, duration).as_dict()


def run_map(name: str, workers: int = 1, duration: float = 10.0, echo=None) -> dict:
    """Every cell of the map ``name`` (:data:`MAP_SPECS`), as the committed file's entry."""
    if name not in MAP_SPECS:
        raise ParameterError(f"map must be one of {sorted(MAP_SPECS)}, got {name!r}")
    spec = MAP_SPECS[name]
    jobs = [(name, c, r, k, duration) for c, r, k in map_cells(spec)]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            cells = []
            for cell in pool.map(_run, jobs):
                cells.append(cell)
                if echo:
                    echo(cell)
    else:
        cells = []
        for j in jobs:
            cells.append(_run(j))
            if echo:
                echo(cells[-1])
    return {"spec": dataclasses.asdict(spec), "duration": duration, "cells": cells}


def cell_kind(cell: dict) -> str:
    """``"fell"``, ``"infeasible"`` (walked with some QP infeasible) or ``"clean"``."""
    if cell["fell"]:
        return "fell"
    return "infeasible" if cell["infeasible"] else "clean"


def outcome_counts(entry: dict, controller: str) -> dict[str, int]:
    """Number of runs of each :func:`cell_kind` for ``controller`` in the map ``entry``."""
    out = {"clean": 0, "infeasible": 0, "fell": 0}
    for c in entry["cells"]:
        if c["controller"] == controller:
            out[cell_kind(c)] += 1
    return out


def describe_map(entry: dict) -> list[str]:
    """One sentence per controller of what the map ``entry`` shows (its numbers are the
    file's): walked / runs, with every QP feasible, and the range of fall times."""
    spec, lines = entry["spec"], []
    for ctrl in ("nominal", "robust"):
        n = outcome_counts(entry, ctrl)
        falls = sorted(c["fall_time"] for c in entry["cells"]
                       if c["controller"] == ctrl and c["fell"])
        text = (f"{spec['config']}, {spec['scenario']}, {ctrl}: walks "
                f"{n['clean'] + n['infeasible']}/{sum(n.values())}, {n['clean']} of them "
                "with every QP feasible")
        if falls:
            span = f"{falls[0]:.2f}" if falls[0] == falls[-1] else \
                f"{falls[0]:.2f}-{falls[-1]:.2f}"
            text += f"; falls in {len(falls)} at {span} s"
        lines.append(text)
    return lines


def smallest_falling(entry: dict) -> dict[str, dict]:
    """Per controller and row: the smallest column value (e.g. force) at which the robot
    fell, None if it walked at every one."""
    out: dict[str, dict] = {}
    for ctrl in ("nominal", "robust"):
        per: dict = {}
        for row in entry["spec"]["row_values"]:
            falls = [c["col"] for c in entry["cells"] if c["controller"] == ctrl
                     and c["row"] == row and c["fell"]]
            per[row] = min(falls) if falls else None
        out[ctrl] = per
    return out


def load_maps(path: Path | str = MAPS_PATH) -> dict:
    """The committed maps: ``{name: {"spec", "duration", "cells"}}``."""
    return json.loads(Path(path).read_text(encoding="utf-8"))["maps"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m ismpc_edu.dart.outcome_maps",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--maps", nargs="+", default=list(MAP_SPECS), choices=list(MAP_SPECS))
    p.add_argument("--workers", type=int, default=1, help="processes (1-8)")
    p.add_argument("--write", action="store_true",
                   help=f"write the maps to {MAPS_PATH.name} (the committed file)")
    p.add_argument("--describe", action="store_true",
                   help="print what the committed maps show (no run)")
    a = p.parse_args(argv)
    if a.describe:
        committed = load_maps()
        for name in a.maps:
            print(f"{name}:")
            for line in describe_map(committed[name]):
                print(f"  {line}")
        return 0
    if not 1 <= a.workers <= 8:
        raise ParameterError(f"--workers must be in [1, 8], got {a.workers}")
    maps = {}
    for name in a.maps:
        maps[name] = run_map(name, a.workers, echo=lambda c: print(
            f"{c['map']:22s} {c['controller']:8s} {c['row']!s:9s} {c['col']!s:5s} "
            f"{'falls' if c['fell'] else 'walks'} {c['fall_time'] or '-'!s:6s} "
            f"infeasible {c['infeasible']}", flush=True))
    if a.write:
        old = load_maps() if MAPS_PATH.exists() else {}
        old.update(maps)
        write_json(MAPS_PATH, {"command": WRITE_COMMAND, "maps": old})
        print(f"wrote {MAPS_PATH}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

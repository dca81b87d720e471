"""Command line: ismpc-edu {bounds, simulate, bench, sweep, map, theorem, course} (--json
for plain data).

Every value is checked before any work; a bad one is an error naming the option or the
--set name you gave, with its allowed range (exit code 2). Output files (--save, --figure,
--html, --out) are checked to be writable before the run (exit code 2 naming the path);
an existing output file is replaced and the command says so ("replaced FILE"); if
writing fails after the run (a full disk), the result is written to a fallback file
whose name is printed (exit code 1). "ismpc-edu SUBCOMMAND --help" lists the options with
their defaults and units.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ismpc_edu.cli.args import (
    SEED_MAX,
    assignment,
    bounded_float,
    bounded_int,
    finish_parser,
    output_file,
    parameters_epilog,
    resolve_sets,
    warn,
    warn_unused,
)
from ismpc_edu.core.exceptions import MissingExtraError, ParameterError
from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.params import PRESETS, RobustParams, preset
from ismpc_edu.sim.scenarios import CONTROLLERS, SCENARIOS, make_scenario


def _print(data: dict[str, Any], as_json: bool, title: str) -> None:
    if as_json:
        print(json.dumps(data, default=lambda o: getattr(o, "item", lambda: str(o))()))
        return
    print(title)
    for k, v in data.items():
        if isinstance(v, dict):
            print(f"  {k}:")
            for k2, v2 in v.items():
                print(f"    {k2}: {v2}")
        elif isinstance(v, float):
            print(f"  {k}: {v:.6g}")
        else:
            print(f"  {k}: {v}")


def cmd_bounds(args: argparse.Namespace) -> int:
    gait = preset(args.preset)
    robust = RobustParams(delta_max=args.delta_max,
                          proposition=2 if args.constant_midrange else 1)
    sets = resolve_sets(args.set, gait, robust)
    gait, robust = sets.gait, sets.robust
    # --set bound_form=... is --form; the restriction's own fields do not enter Eqs. (22)-(23)
    form = robust.bound_form if "bound_form" in sets.given else args.form
    unused = [item for name, item in sets.given.items()
              if name in ("restriction", "r", "saturation", "time_constant", "robust_stability")]
    if unused:
        warn(f"--set {', '.join(unused)} has no effect on bounds (Eqs. (20), (22)-(23) "
             "depend on the gait, delta_max, proposition and the form only)")
    b = restriction_slope_bounds(gait, robust.delta_max, robust.proposition, form=form)
    data = b.as_dict()
    _print(data, args.json, f"Bounds on r (Prop. {b.proposition}, Eq. "
                            f"{22 if b.proposition == 1 else 23}), preset {args.preset}:")
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    # the paper's z_c = 0.33 m is out of the DART NAO's reach: its preset is nao_dart
    name = "nao_dart" if args.plant == "dart" and args.preset == "paper" else args.preset
    gait = preset(name)
    if args.html and args.plant != "dart":
        raise ParameterError("--html needs --plant dart (it records the DART robot)")
    if args.figure and (args.plant != "dart" or args.scenario not in ("push", "ramps")):
        raise ParameterError("--figure needs --plant dart and --scenario push (Fig. 3) or "
                             "ramps (Fig. 4)")
    base = make_scenario(args.scenario, gait, seed=args.seed, duration=args.duration).robust
    items, loop_items = args.set, {}
    if args.plant == "dart":  # the DART loop's gains (ismpc_edu.dart.loop_sets)
        from ismpc_edu.dart.loop_sets import split_loop_sets

        items, loop_items = split_loop_sets(args.set)
    sets = resolve_sets(items, gait, base, scenario_knobs=True)
    gait, robust = sets.gait, sets.robust
    # the scenario again, with the --set gait and knobs (validated before any run)
    make_scenario(args.scenario, gait, seed=args.seed, duration=args.duration,
                  options=sets.scenario)
    warn_unused(sets, args.controller, args.scenario)
    if args.preset == "certified" and not sets.robust_items():
        # the certified r (exact Props. 1-2), unless --set gives robust parameters
        from ismpc_edu.dart.certification import certified_robust

        robust = certified_robust(args.scenario, gait)
    if args.preset == "one_gait" and not sets.robust_items():
        from ismpc_edu.dart.certification import one_gait_robust

        robust = one_gait_robust(args.scenario, gait)
    if args.plant == "lip":
        from ismpc_edu.sim.simulate import run_scenario

        res = run_scenario(args.scenario, args.controller, gait=gait, robust=robust,
                           duration=args.duration, seed=args.seed, solver=args.solver,
                           midrange_source=sets.midrange_source,
                           scenario_options=sets.scenario)
    else:
        from ismpc_edu.dart.options import DartOptions
        from ismpc_edu.dart.simulate_dart import run_dart_scenario

        if args.preset == "certified":  # its loop options belong to the certificate
            from ismpc_edu.dart.certification import certified_dart_options

            options = certified_dart_options(sets.midrange_source)
        elif args.preset == "one_gait":  # w_m rate-limited, as its bounds assume
            from ismpc_edu.dart.certification import one_gait_dart_options

            options = one_gait_dart_options(sets.midrange_source)
        else:
            options = DartOptions(midrange_source=sets.midrange_source)
        from ismpc_edu.dart.loop_sets import apply_loop_sets

        options = apply_loop_sets(options, loop_items)
        kw = dict(gait=gait, robust=robust, duration=args.duration, seed=args.seed,
                  solver=args.solver, progress=not args.json, options=options,
                  scenario_options=_dart_scenario_options(sets.scenario, sets.given))
        if args.html:
            from ismpc_edu.viz.dart_recording import record_dart_scenario

            res = record_dart_scenario(args.scenario, args.controller, every=3, **kw)
        else:
            res = run_dart_scenario(args.scenario, args.controller, **kw)
    say = _confirm(args.json)
    out = _Outputs(say)
    if args.figure:
        from ismpc_edu.viz.paper_figures import save_paper_figure

        other = "robust" if args.controller == "nominal" else "nominal"
        runs = {args.controller: res, other: run_dart_scenario(args.scenario, other, **kw)}
        loop_terrain = _dart_terrain(args.scenario, gait, args.seed, kw["scenario_options"])
        path = out.write(args.figure, lambda p: save_paper_figure(
            p, args.scenario, runs["nominal"], runs["robust"], terrain=loop_terrain))
        say(f"wrote {path}: Fig. {3 if args.scenario == 'push' else 4} from the DART "
            f"runs, nominal and robust side by side")
    if args.html:
        from ismpc_edu.viz.recording import write_html

        path = out.write(args.html, lambda p: write_html(
            [res.extra["recording"]], p,
            title=f"{args.controller} IS-MPC, {args.scenario} (DART)"))
        say(f"wrote {path}: MeshCat page of the run "
            f"({os.path.getsize(path) / 1e6:.1f} MB, open it in a browser)")
    if args.save:
        path = out.write(args.save, lambda p: _save_result(res, str(p)))
        say(f"wrote {path}: {res.t.size} samples (t = {res.t[0]:g} .. {res.t[-1]:g} s)"
            + (f" and {len(res.events)} infeasibility events" if args.save.endswith(".json")
               else ""))
    data = res.summary()
    if "infeasibility" in res.extra:  # why each infeasible QP was (ismpc_edu.dart.infeasibility)
        data["infeasibility"] = res.extra["infeasibility"]
    if args.events and args.json:
        data["events"] = [{"t": ev.t, "axis": ev.axis, "reason": ev.reason}
                          for ev in res.events[:20]]
    elif args.events:
        for ev in res.events[:20]:
            print(f"  infeasible t={ev.t:.2f} {ev.axis}: {ev.reason}")
    _print(data, args.json, f"{args.controller} IS-MPC, scenario {args.scenario}, "
                            f"plant {args.plant}:")
    return out.exit_code()


class _Outputs:
    """The output files of a command: each written atomically; an existing one replaced
    and said so; one that cannot be written after the run kept in a fallback file
    (:func:`ismpc_edu.sim.safe_files.write_keeping`), said on stderr, exit code 1."""

    def __init__(self, say: Callable[[str], None]) -> None:
        self.say = say
        self.failed: list[str] = []

    def write(self, path: str, write: Callable[[Path], None]) -> str:
        """Write ``path`` with ``write(temporary_path)``; return the path written."""
        from ismpc_edu.sim.safe_files import write_keeping

        existed = os.path.exists(path)
        done = write_keeping(path, write)
        if done.kept_elsewhere:
            self.failed.append(done.message())
            print(f"ismpc-edu: error: {done.message()}", file=sys.stderr)
        elif existed:
            self.say(f"replaced {path}")
        return str(done.path)

    def exit_code(self) -> int:
        return 1 if self.failed else 0


def _loop_epilog() -> str:
    """The DART loop's ``--set`` names (empty when dartpy is not installed)."""
    try:
        from ismpc_edu.dart.loop_sets import loop_sets_epilog
    except ImportError:  # pragma: no cover
        return ""
    return loop_sets_epilog()


def _dart_terrain(scenario: str, gait, seed: int, options):
    """The DART ramps of a scenario (for Fig. 4), None for flat ground."""
    from ismpc_edu.dart.scene import terrain_from_disturbance
    from ismpc_edu.sim.scenarios import DART_DEFAULTS

    sc = make_scenario(scenario, gait, seed=seed, options=options or DART_DEFAULTS)
    return terrain_from_disturbance(sc.disturbance)


def _dart_scenario_options(options, given=()):
    """The DART plant's scenario knobs: :data:`~ismpc_edu.sim.scenarios.DART_DEFAULTS` with
    the fields that ``--set`` gave (``given``: their names; a value equal to the LIP
    default, e.g. ``min_slope_deg=0``, is kept)."""
    import dataclasses

    from ismpc_edu.sim.scenarios import DART_DEFAULTS

    if options is None:
        return None
    changed = {f.name: getattr(options, f.name) for f in dataclasses.fields(options)
               if f.name in given}
    return dataclasses.replace(DART_DEFAULTS, **changed)


def _confirm(as_json: bool):
    """Where confirmations go: stdout, or stderr when stdout carries the JSON."""
    stream = sys.stderr if as_json else sys.stdout
    return lambda text: print(text, file=stream)


def _save_result(res, path: str) -> None:
    """Write the run's time series: ``.json`` (with events), ``.csv`` or ``.npz``."""
    if path.endswith(".json"):
        res.to_json(path)
    elif path.endswith(".csv"):
        res.to_csv(path)
    elif res.plant == "dart":
        from ismpc_edu.dart.simulate_dart import save_dart_npz

        save_dart_npz(res, path)
    else:
        res.to_npz(path)


def cmd_bench(args: argparse.Namespace) -> int:
    if getattr(args, "sweep", False):
        from ismpc_edu.cli.sweep import cmd_bench_sweep

        return cmd_bench_sweep(args)
    if getattr(args, "browser", False):
        from ismpc_edu.bench.browser import run_browser_bench

        data = run_browser_bench()
        _print(data, args.json, "Browser benchmark (JupyterLab + chromium, key press -> "
                                "redrawn figure, ms):")
        return 0
    from ismpc_edu.bench.run import run_bench

    data = run_bench(duration=args.duration, include_dart=args.dart)
    _print(data, args.json, "Benchmark (same recorded QP sequence for every backend):")
    return 0


def cmd_course(args: argparse.Namespace) -> int:
    from ismpc_edu.course.exercises import grading

    if args.action == "generate":
        path = grading.generate(args.dir)
        _print({"student_notebook": str(path),
                "source_notebook": str(Path(args.dir).resolve() / "source" / grading.ASSIGNMENT
                                       / f"{grading.ASSIGNMENT}.ipynb")},
               args.json, "nbgrader assignment (give students the student notebook):")
        return 0
    if not args.student or not args.submission:
        raise ParameterError("course grade needs --student NAME and --submission FILE.ipynb")
    report = grading.grade(args.dir, args.student, args.submission)
    _print(report.as_dict(), args.json, f"Autograded ({report.score:g} / "
                                        f"{report.max_score:g} points):")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from ismpc_edu import __version__

    p = argparse.ArgumentParser(prog="ismpc-edu", description=__doc__)
    p.add_argument("--version", action="version", version=f"ismpc-edu {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("bounds", help="Prop. 1/2 bounds on the restriction slope r",
                       epilog=parameters_epilog(defaults={
                           "delta_max": "--delta-max",
                           "proposition": "1; 2 with --constant-midrange"}))
    b.add_argument("--preset", default="paper", choices=sorted(PRESETS), help="gait preset")
    b.add_argument("--delta-max", type=bounded_float(0.0, 20.0, "m/s^2"), default=0.08,
                   help="disturbance range amplitude Delta^max, Eq. (11) (m/s^2)")
    b.add_argument("--constant-midrange", action="store_true",
                   help="constant mid-range disturbance: Prop. 2 / Eq. (23)")
    b.add_argument("--form", default="paper", choices=["paper", "exact"],
                   help="paper: Eqs. (22)-(23) as printed; exact: corrected beta "
                        "(see docs/paper_check.md)")
    b.add_argument("--set", action="append", metavar="NAME=VALUE", type=assignment,
                   help="change a parameter (repeatable; names below)")
    b.add_argument("--json", action="store_true", help="print JSON")
    b.set_defaults(func=cmd_bounds)

    s = sub.add_parser("simulate", help="closed-loop simulation of a scenario",
                       epilog=parameters_epilog(scenario_knobs=True) + "\n"
                       + _loop_epilog())
    s.add_argument("--plant", default="lip", choices=["lip", "dart"],
                   help="lip: linear inverted pendulum; dart: full-body NAO in DART")
    s.add_argument("--scenario", default="push", choices=SCENARIOS,
                   help="push (Sim. 1), ramps (Sim. 2), random class member, none")
    s.add_argument("--controller", default="robust", choices=CONTROLLERS,
                   help="nominal IS-MPC or robust IS-MPC (Eqs. 15, 18)")
    s.add_argument("--preset", default="paper", choices=sorted(PRESETS),
                   help="gait preset (with --plant dart, 'paper' means 'nao_dart')")
    s.add_argument("--duration", type=bounded_float(0.01, 600.0, "s"), default=10.0,
                   help="simulated time (s)")
    s.add_argument("--seed", type=bounded_int(0, SEED_MAX), default=0,
                   help="seed of the random scenario parts (ramps, random)")
    s.add_argument("--solver", default="daqp", choices=["daqp", "cvxpy"],
                   help="QP solver: daqp (fast) or cvxpy + Clarabel (reference)")
    s.add_argument("--set", action="append", metavar="NAME=VALUE", type=assignment,
                   help="change a parameter (repeatable; names below)")
    s.add_argument("--html", metavar="FILE", type=output_file(".html"),
                   help="write a MeshCat page of the run (--plant dart)")
    s.add_argument("--events", action="store_true",
                   help="list the first 20 infeasibilities (with --json: an 'events' key)")
    s.add_argument("--figure", metavar="FILE", type=output_file(".png", ".pdf", ".svg"),
                   help="with --plant dart: write the paper's Fig. 3 (push) or Fig. 4 "
                        "(ramps) from the DART runs of both controllers")
    s.add_argument("--save", metavar="FILE", type=output_file(".json", ".csv", ".npz"),
                   help="write the time series to FILE (.json with events, .csv or .npz)")
    s.add_argument("--json", action="store_true", help="print JSON")
    s.set_defaults(func=cmd_simulate)

    c = sub.add_parser("bench", help="benchmarks (medians side by side)")
    c.add_argument("--duration", type=bounded_float(0.1, 600.0, "s"), default=10.0,
                   help="simulated time of the recorded and timed closed loops (s)")
    c.add_argument("--dart", action="store_true", help="include the DART benchmark")
    c.add_argument("--browser", action="store_true",
                   help="real-browser benchmark of the dashboards' sliders (JupyterLab + "
                        "Debian chromium; a few minutes)")
    c.add_argument("--json", action="store_true", help="print JSON")
    c.set_defaults(func=cmd_bench)

    g = sub.add_parser("course", help="instructor workflow (nbgrader): student version, grading")
    g.add_argument("action", choices=["generate", "grade"],
                   help="generate: course dir + student version; grade: autograde one")
    g.add_argument("--submission", help="filled-in student notebook (grade)")
    g.add_argument("--dir", default="course", help="nbgrader course directory")
    g.add_argument("--student", help="student id (grade): letters, digits, _")
    g.add_argument("--json", action="store_true", help="print JSON")
    g.set_defaults(func=cmd_course)

    from ismpc_edu.cli.sweep import add_sweep_commands
    from ismpc_edu.cli.theorem import add_parser as add_theorem_parser

    add_sweep_commands(sub, c)  # sweep, map, bench --sweep
    add_theorem_parser(sub)
    return finish_parser(p)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a rejected option (2, message printed)
        return int(exc.code or 0)
    try:
        return args.func(args)
    except ParameterError as exc:
        print(f"ismpc-edu: error: {_with_aliases(str(exc), args)}", file=sys.stderr)
        return 2
    except MissingExtraError as exc:
        print(f"ismpc-edu: error: {exc}", file=sys.stderr)
        return 2


def _with_aliases(message: str, args: argparse.Namespace) -> str:
    """Add which field a ``--set`` alias stands for when the message names the field
    but not what the user typed (e.g. ``z_c`` -> ``com_height``)."""
    from ismpc_edu.sim.overrides import canonical_name

    notes = []
    for item in getattr(args, "set", None) or []:
        key = item.split("=", 1)[0].strip()
        name = canonical_name(key)
        if name and name != key and key not in message and name in message:
            notes.append(f"--set {item} sets {name}")
    return message + (f" ({'; '.join(notes)})" if notes else "")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

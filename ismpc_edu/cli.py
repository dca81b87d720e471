"""Command line: ``ismpc-edu {bounds, simulate, bench}`` (``--json`` for plain data)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .exceptions import ParameterError
from .feasibility import restriction_slope_bounds
from .params import PRESETS, RobustParams, apply_overrides, preset
from .scenarios import CONTROLLERS, SCENARIOS, make_scenario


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
    gait, robust = apply_overrides(gait, robust, args.set or [])
    b = restriction_slope_bounds(gait, robust.delta_max, robust.proposition, form=args.form)
    data = b.as_dict()
    _print(data, args.json, f"Bounds on r (Prop. {b.proposition}, Eq. "
                            f"{22 if b.proposition == 1 else 23}), preset {args.preset}:")
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    # the paper's z_c = 0.33 m is out of the DART NAO's reach: its preset is nao_dart
    name = "nao_dart" if args.plant == "dart" and args.preset == "paper" else args.preset
    gait = preset(name)
    sc = make_scenario(args.scenario, gait, seed=args.seed, duration=args.duration)
    gait, robust = apply_overrides(gait, sc.robust, args.set or [])
    if args.save and not args.save.endswith((".json", ".csv", ".npz")):
        raise ParameterError(f"--save must end in .json, .csv or .npz, got {args.save!r}")
    if args.html and args.plant != "dart":
        raise ParameterError("--html needs --plant dart (it records the DART robot)")
    if args.plant == "lip":
        from .simulate import run_scenario

        res = run_scenario(args.scenario, args.controller, gait=gait, robust=robust,
                           duration=args.duration, seed=args.seed, solver=args.solver)
    else:
        from .dart.simulate_dart import DartOptions, run_dart_scenario

        opts = DartOptions(record_every=3 if args.html else 0)
        res = run_dart_scenario(args.scenario, args.controller, gait=gait, robust=robust,
                                duration=args.duration, seed=args.seed,
                                progress=not args.json, options=opts)
    if args.html:
        from .viz.recording import write_html

        write_html([res.extra["recording"]], args.html,
                   title=f"{args.controller} IS-MPC, {args.scenario} (DART)")
    if args.save:
        _save_result(res, args.save)
    data = res.summary()
    if args.events and not args.json:
        for ev in res.events[:20]:
            print(f"  infeasible t={ev.t:.2f} {ev.axis}: {ev.reason}")
    _print(data, args.json, f"{args.controller} IS-MPC, scenario {args.scenario}, "
                            f"plant {args.plant}:")
    return 0


def _save_result(res, path: str) -> None:
    """Write the run's time series: ``.json`` (with events), ``.csv`` or ``.npz``."""
    if path.endswith(".json"):
        res.to_json(path)
    elif path.endswith(".csv"):
        res.to_csv(path)
    elif path.endswith(".npz"):
        res.to_npz(path)
    else:
        raise ParameterError(f"--save must end in .json, .csv or .npz, got {path!r}")


def cmd_bench(args: argparse.Namespace) -> int:
    if args.browser:
        from .browser_bench import run_browser_bench

        data = run_browser_bench()
        _print(data, args.json, "Browser benchmark (JupyterLab + chromium, key press -> "
                                "redrawn figure, ms):")
        return 0
    from .bench import run_bench

    data = run_bench(duration=args.duration, include_dart=args.dart)
    _print(data, args.json, "Benchmark (same recorded QP sequence for every backend):")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ismpc-edu", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("bounds", help="Prop. 1/2 bounds on the restriction slope r")
    b.add_argument("--preset", default="paper", choices=sorted(PRESETS))
    b.add_argument("--delta-max", type=float, default=0.08, help="Delta^max (m/s^2)")
    b.add_argument("--constant-midrange", action="store_true",
                   help="constant mid-range disturbance: Prop. 2 / Eq. (23)")
    b.add_argument("--form", default="paper", choices=["paper", "exact"],
                   help="paper: Eqs. (22)-(23) as printed; exact: corrected beta "
                        "(see docs/paper_check.md)")
    b.add_argument("--set", action="append", metavar="NAME=VALUE")
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=cmd_bounds)

    s = sub.add_parser("simulate", help="closed-loop simulation of a scenario")
    s.add_argument("--plant", default="lip", choices=["lip", "dart"])
    s.add_argument("--scenario", default="push", choices=SCENARIOS)
    s.add_argument("--controller", default="robust", choices=CONTROLLERS)
    s.add_argument("--preset", default="paper", choices=sorted(PRESETS),
                   help="gait preset (with --plant dart, 'paper' means 'nao_dart')")
    s.add_argument("--duration", type=float, default=10.0)
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--solver", default="daqp", choices=["daqp", "cvxpy"])
    s.add_argument("--set", action="append", metavar="NAME=VALUE")
    s.add_argument("--html", metavar="FILE", help="write a MeshCat page of the run")
    s.add_argument("--events", action="store_true", help="list the first infeasibilities")
    s.add_argument("--save", metavar="FILE",
                   help="write the time series to FILE (.json with events, .csv or .npz)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_simulate)

    c = sub.add_parser("bench", help="benchmarks (medians side by side)")
    c.add_argument("--duration", type=float, default=10.0)
    c.add_argument("--dart", action="store_true", help="include the DART benchmark")
    c.add_argument("--browser", action="store_true",
                   help="real-browser benchmark of the dashboards' sliders (JupyterLab + "
                        "Debian chromium; a few minutes)")
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=cmd_bench)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ParameterError as exc:
        print(f"ismpc-edu: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

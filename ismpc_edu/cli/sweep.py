"""The sweep commands of the CLI: ``ismpc-edu sweep``, ``ismpc-edu map`` and
``ismpc-edu bench --sweep`` (the parser of :mod:`ismpc_edu.cli.main` calls
:func:`add_sweep_commands`)."""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any


def _dump(data: dict[str, Any]) -> str:
    return json.dumps(data, default=lambda o: getattr(o, "item", lambda: str(o))())


def _say(text: str) -> None:
    print(f"ismpc-edu: {text}", file=sys.stderr)


def cmd_sweep(args: argparse.Namespace) -> int:
    from ismpc_edu.sim.safe_files import check_writable
    from ismpc_edu.sweep.budget import bounded_workers, check_budget, estimate
    from ismpc_edu.sweep.engine import run_sweep
    from ismpc_edu.sweep.spec import SweepSpec

    spec = SweepSpec.from_toml(args.spec)  # every value and metric name checked
    check_writable(args.out, "--out")
    scheduler = args.scheduler
    workers = args.workers
    if scheduler == "serial":
        shown: int | None = 1
    elif scheduler is None:
        workers, note = bounded_workers(args.workers)
        if note:
            _say(f"warning: {note}")
        shown = workers
    else:
        if args.workers is not None:
            _say(f"warning: --workers {args.workers} has no effect with --scheduler "
                 f"(the cluster has its own workers)")
        shown = None
    line = check_budget(estimate(spec), shown, args.yes)  # before expanding the spec
    if not args.json:
        print(f"sweep {spec.name or args.spec}: {line}", file=sys.stderr)
    if args.new and os.path.exists(args.out):
        _say(f"--new: {args.out} is started anew (its rows are dropped)")
    table = run_sweep(spec, out=args.out, scheduler=scheduler, workers=workers,
                      progress=not args.json and not args.no_progress, force=args.force,
                      new=args.new, wait=args.wait)
    info = dict(table.attrs["sweep"])
    info["statuses"] = {str(k): int(v) for k, v in table["status"].value_counts().items()}
    info["out"] = info.get("kept", args.out)
    ran = info["ran"]
    info["runs_per_s"] = ran / info["wall_s"] if ran and info["wall_s"] > 0 else None
    if args.json:
        print(_dump(info))
    else:
        print(f"sweep {spec.name or args.spec}: {info['runs']} runs "
              f"({info['skipped']} already in {args.out}, {ran} run in {info['tasks']} "
              f"tasks, {info['wall_s']:.1f} s); statuses {info['statuses']}")
        errors = table[table["status"] != "ok"]
        for _, row in errors.head(5).iterrows():
            print(f"  {row['status']}: {row['error']}")
    if "kept" in info:
        _say(f"error: {info['kept_message']}")
        return 1
    return 0


def cmd_map(args: argparse.Namespace) -> int:
    from ismpc_edu.sim.safe_files import write_keeping
    from ismpc_edu.sweep.maps import map_table, plot_map
    from ismpc_edu.sweep.provenance import check_single
    from ismpc_edu.sweep.store import read_info, read_table

    table = read_table(args.table)
    check_single(args.table, read_info(args.table),
                 table["version"] if "version" in table.columns else (), force=args.force)
    facet = None if args.facet in ("", "none") else args.facet
    grids = map_table(table, args.x, args.y, args.metric, facet=facet, agg=args.agg)
    written = None
    if args.figure:
        fig = plot_map(table, args.x, args.y, args.metric, facet=facet, agg=args.agg)
        existed = os.path.exists(args.figure)
        written = write_keeping(args.figure, lambda p: fig.savefig(p, dpi=110))
        if existed and not written.kept_elsewhere:
            _say(f"replaced {args.figure}")
    figure = str(written.path) if written else None
    if args.json:
        print(_dump({"x": args.x, "y": args.y, "metric": args.metric, "agg": args.agg,
                     "facets": {str(k): {"x": [*g.columns], "y": [*g.index],
                                         "values": g.to_numpy(dtype=float).tolist()}
                                for k, g in grids.items()},
                     "figure": figure}))
    else:
        for k, g in grids.items():
            print(f"{args.metric} ({args.agg}) over {args.x} x {args.y}"
                  + (f", {facet} = {k}" if facet else "") + ":")
            print(g.to_string(float_format=lambda v: f"{v:.4g}"))
        if args.figure:
            print(f"figure: {figure}")
    if written is not None and written.kept_elsewhere:
        _say(f"error: {written.message()}")
        return 1
    return 0


def cmd_bench_sweep(args: argparse.Namespace) -> int:
    from ismpc_edu.bench.sweep import bench_sweep

    data = bench_sweep(repeats=args.sweep_repeats)
    if args.json:
        print(_dump(data))
    else:
        print("Sweep benchmark (200 LIP runs; bare loop, then 1 and 2 Dask workers):")
        for k, v in data.items():
            print(f"  {k}: {v}")
    return 0


def add_sweep_commands(sub: Any, bench: argparse.ArgumentParser) -> None:
    """Add ``sweep`` and ``map`` to the sub-commands, and ``--sweep`` to ``bench``."""
    from ismpc_edu.cli.args import bounded_float, bounded_int, output_file

    s = sub.add_parser("sweep", help="run a sweep spec (TOML) on Dask into a Parquet table")
    s.add_argument("spec", metavar="SPEC.toml", help="sweep spec (see ismpc_edu.sweep.spec)")
    s.add_argument("--out", required=True, metavar="FILE.parquet",
                   type=output_file(".parquet"),
                   help="results table; runs already in it are skipped (resume)")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="tcp://host:8786 of a running Dask scheduler, or 'serial' (no "
                        "Dask); default: a local cluster sized to this machine")
    s.add_argument("--workers", type=bounded_int(1, 1024), default=None,
                   help="worker processes of the local cluster (default: one per core; "
                        "more than 4 per core are lowered to 4 per core, with a warning)")
    s.add_argument("--yes", action="store_true",
                   help="run a sweep estimated above 30 min (the size line says how many "
                        "runs and about how long; above 1000000 runs a spec is refused)")
    s.add_argument("--force", action="store_true",
                   help="add to --out even if it holds runs of another spec or rows of "
                        "another ismpc_edu version (a map of it then needs --force)")
    s.add_argument("--new", action="store_true",
                   help="start --out anew: its rows are dropped")
    s.add_argument("--wait", type=bounded_float(0.0, 86400.0, "s"), default=0.0,
                   metavar="SECONDS",
                   help="if another sweep is writing --out, wait this long for it (then "
                        "resume from its rows) instead of stopping at once")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.add_argument("--json", action="store_true", help="print the summary as JSON")
    s.set_defaults(func=cmd_sweep)

    m = sub.add_parser("map", help="draw a map of a metric from a sweep table")
    m.add_argument("table", metavar="TABLE.parquet",
                   help="a sweep table (written by ismpc-edu sweep --out)")
    m.add_argument("--x", required=True, help="column on the x axis (e.g. delta_max)")
    m.add_argument("--y", required=True, help="column on the y axis (e.g. r)")
    m.add_argument("--metric", required=True,
                   help="metric column (a key of simulate --json, e.g. infeasible_steps)")
    m.add_argument("--facet", default="controller",
                   help="one panel per value of this column ('none': one panel)")
    m.add_argument("--agg", default="mean", choices=["mean", "max", "min", "median", "sum"],
                   help="how the runs of a cell (seeds, other axes) are combined")
    m.add_argument("--figure", metavar="FILE.png", type=output_file(".png", ".pdf", ".svg"),
                   help="write the figure (an existing file is replaced, and said so)")
    m.add_argument("--force", action="store_true",
                   help="map a table holding several specs or ismpc_edu versions (their "
                        "runs are averaged together)")
    m.add_argument("--json", action="store_true", help="print the grids as JSON")
    m.set_defaults(func=cmd_map)

    bench.add_argument("--sweep", action="store_true",
                       help="only the sweep benchmark: a 200-run LIP sweep with 1 and 2 "
                            "Dask workers against a bare loop")
    bench.add_argument("--sweep-repeats", type=bounded_int(1, 100), default=3,
                       help="repeats of the sweep benchmark (medians)")

"""``ismpc-edu theorem``: Props. 1-2 against the adversaries over a grid of cells
(:mod:`ismpc_edu.studies.adversarial_study`, ``docs/theorem_derivation.md``)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Any

from ismpc_edu.cli.args import bounded_float, bounded_int, output_file
from ismpc_edu.sim.safe_files import write_keeping
from ismpc_edu.studies.adversarial_study import (
    QUICK_CELLS,
    grid_cells,
    sweep_verdict,
    theorem_sweep,
)


def add_parser(sub: Any) -> None:
    """Register ``ismpc-edu theorem`` on the CLI's subparsers."""
    t = sub.add_parser("theorem", help="Props. 1-2 against the adversaries over a grid "
                                       "(docs/theorem_derivation.md)")
    t.add_argument("--quick", action="store_true", help="only the CI cells (QUICK_CELLS)")
    t.add_argument("--duration", type=bounded_float(0.5, 60.0, "s", low_open=True),
                   default=6.0, help="seconds per run (s)")
    t.add_argument("--lookahead", type=bounded_int(1, 6), default=3,
                   help="how many delta the receding-horizon adversary looks ahead")
    t.add_argument("--save", metavar="FILE", type=output_file(".json"),
                   help="write the verdict and every cell to FILE (.json)")
    t.add_argument("--json", action="store_true", help="print the verdict as JSON")
    t.set_defaults(func=cmd_theorem)


def cmd_theorem(args: argparse.Namespace) -> int:
    """Run the grid (or the quick cells) and print or save the verdict."""
    cells = list(QUICK_CELLS) if args.quick else grid_cells()
    t0 = time.perf_counter()

    def progress(i, n):
        if not args.json:
            print(f"\r  cell {i}/{n}", end="", file=sys.stderr, flush=True)

    results = theorem_sweep(cells, progress=progress, duration=args.duration,
                            lookahead=args.lookahead)
    verdict = sweep_verdict(results)
    verdict["wall_s"] = time.perf_counter() - t0
    code = 0
    if args.save:  # atomic; replaced files said; kept in a fallback if the write fails
        doc = {"verdict": verdict, "cells": [c.as_row() for c in results]}
        existed = os.path.exists(args.save)
        done = write_keeping(args.save, lambda p: p.write_text(
            json.dumps(doc, indent=1, default=float), encoding="utf-8"))
        if done.kept_elsewhere:
            print(f"ismpc-edu: error: {done.message()}", file=sys.stderr)
            code = 1
        elif existed:
            print(f"ismpc-edu: replaced {args.save}", file=sys.stderr)
    if args.json:
        print(json.dumps(verdict, default=float))
        return code
    print(file=sys.stderr)
    print("Props. 1-2 against the adversaries (MPC re-solved every delta):")
    for k, v in verdict.items():
        print(f"  {k}: {v:.3g}" if isinstance(v, float) else f"  {k}: {v}")
    return code

"""Benchmark of a LIP-level dashboard update (recompute + redraw), for ``ismpc-edu bench``.

The notebook-04 dashboard (:class:`~ismpc_edu.widgets.restriction_dashboard.
RestrictionDashboard`) is built on a plain Agg canvas (the renderer ipympl uses in the
kernel) and its Delta^max slider is moved through a set of values; each move is one
update: the closed loop is re-simulated and the restriction, bounds and region
recomputed (``compute``), the existing artists are moved (``draw``), and the moving
artists are blitted onto the cached background (``redraw``). The PNG encoding that the
non-ipympl fallback adds is measured apart (ipympl encodes a diff image in the same way
when the front end asks for the frame). ``frame_ms`` is what the default live figure
(:class:`~ismpc_edu.viz.live_figure.LiveFigure`, ``FIGURE_MODE = "canvas"``) costs per
update instead of blit + PNG: the moving lines converted to pixel arrays.

This is the kernel's share only; what a student sees (slider -> redrawn figure in the
browser) is measured by ``ismpc-edu bench --browser`` (:mod:`ismpc_edu.bench.browser`).
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np


def bench_widget_update(n: int = 15, duration: float = 5.0) -> dict[str, Any]:
    """Median wall times (ms) of a LIP-level dashboard update.

    Returns
    -------
    dict
        ``median_ms`` (compute + draw + blit), ``compute_ms``, ``draw_ms``, ``blit_ms``,
        ``png_ms`` (encoding of the whole frame), ``frame_ms`` (the live figure's lines
        as arrays, instead of blit + PNG), ``full_render_ms`` (a full Agg redraw, as
        after a resize), ``n`` and the dashboard name.
    """
    import matplotlib

    from ismpc_edu.viz.live_figure import line_frame
    from ismpc_edu.widgets import dashboard as base
    from ismpc_edu.widgets.dashboard import png_bytes
    from ismpc_edu.widgets.restriction_dashboard import RestrictionDashboard

    if "ipympl" in matplotlib.get_backend().lower():  # pragma: no cover - inside a kernel
        matplotlib.use("Agg")
    mode, base.FIGURE_MODE = base.FIGURE_MODE, "image"  # the blitting path, on Agg
    try:
        dash = RestrictionDashboard(duration=duration, show_3d=False)
    finally:
        base.FIGURE_MODE = mode
    pane = dash.pane
    values = np.linspace(0.005, 0.06, n)
    compute, draw, blit, png, total, frame = [], [], [], [], [], []
    for v in values:
        dash._held += 1  # move the slider without triggering its own update
        dash.delta_max.value = float(v)
        dash._held -= 1
        dash._pending = False
        t0 = time.perf_counter()
        dash.compute()
        t1 = time.perf_counter()
        dash.draw()
        t2 = time.perf_counter()
        canvas = pane.fig.canvas
        if pane._stale or pane._background is None:  # a limit changed: full redraw
            canvas.draw()
            pane._stale = False
        else:
            canvas.restore_region(pane._background)
            pane._draw_animated()
            canvas.blit(pane.fig.bbox)
        t3 = time.perf_counter()
        png_bytes(np.asarray(canvas.buffer_rgba()))
        t4 = time.perf_counter()
        line_frame(pane.animated, pane.fig)
        frame.append((time.perf_counter() - t4) * 1e3)
        compute.append((t1 - t0) * 1e3)
        draw.append((t2 - t1) * 1e3)
        blit.append((t3 - t2) * 1e3)
        png.append((t4 - t3) * 1e3)
        total.append((t3 - t0) * 1e3)
    full = []
    for _ in range(3):
        t0 = time.perf_counter()
        pane.render_agg()
        full.append((time.perf_counter() - t0) * 1e3)
    med = statistics.median
    return {
        "dashboard": "RestrictionDashboard (notebook 04)",
        "closed_loop_s": duration,
        "n": n,
        "median_ms": med(total),
        "compute_ms": med(compute),
        "draw_ms": med(draw),
        "blit_ms": med(blit),
        "png_ms": med(png),
        "frame_ms": med(frame),
        "full_render_ms": med(full),
        "within_100ms": med(total) <= 100.0,
    }


#: The sliders that re-run a closed loop, and the values each is moved through.
LOOP_SLIDERS = {
    "restriction.delta_max": (0.01, 0.03, 0.05),
    "restriction.r": (0.02, 0.04, 0.06),
    "restriction.w_m": (0.0, 0.3, -0.3),
    "nominal.preview_horizon": (1.6, 2.0, 1.2),
    "disturbance.w_m": (0.3, 0.7, 1.0),
}


def bench_loop_updates(reps: int = 2, dump: str | None = None) -> dict[str, Any]:
    """Kernel time (ms, median) of ``compute()`` for the sliders that re-run a closed loop
    (:data:`LOOP_SLIDERS`: notebook 04's Δmax, r and w_m, 5 s; notebook 02's T_p, which
    also rebuilds the plan and the controller, 6 s; notebook 03's w_m, two 6 s loops).
    Each slider is moved through its values ``reps`` times; every move re-runs its loop.

    ``dump``: also save every recorded series of the last move per slider (``.npz``), so
    that two versions of the code can be compared number for number (:func:`compare`).
    Only the dashboards' public controls and ``compute()`` are used, plus the key of their
    last loop, cleared so that each move recomputes.
    """
    import matplotlib

    if "ipympl" in matplotlib.get_backend().lower():  # pragma: no cover - inside a kernel
        matplotlib.use("Agg")
    from ismpc_edu.widgets.disturbance_dashboard import DisturbanceDashboard
    from ismpc_edu.widgets.nominal_dashboard import NominalDashboard
    from ismpc_edu.widgets.restriction_dashboard import RestrictionDashboard

    dashboards = {"restriction": RestrictionDashboard(duration=5.0, show_3d=False),
                  "nominal": NominalDashboard(duration=6.0),
                  "disturbance": DisturbanceDashboard(duration=6.0)}
    keys = {"restriction": "_loop_key", "nominal": "_loop_key", "disturbance": "_push_key"}
    series = ("com", "com_velocity", "zmp", "region_lower", "region_upper", "relaxation",
              "w_m", "w_hat")
    out: dict[str, Any] = {}
    arrays: dict[str, np.ndarray] = {}
    for name, values in LOOP_SLIDERS.items():
        which, control = name.split(".")
        dash = dashboards[which]
        slider = getattr(dash, control)
        default = slider.value
        times = []
        for _ in range(reps):
            for v in values:
                dash._held += 1  # set the slider without triggering its own update
                slider.value = v
                dash._held -= 1
                setattr(dash, keys[which], None)
                t0 = time.perf_counter()
                dash.compute()
                times.append((time.perf_counter() - t0) * 1e3)
        out[name] = statistics.median(times)
        out[name + ".min"] = min(times)
        snap = dash.last
        runs = ([snap.nominal, snap.robust] if which == "disturbance" else [snap.result])
        for i, res in enumerate(runs):
            arrays[f"{name}.{i}"] = np.concatenate(
                [getattr(res, k).ravel() for k in series]
                + [res.feasible.ravel().astype(float)]
                + [np.array([[e.t, e.x_u, e.x_u_lower, e.x_u_upper, e.relaxation]
                             for e in res.events]).ravel()])
        dash._held += 1
        slider.value = default
        dash._held -= 1
    if dump is not None:
        np.savez(dump, **arrays)
    return {"compute_ms": out, "reps": reps}


def compare(rev: str, rounds: int = 3, reps: int = 2) -> dict[str, Any]:
    """:func:`bench_loop_updates` of git revision ``rev`` and of this tree side by side:
    ``rev``'s package is exported to a temporary directory (with this bench module), and
    the two run alternately, ``rounds`` times each, in fresh interpreters. Returns the
    medians over the rounds, their ratio, the fastest move of each (``*_min_ms``, less
    moved by other work on the machine) and the largest difference of any recorded
    number between the two (``max_abs_diff``; NaN positions must agree)."""
    import json
    import os
    import shutil
    import subprocess
    import sys
    import tarfile
    import tempfile
    from pathlib import Path

    here = Path(__file__).resolve().parent
    repo = here.parents[1]
    tmp = Path(tempfile.mkdtemp(prefix="ismpc_bench_"))
    try:
        archive = subprocess.run(["git", "-C", str(repo), "archive", rev, "ismpc_edu"],
                                 check=True, capture_output=True).stdout
        base = tmp / "base"
        base.mkdir()
        with tarfile.open(fileobj=__import__("io").BytesIO(archive)) as tar:
            tar.extractall(base, filter="data")
        shutil.copy(here / "widgets_bench.py", base / "ismpc_edu" / "widgets_bench.py")
        trees = {"base": base, "new": repo}
        figures: dict[str, list[dict[str, float]]] = {"base": [], "new": []}
        for _ in range(rounds):
            for label, tree in trees.items():
                env = dict(os.environ, PYTHONPATH=str(tree))
                code = ("import json, sys; from ismpc_edu.bench.widgets import "
                        "bench_loop_updates as b; print(json.dumps(b(int(sys.argv[1]), "
                        "sys.argv[2])))")
                run = subprocess.run([sys.executable, "-c", code, str(reps),
                                      str(tmp / f"{label}.npz")], env=env, cwd=tmp,
                                     check=True, capture_output=True, text=True)
                figures[label].append(json.loads(run.stdout.splitlines()[-1])["compute_ms"])
        a, b = np.load(tmp / "base.npz"), np.load(tmp / "new.npz")
        diff = 0.0
        for k in a.files:
            x, y = a[k], b[k]
            if x.shape != y.shape or not np.array_equal(np.isnan(x), np.isnan(y)):
                diff = float("inf")
            elif x.size:
                diff = max(diff, float(np.nanmax(np.abs(x - y))))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    med = statistics.median
    rows = {}
    for name in LOOP_SLIDERS:
        old = med(r[name] for r in figures["base"])
        new = med(r[name] for r in figures["new"])
        best_old = min(r[name + ".min"] for r in figures["base"])
        best_new = min(r[name + ".min"] for r in figures["new"])
        rows[name] = {"base_ms": old, "new_ms": new, "ratio": new / old,
                      "base_min_ms": best_old, "new_min_ms": best_new,
                      "ratio_min": best_new / best_old}
    return {"rev": rev, "rounds": rounds, "reps": reps, "compute_ms": rows,
            "max_abs_diff": diff, "load_average": os.getloadavg()}


if __name__ == "__main__":  # pragma: no cover
    import argparse
    import json

    ap = argparse.ArgumentParser(description="kernel-side dashboard benchmarks")
    ap.add_argument("--loops", action="store_true",
                    help="compute() of the sliders that re-run a closed loop")
    ap.add_argument("--against", metavar="REV",
                    help="--loops of git revision REV and of this tree, side by side")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    if args.against:
        print(json.dumps(compare(args.against, args.rounds), indent=2))
    elif args.loops:
        print(json.dumps(bench_loop_updates(), indent=2))
    else:
        print(json.dumps(bench_widget_update(), indent=2))

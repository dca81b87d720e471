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
browser) is measured by ``ismpc-edu bench --browser`` (:mod:`ismpc_edu.browser_bench`).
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

    from .viz.live_figure import line_frame
    from .widgets import base
    from .widgets.base import png_bytes
    from .widgets.restriction_dashboard import RestrictionDashboard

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


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(bench_widget_update(), indent=2))

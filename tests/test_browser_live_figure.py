"""Real browser: the live figure drawn by live_figure.js is the figure Agg renders.

Voila serves one notebook with notebook 04's dashboard (no 3D view); after each update
the kernel saves its own full Agg rendering of the figure (moving lines included,
``FigurePane.pixels``). Chromium shows the dashboard, a key press moves Delta^max, and
the canvas the browser drew from the background PNG and the line arrays must match the
kernel's rendering pixel for pixel, up to anti-aliasing (a shift of the lines by 3 px
already fails the comparison).
"""

from __future__ import annotations

import io
import time

import nbformat
import numpy as np
from browser_support import MARKS

from ismpc_edu.browser_session import jupyter_server

pytestmark = MARKS

CODE = """\
from PIL import Image
from ismpc_edu.widgets.restriction_dashboard import RestrictionDashboard
dash = RestrictionDashboard(show_3d=False)
dash.r.value = 0.071  # infeasible QPs: the pink ticks of panel (c) are drawn too
def _save(_change=None):
    Image.fromarray(dash.pane.pixels()).save({out!r} + f"/agg-{{dash.pane.live.frame}}.png")
dash.delta_max.observe(_save, "value")
_save()
dash.widget.add_class("live-test")
dash.widget
"""


def _grey(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("L")).astype(float)


def _compare(agg: np.ndarray, shot: np.ndarray) -> tuple[float, float]:
    assert agg.shape == shot.shape, (agg.shape, shot.shape)
    diff = np.abs(agg - shot)
    return float(diff.mean()), float((diff > 64).mean())


def test_live_canvas_matches_the_agg_rendering(tmp_path, browser):
    root = tmp_path / "nb"
    root.mkdir()
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(CODE.format(out=str(tmp_path)))]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nbformat.write(nb, root / "live.ipynb")
    with jupyter_server(root, "voila") as server:
        page = browser.new_page(viewport={"width": 1280, "height": 720})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(server.page("voila/render/live.ipynb"), timeout=120_000)
        canvas = page.locator(".ismpc-live-figure-canvas").first
        canvas.wait_for(timeout=120_000)
        frames = "() => Number(document.querySelector('.ismpc-live-figure-canvas')" \
                 ".dataset.frames || 0)"
        page.wait_for_function(f"({frames})() > 0", timeout=60_000)
        page.wait_for_timeout(500)
        first = _grey(canvas.screenshot())
        agg0 = sorted(tmp_path.glob("agg-*.png"))[-1]
        mean0, bad0 = _compare(_grey(agg0.read_bytes()), first)
        # a key press on Delta^max: a new frame of lines only, drawn by the browser
        n0 = page.evaluate(frames)
        handle = page.locator(".live-test .widget-hslider .noUi-handle").first
        handle.focus()
        handle.press("ArrowRight")
        page.wait_for_function(f"({frames})() > {n0}", timeout=30_000)
        deadline = time.time() + 20
        while time.time() < deadline and len(list(tmp_path.glob("agg-*.png"))) < 2:
            page.wait_for_timeout(200)
        page.wait_for_timeout(500)
        moved = _grey(canvas.screenshot())
        page.close()
    agg1 = sorted(tmp_path.glob("agg-*.png"), key=lambda p: p.stat().st_mtime)[-1]
    mean1, bad1 = _compare(_grey(agg1.read_bytes()), moved)
    shifted, _ = _compare(_grey(agg1.read_bytes()), np.roll(moved, 3, axis=1))
    assert np.abs(moved - first).mean() > 0.5  # the key press changed the picture
    for mean, bad in ((mean0, bad0), (mean1, bad1)):
        assert mean < 2.0 and bad < 0.005, (mean, bad)
    assert shifted > 5 * max(mean0, mean1, 0.5)  # the comparison does see 3 px
    assert not errors, errors

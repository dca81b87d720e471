"""Real browser: the live figure drawn by live_figure.js is the figure Agg renders.

Voila serves one notebook with notebook 04's dashboard (no 3D view); after each update
the kernel saves its own full Agg rendering of the figure (moving lines included,
``FigurePane.pixels``). Chromium shows the dashboard, a key press moves Delta^max, and
the canvas the browser drew from the background PNG and the line arrays must match the
kernel's rendering pixel for pixel, up to anti-aliasing (a shift of the lines by 3 px
already fails the comparison).

Then the same page is switched to a HiDPI screen (devicePixelRatio 1.5, then 2, as on
laptops and projectors; chromium's device metrics override, as browser zoom also does):
the view asks for a background at that ratio, its canvas has the screen's device
pixels, and what the screen shows must match Agg's rendering of the figure at
``dpi x ratio``, legends included. Before the canvas was snapped to the device-pixel
grid, at ratio 1.5 the compositor resampled it (mean grey difference 3.8-4.0: blurred).
"""

from __future__ import annotations

import base64
import io
import json
import time

import nbformat
import numpy as np
from browser_support import MARKS

from ismpc_edu.bench.browser_session import jupyter_server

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
def _save_ratio(change):
    # a HiDPI view asked for a sharper background: Agg's whole figure at that resolution
    pane = dash.pane
    for a in pane.animated:
        a.set_animated(False)
    try:
        pane.fig.savefig({out!r} + f"/hidpi-{{change.new}}.png", dpi=pane.fig.dpi * change.new)
    finally:
        for a in pane.animated:
            a.set_animated(True)
    with open({out!r} + f"/legends-r{{change.new}}.json", "w") as f:
        json.dump(pane.live.legends, f)
import json
dash.pane.live.observe(_save_ratio, "pixel_ratio")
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


CANVAS = "document.querySelector('.ismpc-live-figure-canvas')"


def _hidpi(page, tmp_path, ratio: float) -> dict:
    """Switch the page to ``ratio``; compare the screen with Agg at dpi x ratio."""
    cdp = page.context.new_cdp_session(page)
    cdp.send("Emulation.setDeviceMetricsOverride",
             {"width": 1280, "height": 720, "deviceScaleFactor": ratio, "mobile": False})
    w, h = round(840 * ratio), round(560 * ratio)
    # headless chromium sends no media-query event for the override: the next frame (a
    # key press) finds the new ratio
    n0 = page.evaluate(f"Number({CANVAS}.dataset.frames)")
    handle = page.locator(".live-test .widget-hslider .noUi-handle").first
    handle.focus()
    handle.press("ArrowRight")
    page.wait_for_function(f"Number({CANVAS}.dataset.frames) > {n0}", timeout=30_000)
    page.wait_for_function(f"{CANVAS}.dataset.background.endsWith(':{w}x{h}')",
                           timeout=60_000)
    page.wait_for_timeout(500)
    store = page.evaluate(f"[{CANVAS}.width, {CANVAS}.height, devicePixelRatio]")
    # the screen in device pixels (playwright's screenshot does not know the override),
    # cut at the canvas's device-pixel box
    left, top = page.evaluate(f"(r => [r.left, r.top])({CANVAS}.getBoundingClientRect())")
    full = _grey(base64.b64decode(cdp.send("Page.captureScreenshot", {"format": "png"})["data"]))
    x0, y0 = round(left * ratio), round(top * ratio)
    shot = full[y0:y0 + h, x0:x0 + w]
    agg = _grey((tmp_path / f"hidpi-{ratio}.png").read_bytes())
    mean, bad = _compare(agg, shot)
    shifted, _ = _compare(agg, np.roll(shot, 3, axis=1))
    legends = []
    for x, y, bw, bh in json.loads((tmp_path / f"legends-r{ratio}.json").read_text()):
        box = (slice(int(y * ratio), int((y + bh) * ratio)),
               slice(int(x * ratio), int((x + bw) * ratio)))
        legends.append(float(np.abs(agg[box] - shot[box]).mean()))
    return {"store": store, "mean": mean, "bad": bad, "shifted": shifted,
            "legends": legends}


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
        agg1 = sorted(tmp_path.glob("agg-*.png"), key=lambda p: p.stat().st_mtime)[-1]
        hidpi = {r: _hidpi(page, tmp_path, r) for r in (1.5, 2.0)}
        page.close()
    mean1, bad1 = _compare(_grey(agg1.read_bytes()), moved)
    shifted, _ = _compare(_grey(agg1.read_bytes()), np.roll(moved, 3, axis=1))
    assert np.abs(moved - first).mean() > 0.5  # the key press changed the picture
    for mean, bad in ((mean0, bad0), (mean1, bad1)):
        assert mean < 2.0 and bad < 0.005, (mean, bad)
    assert shifted > 5 * max(mean0, mean1, 0.5)  # the comparison does see 3 px
    for ratio, got in hidpi.items():
        # the backing store has the screen's device pixels: sharp, not scaled up
        assert got["store"] == [round(840 * ratio), round(560 * ratio), ratio], got
        assert got["mean"] < 2.0 and got["bad"] < 0.005, (ratio, got)
        assert got["shifted"] > 5 * max(got["mean"], 0.5), (ratio, got)
        assert got["legends"] and max(got["legends"]) < 4.0, (ratio, got)
    assert not errors, errors

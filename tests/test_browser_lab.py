"""Real browser: JupyterLab + Debian chromium (playwright, no browser download).

JupyterLab is started headless on a free port with a token, in a temporary copy of the
notebooks; chromium opens notebook 04, runs all cells, moves the Delta^max slider and
checks that the live figure (LiveFigure: a canvas drawn from the data the kernel sends)
changed (pixels) together with the status text, and that
the live MeshCat view (the anywidget) rendered a WebGL canvas and received commands.
Every request the page made (JupyterLab, ipympl, MeshCat, MathJax) stayed on 127.0.0.1.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path
from urllib.parse import urlparse

import pytest
from browser_support import MARKS

from ismpc_edu.bench.browser_session import jupyter_server, run_all_cells

ROOT = Path(__file__).resolve().parents[1]

pytestmark = MARKS


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on a temporary copy of the notebooks; yields (url, token)."""
    nbdir = tmp_path_factory.mktemp("lab") / "notebooks"
    shutil.copytree(ROOT / "notebooks", nbdir,
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints", "*.py"))
    with jupyter_server(nbdir, "lab", env={"ISMPC_EDU_TEST": "1"}) as server:
        yield server.url, server.token


def _figure_png(page) -> bytes:
    canvas = page.locator(".ismpc-live-figure-canvas").first
    return canvas.screenshot()


#: number of drawn (non-white, opaque) pixels in the live figure's canvas
INK = """() => {
  const c = document.querySelector('.ismpc-live-figure-canvas');
  if (!c || !c.width || !c.height) return 0;
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let j = 0; j < d.length; j += 4) if (d[j + 3] > 0 && (d[j] < 240 || d[j + 1] < 240)) n++;
  return n;
}"""


def test_notebook_04_in_jupyterlab(lab, browser):
    url, token = lab
    t0 = time.perf_counter()
    page = browser.new_page(viewport={"width": 1700, "height": 1300})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    requests: list[str] = []
    page.on("request", lambda r: requests.append(r.url))
    page.goto(f"{url}/lab/tree/04_zmp_restriction.ipynb?token={token}")
    run_all_cells(page)  # wait for the kernel, then Run > Run All Cells (retried)
    # the last code cell prints the second scenario once everything above ran
    page.wait_for_selector("text=Delta^max = 0.02, r =", timeout=180_000)
    page.wait_for_selector(".ismpc-live-figure-canvas", timeout=60_000)
    # the figure is drawn: axes, lines, text (an 840 x 560 canvas)
    page.wait_for_function(f"({INK})() > 20000", timeout=60_000)
    page.wait_for_timeout(1000)  # let the last frame arrive
    before = _figure_png(page)
    status = page.locator(".widget-html-content", has_text="r_min").first
    status_before = status.inner_text()
    # move the Delta^max slider of the dashboard through its editable readout
    readout = page.locator(".widget-hslider .widget-readout").first
    readout.click()
    page.keyboard.press("Control+A")
    page.keyboard.type("0.2")
    page.keyboard.press("Enter")
    deadline = time.time() + 30
    changed = False
    while time.time() < deadline:
        page.wait_for_timeout(500)
        if _figure_png(page) != before and status.inner_text() != status_before:
            changed = True
            break
    assert changed, "the figure or the status did not change after moving the slider"
    # the updated figure is drawn (a full frame, after an axis limit changed, may be
    # mid-swap at the instant of the change on a loaded machine: wait for it)
    page.wait_for_function(f"({INK})() > 20000", timeout=15_000)
    assert "0.1775" in status.inner_text()  # r_min of (22) for Delta^max = 0.2
    # the live MeshCat view: a WebGL canvas inside the widget, fed with commands
    meshcat = page.locator(".ismpc-meshcat").first
    meshcat.wait_for(timeout=30_000)
    assert page.locator(".ismpc-meshcat canvas").count() >= 1
    page.wait_for_function(
        "() => Number(document.querySelector('.ismpc-meshcat').dataset.commands || 0) > 10",
        timeout=30_000)
    shot = meshcat.screenshot()
    assert len(shot) > 5_000
    assert not errors, errors  # any uncaught page error fails the test
    page.close()
    remote = sorted({u for u in requests if urlparse(u).scheme in ("http", "https", "ws", "wss")
                     and urlparse(u).hostname not in ("127.0.0.1", "localhost")})
    assert not remote, f"requests that leave the machine: {remote}"
    assert len(requests) > 50  # the recorder saw the page load
    print(f"browser test: {time.perf_counter() - t0:.1f} s")


def test_voila_inside_jupyterlab_is_offline(lab, browser):
    """JupyterLab's own Voila (``/voila/render/...``, the server extension; configured by
    ``./dev setup``): notebook 09 renders with its math typeset by the MathJax bundled in
    Voila's front end, and no request leaves 127.0.0.1 (without the setup's
    ``mathjax_url = null`` Voila fetches MathJax 2 from a CDN here)."""
    url, token = lab
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    requests: list[str] = []
    page.on("request", lambda r: requests.append(r.url))
    page.goto(f"{url}/voila/render/09_exercises.ipynb?token={token}", timeout=120_000)
    page.get_by_text("points, 0 of 10 steps right").first.wait_for(timeout=120_000)
    page.wait_for_timeout(1000)  # the typesetter is chosen and loaded on page load
    remote = sorted({u for u in requests if urlparse(u).scheme in ("http", "https", "ws", "wss")
                     and urlparse(u).hostname not in ("127.0.0.1", "localhost")})
    assert not remote, f"requests that leave the machine: {remote}"
    assert any("/voila/" in u for u in requests)
    page.wait_for_function("() => document.querySelectorAll('mjx-container').length > 3",
                           timeout=60_000)
    page.close()

"""Voila dashboards on a 1280 x 720 projector, offline (Debian chromium, real Voila).

Stand-alone Voila (as in README: ``voila notebooks/dashboards/<name>.ipynb``, template
``ismpc-offline``) serves a copy of ``notebooks/dashboards``; chromium opens each LIP-level
dashboard at 1280 x 720 and checks that

* the page does not scroll horizontally and the whole figure (all its panels) lies inside
  the 1280 x 720 viewport, every panel drawn (ink in each quadrant of the figure);
* every request the page made went to the Voila server on 127.0.0.1 (no CDN: Font
  Awesome, MathJax, widget managers are all served locally).

The directory listing (``voila/tree``, in both its lab and classic forms) and Voila's 404
page are checked for requests too: Voila's own page frame links Font Awesome from
cdn.jsdelivr.net; ismpc_edu's ``ismpc-offline/page.html`` replaces it (it extends Voila's own frame
with that link filtered out, written by ``./dev setup``).

Screenshots go to ``$ISMPC_SCREENSHOTS`` when set.
"""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest
from browser_support import MARKS

from ismpc_edu.bench.browser_session import jupyter_server

pytestmark = MARKS

ROOT = Path(__file__).resolve().parents[1]
#: Voila dashboard -> number of figure panels (rows, columns)
DASHBOARDS = {"restriction": (2, 2), "lip": (1, 2), "nominal": (2, 2),
              "disturbance": (2, 2), "sweep": (1, 2)}
LOCAL = {"127.0.0.1", "localhost"}


@pytest.fixture(scope="module")
def voila(tmp_path_factory):
    root = tmp_path_factory.mktemp("voila") / "dashboards"
    shutil.copytree(ROOT / "notebooks" / "dashboards", root,
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints", "*.py", "dart_*"))
    with jupyter_server(root, "voila", env={"ISMPC_EDU_TEST": "1"}) as server:
        yield server


def _quadrant_ink(png: bytes, rows: int, cols: int) -> np.ndarray:
    """Number of drawn (non-white) pixels in each panel cell of a figure screenshot."""
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("L"))
    h, w = img.shape
    return np.array([[int((img[i * h // rows:(i + 1) * h // rows,
                               j * w // cols:(j + 1) * w // cols] < 200).sum())
                      for j in range(cols)] for i in range(rows)])


@pytest.mark.parametrize("name", list(DASHBOARDS))
def test_dashboard_fits_a_projector_offline(voila, browser, name):
    page = browser.new_page(viewport={"width": 1280, "height": 720})
    requests: list[str] = []
    page.on("request", lambda r: requests.append(r.url))
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(voila.page(f"voila/render/{name}.ipynb"), timeout=120_000)
    canvas = page.locator(".ismpc-live-figure-canvas").first
    canvas.wait_for(timeout=120_000)
    page.wait_for_function(  # the live figure painted its first frame
        "() => { const c = document.querySelector('.ismpc-live-figure-canvas');"
        " return c && Number(c.dataset.frames || 0) > 0; }", timeout=60_000)
    page.wait_for_timeout(1000)
    shot = page.screenshot()
    html = page.content()
    if os.environ.get("ISMPC_SCREENSHOTS"):
        Path(os.environ["ISMPC_SCREENSHOTS"], f"voila_{name}_1280x720.png").write_bytes(shot)
    scroll = page.evaluate("() => [document.documentElement.scrollWidth,"
                           " document.documentElement.clientWidth]")
    box = canvas.bounding_box()
    ink = _quadrant_ink(canvas.screenshot(), *DASHBOARDS[name])
    page.close()
    assert scroll[0] <= scroll[1], f"horizontal scroll: content {scroll[0]} > {scroll[1]} px"
    assert box["x"] >= 0 and box["x"] + box["width"] <= 1280, box
    assert box["y"] >= 0 and box["y"] + box["height"] <= 720, box
    assert (ink > 2000).all(), f"a panel is blank: ink per panel {ink.tolist()}"
    assert not _remote(requests), f"requests that leave the machine: {_remote(requests)}"
    # nor a reference that would, once the page had a diagram (nbconvert's mermaid loader)
    for cdn in ("cdnjs.cloudflare.com", "cdn.jsdelivr.net", "mermaid.esm"):
        assert cdn not in html, f"the page refers to {cdn}"
    assert any(urlparse(u).hostname in LOCAL for u in requests)  # the recorder works
    assert not [e for e in errors if "matplotlib" in e.lower() or "live_figure" in e], errors


def _remote(requests: list[str]) -> list[str]:
    return sorted({u for u in requests
                   if urlparse(u).scheme in ("http", "https", "ws", "wss")
                   and urlparse(u).hostname not in LOCAL})


@pytest.mark.parametrize("path", ["voila/tree", "voila/tree?classic-tree=true"])
def test_directory_listing_offline(voila, browser, path):
    """The listing a lecturer opens first names every dashboard, with icons, and asks
    nothing of the internet; a mistyped address's 404 page neither."""
    page = browser.new_page(viewport={"width": 1280, "height": 720})
    requests: list[str] = []
    page.on("request", lambda r: requests.append(r.url))
    page.goto(voila.page(path), timeout=60_000)
    names = [f"{name}.ipynb" for name in DASHBOARDS]
    try:
        page.wait_for_function("(names) => names.every(n => document.body.innerText"
                               ".includes(n))", arg=names, timeout=120_000)
    except Exception as exc:  # noqa: BLE001 - say what the page showed
        raise AssertionError(f"the listing lacks a dashboard; it shows: "
                             f"{page.inner_text('body')[:500]!r}") from exc
    # icons: inline SVGs (lab listing) or <i class="fa"> drawn with a loaded Font Awesome
    icons = page.evaluate(
        "async () => { await document.fonts.ready;"
        " const fa = Array.from(document.fonts).some(f => f.status === 'loaded'"
        "   && f.family.includes('Font Awesome'));"
        " return document.querySelectorAll('svg').length"
        "   + (fa ? document.querySelectorAll('i.fa').length : 0); }")
    page.goto(voila.page("voila/render/no_such_dashboard.ipynb"), timeout=60_000)
    missing = page.inner_text("body")
    page.close()
    assert "404" in missing, missing
    assert icons >= len(DASHBOARDS), f"only {icons} icons drawn"
    assert not _remote(requests), f"requests that leave the machine: {_remote(requests)}"
    assert any(urlparse(u).hostname in LOCAL for u in requests)  # the recorder works


#: a phone held upright (CSS pixels)
PHONE = {"width": 390, "height": 844}


@pytest.mark.parametrize("name", ["restriction", "lip"])
def test_dashboard_fits_a_phone(voila, browser, name):
    """At a phone's width the figure wraps below the controls and scales down to the
    screen: nothing scrolls sideways, the whole canvas is inside the width."""
    page = browser.new_page(viewport=PHONE)
    page.goto(voila.page(f"voila/render/{name}.ipynb"), timeout=120_000)
    canvas = page.locator(".ismpc-live-figure-canvas").first
    canvas.wait_for(timeout=120_000)
    page.wait_for_function(
        "() => { const c = document.querySelector('.ismpc-live-figure-canvas');"
        " return c && Number(c.dataset.frames || 0) > 0; }", timeout=60_000)
    page.wait_for_timeout(1000)
    if os.environ.get("ISMPC_SCREENSHOTS"):
        Path(os.environ["ISMPC_SCREENSHOTS"], f"voila_{name}_phone.png").write_bytes(
            page.screenshot(full_page=True))
    scroll = page.evaluate("() => [document.documentElement.scrollWidth,"
                           " document.documentElement.clientWidth]")
    box = canvas.bounding_box()
    scale = float(canvas.get_attribute("data-scale") or 1)
    page.close()
    assert scroll[0] <= scroll[1], f"horizontal scroll: content {scroll[0]} > {scroll[1]} px"
    assert box["x"] >= 0 and box["x"] + box["width"] <= PHONE["width"], box
    assert box["width"] > 250 and scale < 1, (box, scale)  # scaled down, still drawn

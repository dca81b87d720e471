"""The dashboards as a student sees them: JupyterLab at 1280 x 720, file browser open.

JupyterLab (as ``./dev lab`` opens it: the file browser open on the left, the default of
a fresh workspace) serves a copy of ``notebooks/``; chromium opens each notebook with
dashboards at 1280 x 720, runs all its cells and checks that every live figure canvas
lies inside its cell's output area and inside the notebook's visible width (nothing
clipped on the right, nothing to scroll sideways). For notebook 07 the live walk's 3D
view and its plots are scrolled to the top of the notebook and must both lie inside the
720 px screen.

Screenshots go to ``$ISMPC_SCREENSHOTS`` when set.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import pytest
from browser_support import MARKS

from ismpc_edu.bench.browser_session import jupyter_server, open_in_lab, run_all_cells

pytestmark = MARKS

ROOT = Path(__file__).resolve().parents[1]
VIEWPORT = {"width": 1280, "height": 720}
#: notebooks with dashboards -> number of live figures they show at least
NOTEBOOKS = {"01_lip_divergent_component": 1, "02_nominal_ismpc": 1,
             "03_disturbances_robust_stability": 1, "04_zmp_restriction": 1,
             "05_propositions_put_to_the_test": 1, "06_paper_check": 0,
             "07_nao_dart_push": 2,
             "08_nao_dart_ramps": 1}

#: per live-figure canvas: its box, its output area's box, the notebook window's box
BOXES = """() => {
  const win = document.querySelector(
      '.jp-NotebookPanel:not(.lm-mod-hidden) .jp-WindowedPanel-outer')
    || document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden) .jp-Notebook');
  const w = win.getBoundingClientRect();
  // the live figures and matplotlib's own (ipympl) figures, not the 3D views' WebGL
  return Array.from(document.querySelectorAll(
      '.ismpc-live-figure-canvas, .jupyter-matplotlib-canvas-div canvas:first-child'))
    .filter(c => c.offsetParent !== null)
    .map(c => {
      const b = c.getBoundingClientRect();
      const area = c.closest('.jp-OutputArea-output') || c.closest('.jp-Cell-outputArea');
      const a = area.getBoundingClientRect();
      return {kind: c.className || 'ipympl',
              canvas: [b.left, b.right, b.width, b.height], area: [a.left, a.right],
              window: [w.left, w.right], scrolls: area.scrollWidth > area.clientWidth + 1};
    });
}"""


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on a temporary copy of the notebooks (fresh workspace)."""
    nbdir = tmp_path_factory.mktemp("lablayout") / "notebooks"
    shutil.copytree(ROOT / "notebooks", nbdir,
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints", "*.py", "sweeps"))
    with jupyter_server(nbdir, "lab", env={"ISMPC_EDU_TEST": "1"}) as server:
        yield server


def _open(browser, lab, name: str):
    page = browser.new_page(viewport=VIEWPORT)
    open_in_lab(page, lab, f"{name}.ipynb", f"w{abs(hash(name)) % 10**8}")
    return page


@pytest.mark.parametrize("name", list(NOTEBOOKS))
def test_every_figure_fits_jupyterlab_with_the_file_browser(lab, browser, name):
    t0 = time.perf_counter()
    page = _open(browser, lab, name)
    sidebar = page.locator(".jp-FileBrowser").first.bounding_box()
    # the student setup: no instructor tools, no news pop-up, each notebook listed once
    menus = page.locator(".lm-MenuBar-itemLabel").all_inner_texts()
    assert "Nbgrader" not in menus and "Run" in menus, menus
    assert page.locator("button", has_text="Validate").count() == 0
    assert page.get_by_text("Create Assignment").count() == 0
    assert page.get_by_text("news", exact=False).count() == 0, "a news pop-up is shown"
    listed = page.locator(".jp-DirListing-itemText").all_inner_texts()
    assert f"{name}.ipynb" in listed and f"{name}.py" not in listed, listed
    run_all_cells(page, timeout_ms=600_000)
    page.wait_for_function(
        "(n) => Array.from(document.querySelectorAll('.ismpc-live-figure-canvas'))"
        ".filter(c => Number(c.dataset.frames || 0) > 0).length >= n",
        arg=NOTEBOOKS[name], timeout=120_000)
    page.wait_for_timeout(1500)  # the last resize and background at the shown size
    boxes = []
    for _ in range(3):  # JupyterLab renders the cells near the window: visit them all
        page.evaluate("() => document.querySelectorAll('.ismpc-live-figure-canvas,"
                      " .jupyter-matplotlib-canvas-div canvas')"
                      ".forEach(c => c.scrollIntoView({block: 'center'}))")
        page.wait_for_timeout(500)
        boxes = page.evaluate(BOXES)
    if os.environ.get("ISMPC_SCREENSHOTS"):
        Path(os.environ["ISMPC_SCREENSHOTS"], f"lab_{name}_1280x720.png").write_bytes(
            page.screenshot())
    walk = _live_walk_boxes(page, name) if name == "07_nao_dart_push" else None
    page.close()
    assert sidebar is not None and sidebar["width"] > 150, "the file browser is not open"
    assert len(boxes) >= NOTEBOOKS[name], f"{len(boxes)} live figures shown"
    for i, b in enumerate(boxes):
        left, right, width, height = b["canvas"]
        assert width > 200 and height > 100, f"figure {i} is not drawn: {b}"
        assert left >= b["area"][0] - 0.5 and right <= b["area"][1] + 0.5, \
            f"figure {i} is clipped by its output area: {b}"
        assert left >= b["window"][0] - 0.5 and right <= b["window"][1] + 0.5, \
            f"figure {i} reaches outside the notebook's window: {b}"
        assert right <= VIEWPORT["width"], f"figure {i} is beyond the screen: {b}"
        assert not b["scrolls"], f"the output area of figure {i} scrolls sideways: {b}"
    if walk is not None:
        _check_live_walk(walk)
    print(f"{name}: {len(boxes)} figures fit, {time.perf_counter() - t0:.0f} s")


#: the live walk's 3D view and plots (the output holding both), scrolled to the top
LIVE_WALK = """(scroll) => {
  const scene = Array.from(document.querySelectorAll('.ismpc-meshcat'))
    .find(m => m.closest('.jp-OutputArea-output')
                .querySelector('.ismpc-live-figure-canvas'));
  if (!scene) return null;
  const out = scene.closest('.jp-OutputArea-output');
  if (scroll) { out.scrollIntoView({block: 'start'}); return true; }
  const fig = out.querySelector('.ismpc-live-figure-canvas');
  const r = (e) => { const b = e.getBoundingClientRect();
                     return [b.left, b.top, b.right, b.bottom]; };
  const win = document.querySelector(
      '.jp-NotebookPanel:not(.lm-mod-hidden) .jp-WindowedPanel-outer')
    || document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden) .jp-Notebook');
  return {scene: r(scene), figure: r(fig), window: r(win)};
}"""


def _live_walk_boxes(page, name: str) -> dict | None:
    """Scroll notebook 07's live walk to the top of the notebook; its boxes."""
    page.wait_for_selector(".ismpc-meshcat canvas", timeout=120_000)
    page.evaluate(LIVE_WALK, True)
    page.wait_for_timeout(1000)
    boxes = page.evaluate(LIVE_WALK, False)
    if os.environ.get("ISMPC_SCREENSHOTS"):
        Path(os.environ["ISMPC_SCREENSHOTS"], f"lab_{name}_live_walk.png").write_bytes(
            page.screenshot())
    return boxes


def _check_live_walk(boxes: dict | None) -> None:
    assert boxes, "no live walk (3D view and plots in one output) found"
    top, bottom = boxes["window"][1], min(boxes["window"][3], VIEWPORT["height"])
    for what in ("scene", "figure"):
        _left, t, right, b = boxes[what]
        assert t >= top - 0.5 and b <= bottom + 0.5, \
            f"the live walk's {what} is not on the screen with the rest: {boxes}"
        assert right <= boxes["window"][2] + 0.5, f"the {what} is clipped: {boxes}"
    assert boxes["scene"][3] - boxes["scene"][1] >= 200, f"3D view too small: {boxes}"


def test_figures_fit_with_the_sidebars_closed(lab, browser):
    """The other layout a lecturer uses: both sidebars closed (a wider output area): the
    dashboard figure still lies inside its output area, at most at its own size."""
    page = _open(browser, lab, "04_zmp_restriction")
    page.locator("[data-id='filebrowser']").first.click()  # close the file browser
    page.locator(".jp-FileBrowser").first.wait_for(state="hidden", timeout=30_000)
    run_all_cells(page, timeout_ms=600_000)
    page.wait_for_function(
        "() => Array.from(document.querySelectorAll('.ismpc-live-figure-canvas'))"
        ".some(c => Number(c.dataset.frames || 0) > 0)", timeout=120_000)
    page.wait_for_timeout(1500)
    page.evaluate("() => document.querySelector('.ismpc-live-figure-canvas')"
                  ".scrollIntoView({block: 'center'})")
    page.wait_for_timeout(500)
    boxes = page.evaluate(BOXES)
    page.close()
    live = [b for b in boxes if b["kind"] == "ismpc-live-figure-canvas"]
    assert live, boxes
    for b in live:
        left, right, width, _height = b["canvas"]
        assert left >= b["area"][0] - 0.5 and right <= b["area"][1] + 0.5, b
        assert width <= 840 + 0.5 and width > 700, b  # wider area: (nearly) full size

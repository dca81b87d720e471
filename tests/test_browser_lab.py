"""Real browser: JupyterLab + Debian chromium (playwright, no browser download).

JupyterLab is started headless on a free port with a token, in a temporary copy of the
notebooks; chromium opens notebook 04, runs all cells, moves the Delta^max slider and
checks that the ipympl figure changed (pixels) together with the status text, and that
the live MeshCat view (the anywidget) rendered a WebGL canvas and received commands.
"""

from __future__ import annotations

import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from browser_support import MARKS

ROOT = Path(__file__).resolve().parents[1]

pytestmark = MARKS


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on a temporary copy of the notebooks; yields (url, token)."""
    work = tmp_path_factory.mktemp("lab")
    nbdir = work / "notebooks"
    shutil.copytree(ROOT / "notebooks", nbdir,
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints", "*.py"))
    port, token = _free_port(), secrets.token_hex(16)
    env = dict(os.environ, ISMPC_EDU_TEST="1",
               JUPYTER_RUNTIME_DIR=str(work / "runtime"),
               JUPYTERLAB_WORKSPACES_DIR=str(work / "workspaces"),
               JUPYTER_CONFIG_DIR=str(work / "config"))
    cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ServerApp.ip=127.0.0.1",
           f"--ServerApp.port={port}", f"--IdentityProvider.token={token}",
           f"--ServerApp.root_dir={nbdir}", "--ServerApp.port_retries=0",
           "--LabApp.news_url=", "--LabApp.extension_manager=readonly",
           "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
    log = open(work / "lab.log", "w")  # noqa: SIM115 - closed below
    proc = subprocess.Popen(cmd, cwd=nbdir, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.time() + 60
        while True:
            try:
                with urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=2):
                    break
            except OSError:
                if proc.poll() is not None or time.time() > deadline:
                    log.flush()
                    raise RuntimeError("JupyterLab did not start:\n"
                                       + (work / "lab.log").read_text()[-3000:]) from None
                time.sleep(0.5)
        yield url, token
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


def _figure_png(page) -> bytes:
    canvas = page.locator(".jupyter-matplotlib-figure canvas").first
    return canvas.screenshot()


#: number of drawn (non-white, opaque) pixels in the ipympl figure's canvas
INK = """() => {
  const c = document.querySelector('.jupyter-matplotlib-canvas-div canvas');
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
    page.goto(f"{url}/lab/tree/04_zmp_restriction.ipynb?token={token}")
    page.wait_for_selector(".jp-NotebookPanel .jp-Cell", timeout=90_000)
    # wait for the kernel, then Run > Run All Cells
    page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle']",
                           timeout=90_000)
    page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
    page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click()
    # the last code cell prints the second scenario once everything above ran
    page.wait_for_selector("text=Delta^max = 0.02, r =", timeout=180_000)
    page.wait_for_selector(".jupyter-matplotlib-figure canvas", timeout=60_000)
    # the figure is drawn: axes, lines, text (a 1040 x 656 canvas)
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
    assert page.evaluate(f"({INK})()") > 20000, "the updated figure is blank"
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
    print(f"browser test: {time.perf_counter() - t0:.1f} s")

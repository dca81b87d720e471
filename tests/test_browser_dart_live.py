"""Real browser: the DART dashboards in Voilà, driven from chromium.

Voilà serves a copy of ``notebooks/dashboards/``
(:func:`ismpc_edu.bench.browser_session.jupyter_server`:
a free port, a token, the offline template, the process ended at teardown).

``dart_push``: chromium sets the duration to 2 s and then r to 0.012 m/s through the
sliders' readouts; the Props. 1-2 status changes at once, DART re-runs (the robust robot
only, the nominal one is cached) and the status then reports the run for r = 0.012.

``dart_live``: chromium presses
*walk*, then *push left* with a 20 N, 0.5 s push, and reads the lateral CoM of the robust
robot from the dashboard's status while the robots walk. Unpushed, the walk sways within
-40.7 / +29.5 mm (8 s of the same walk in DART); the test asserts that after the push the
CoM went more than 80 mm to the left, that the push is listed as an event,
and that the MeshCat widget rendered and received commands over the kernel connection.
Stopping Voilà must end the kernel that ran the walk (nothing left behind).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest
from browser_support import MARKS

from ismpc_edu.bench.browser_session import jupyter_server

ROOT = Path(__file__).resolve().parents[1]

pytestmark = [*MARKS, pytest.mark.dart]

Y_RE = re.compile(r"robust:\s*t = ([0-9.]+) s, lateral CoM y = ([+-][0-9.]+) mm")


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True,
                         text=True, check=False).stdout
    return [int(x) for x in out.split()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return not (stat.exists() and stat.read_text().split()[2] == "Z")


@pytest.fixture(scope="module")
def voila(tmp_path_factory):
    """Stand-alone Voila on a copy of the DART dashboards (ismpc_edu.bench.browser_session: free
    port, token, offline template; the process is ended when the module is done)."""
    root = tmp_path_factory.mktemp("voila") / "dashboards"
    shutil.copytree(ROOT / "notebooks" / "dashboards", root,
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints", "*.py"))
    # the real dashboards, not the CI shortcut
    with jupyter_server(root, "voila", env={"ISMPC_EDU_TEST": None}) as server:
        yield server


def _robust_y(page) -> tuple[float, float] | None:
    text = page.locator(".widget-html-content", has_text="lateral CoM").first.inner_text()
    m = Y_RE.search(text.replace("\n", " "))
    return (float(m.group(1)), float(m.group(2))) if m else None


def _set_readout(page, label: str, value: str) -> None:
    """Type a value into a slider's editable readout (what a student can do too)."""
    box = page.locator(".widget-hslider", has_text=label).first
    box.locator(".widget-readout").click()
    page.keyboard.press("Control+A")
    page.keyboard.type(value)
    page.keyboard.press("Enter")


def test_sliders_drive_dart_in_voila(voila, browser):
    page = browser.new_page(viewport={"width": 1500, "height": 1300})
    page.goto(voila.page("voila/render/dart_push.ipynb"), timeout=120_000)
    bounds = page.locator(".widget-html-content", has_text="recursive feasibility").first
    bounds.wait_for(timeout=120_000)
    status = page.locator(".widget-html-content", has_text="DART").first
    _set_readout(page, "duration", "2")  # both robots run (2 s of walk)
    page.wait_for_selector("text=/done in/", timeout=120_000)
    before = bounds.inner_text()
    _set_readout(page, "r [m/s]", "0.012")
    # immediate feedback: the bound status for r = 0.012 (Prop. 1 not met: r < r_min)
    page.wait_for_function("(b) => document.body.innerText.includes('running')", arg=None,
                           timeout=30_000)
    assert bounds.inner_text() != before
    page.wait_for_selector("text=/r = 0.012 m\\/s/", timeout=120_000)
    text = page.locator(".widget-html-content", has_text="run for").first.inner_text()
    assert "Δmax = 0.08" in text and "R(t) = linear" in text
    assert re.search(r"robust: DART wall time\s*:?\s*[0-9.]+ s \(simulated now\)", text), text
    assert re.search(r"nominal: DART wall time\s*:?\s*[0-9.]+ s \(cached\)", text), text
    assert "done in" in status.inner_text() or "done in" in page.inner_text("body")
    page.close()


def test_push_the_live_nao_in_voila(voila, browser, tmp_path):
    page = browser.new_page(viewport={"width": 1500, "height": 1300})
    page.goto(voila.page("voila/render/dart_live.ipynb"), timeout=120_000)
    walk = page.locator("button", has_text="walk").first
    walk.wait_for(timeout=120_000)
    page.locator(".ismpc-meshcat canvas").first.wait_for(timeout=60_000)
    kernels = _children(voila.proc.pid)
    _set_readout(page, "push force", "20")
    _set_readout(page, "push duration", "0.5")
    walk.click()
    deadline = time.time() + 90
    now = None
    while time.time() < deadline:
        now = _robust_y(page)
        if now is not None and now[0] >= 1.5:
            break
        page.wait_for_timeout(200)
    assert now is not None and now[0] >= 1.5, f"the robots did not walk: {now}"
    assert abs(now[1]) < 50.0, f"before the push the sway is small: {now}"
    page.locator("button", has_text="push left").first.click()
    y_max, t_push = -1e9, now[0]
    deadline = time.time() + 90
    while time.time() < deadline:
        cur = _robust_y(page)
        if cur is not None and cur[0] > t_push:
            y_max = max(y_max, cur[1])
            if y_max > 80.0 or cur[0] > t_push + 2.0:
                break
        page.wait_for_timeout(150)
    assert y_max > 80.0, f"the lateral CoM moved only to {y_max:+.1f} mm after the push"
    events = page.locator(".widget-html-content", has_text="push left").first
    assert "20.0 N" in events.inner_text()
    commands = page.evaluate(
        "() => Number(document.querySelector('.ismpc-meshcat').dataset.commands || 0)")
    assert commands > 100, "the MeshCat widget received few commands"
    page.screenshot(path=str(tmp_path / "dart_live.png"), full_page=True)
    print(f"pushed at t = {t_push:.2f} s: lateral CoM up to {y_max:+.1f} mm; "
          f"{commands} MeshCat commands; screenshot {tmp_path / 'dart_live.png'}")
    page.close()
    # stopping the server ends the kernel that ran the walk (this test runs last)
    proc = voila.proc
    proc.terminate()
    proc.wait(timeout=30)
    give_up = time.time() + 15
    while time.time() < give_up and any(_alive(k) for k in kernels):
        time.sleep(0.3)
    assert kernels and not any(_alive(k) for k in kernels), "a kernel outlived Voila"


"""The browser benchmark's ``lab_nb04`` run for real, short: notebook 04 opened in
JupyterLab (a copy of notebooks/, 1280 x 720, file browser open), two presses per slider.

No timing is asserted (speed claims live in docs/benchmarks.md); the figures must be
there, finite and consistent with one another, and the run must leave the repository's
files as they were.
"""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

from browser_support import MARKS

from ismpc_edu.bench.browser import LAB, run_browser_bench
from ismpc_edu.bench.browser_lab import SLIDERS

pytestmark = MARKS

ROOT = Path(__file__).resolve().parents[1]


def _tracked_state() -> str:
    return subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--",
                           "notebooks"], capture_output=True, text=True, check=True).stdout


def test_lab_nb04_measures_both_sliders():
    before = _tracked_state()
    out = run_browser_bench(dashboards=(LAB,), modes=("canvas",), presses=2, lab_rounds=1)
    assert _tracked_state() == before, "the run changed files under notebooks/"
    json.dumps(out)  # what --json prints
    lab = out[LAB]
    assert lab is not None, out["notes"]
    assert not lab["notes"], lab["notes"]
    assert lab["front_end"].startswith("JupyterLab at 1280x720")
    update = lab["dashboard_update_ms"]
    assert update["n"] >= 2 and update["p50"] > 0, update  # read from the status line
    for name in SLIDERS:
        shown, drawn = lab["shown_ms"][name], lab["drawn_ms"][name]
        assert shown["n"] == drawn["n"] == 2, (name, shown, drawn)
        for s in (shown, drawn):
            assert all(math.isfinite(s[k]) and 0 < s[k] < 60_000 for k in ("p50", "p90")), s
        # the frame that shows the change comes after the one that draws it
        assert shown["p50"] >= drawn["p50"], (shown, drawn)
        assert lab["frames_per_press"][name] >= 1
        parts = lab["breakdown_ms"][name]
        assert set(parts) == {"to_kernel", "kernel", "to_page", "to_screen"}, parts
        # the kernel's share is real work (a 5 s closed loop per press), and the parts
        # add up to the shown time (medians of parts: within the spread of two presses)
        assert parts["kernel"] > 1.0 and parts["to_screen"] > 0, parts
        assert sum(parts.values()) <= shown["max"] * 1.5 + 50, (parts, shown)

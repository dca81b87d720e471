"""Notebook 04 as the student opens it in JupyterLab: key press -> changed figure frame.

The dashboards of :mod:`ismpc_edu.bench.browser` are measured in generated one-cell
notebooks at 1600 x 1000. This measurement (``lab_nb04``) opens the course's own
``notebooks/04_zmp_restriction.ipynb`` (a copy of the folder, the ``.py`` pairs included)
in JupyterLab as ``./dev lab`` configures it (the environment's settings: the pairs hidden
from the file browser, the instructor's extensions off), in a fresh workspace with the
file browser open, at 1280 x 720, runs all its cells (the kernel in the state the
notebook leaves: Delta^max = 0.02, r = r_min), and for the sliders r and Delta^max
focuses the handle and presses the arrow keys (half right, half left). Per press, with
the page's clock:

* ``drawn``: from the ``keydown`` to the first full frame drawn on the live figure's
  canvas after it (a ``drawImage``: what ``slider_ms`` of the other dashboards times);
* ``shown``: to the animation frame after the one that rendered that canvas, i.e. when
  the frame holding the change has been produced (style, layout, paint and the 3D
  view's WebGL render, if they share the frame); at most one frame interval late.

``breakdown_ms`` splits ``shown`` (medians) from the kernel messages on the page's
WebSocket (JupyterLab's binary protocol, decoded in the page; the kernel's header dates
are wall-clock times of the same machine): ``to_kernel`` (keydown -> the kernel's "busy"),
``kernel`` (-> the kernel created the figure's frame message), ``to_page`` (-> drawn:
the message's trip through the server and the page's handling of it) and ``to_screen``
(-> shown). ``dashboard_update_ms`` is the dashboard's own time per update in the
kernel (what its status line prints), the rest of ``kernel`` is the kernel's messaging
and its wait for a CPU. ``layout_px`` is where the figure and the 3D view were while the keys were
pressed (viewport pixels: the 3D view lies below the 720 px fold).

``against`` (a git revision) measures that revision's package the same way, on a second
JupyterLab server (its package first on ``PYTHONPATH``), one page of each tree after the
other, ``rounds`` times: before/after on the same machine state.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: the course's notebooks (a source checkout: the bench needs the repository)
NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
NOTEBOOK = "04_zmp_restriction"
#: bench name -> the slider's label in the dashboard
SLIDERS = {"r": "r [m/s]", "delta_max": "Δmax [m/s²]"}
VIEWPORT = (1280, 720)

#: installed before JupyterLab's scripts: figure frames, key presses, kernel traffic
HOOKS = r"""
(() => {
  const L = window.__lab = {drawn: [], shown: [], keys: [], recv: []};
  const draw = CanvasRenderingContext2D.prototype.drawImage;
  CanvasRenderingContext2D.prototype.drawImage = function (...args) {
    const out = draw.apply(this, args);
    const c = this.canvas;
    // a whole frame of a live figure (not the legends' pixels put back over the lines)
    if (c && c.classList && c.classList.contains('ismpc-live-figure-canvas')
        && args.length <= 5) {
      L.drawn.push(performance.now());
      // the frame that renders this canvas starts at the next animation frame; the one
      // after starts when it is done
      requestAnimationFrame(() => requestAnimationFrame(() => L.shown.push(performance.now())));
    }
    return out;
  };
  document.addEventListener('keydown', () => L.keys.push(performance.now()), true);
  const Send = WebSocket.prototype.send;
  WebSocket.prototype.send = function (...args) {
    if (!this.__labHooked) {
      this.__labHooked = true;
      this.addEventListener('message', (e) => L.recv.push([performance.now(), e.data]));
    }
    return Send.apply(this, args);
  };
})();
"""

#: after a key press: wait until no frame came for `quiet` ms; the press's figures
PRESS = r"""
async ([quiet, timeout]) => {
  const L = window.__lab;
  const ref = L.keys.at(-1);
  const start = performance.now();
  for (;;) {
    await new Promise((r) => setTimeout(r, 15));
    const last = Math.max(ref, ...L.drawn, ...L.shown);
    const now = performance.now();
    if (last > ref && now - last > quiet) break;
    if (now - start > timeout) break;
  }
  // JupyterLab's kernel protocol v1: n, n offsets (uint64), then channel, header,
  // parent header, metadata, content, buffers
  const text = new TextDecoder();
  const parse = (data) => {
    if (typeof data === 'string') {
      const m = JSON.parse(data);
      return {header: m.header, content: m.content};
    }
    const buf = data instanceof ArrayBuffer ? data : data.buffer;
    const dv = new DataView(buf);
    const n = Number(dv.getBigUint64(0, true));
    const off = Array.from({length: n}, (_, i) => Number(dv.getBigUint64(8 * (i + 1), true)));
    const part = (i) => JSON.parse(text.decode(new Uint8Array(
      buf, off[i], (i + 1 < n ? off[i + 1] : buf.byteLength) - off[i])));
    const header = part(1);
    const wanted = header.msg_type === 'comm_msg' || header.msg_type === 'status';
    return {header, content: wanted ? part(4) : null};
  };
  const epoch = (t) => performance.timeOrigin + t;
  let busy = null, frame = null;
  for (const [t, data] of L.recv.filter(([t]) => t > ref)) {
    let m = null;
    try { m = parse(data); } catch (e) { continue; }
    const c = m.content;
    const made = Date.parse(m.header.date) - epoch(ref);
    if (busy === null && c && c.execution_state === 'busy') busy = made;
    const state = c && c.data && c.data.state;
    if (frame === null && state && 'frame' in state) frame = {made};
  }
  const first = (xs) => {
    const a = xs.filter((t) => t > ref);
    return a.length ? a[0] - ref : null;
  };
  // the dashboard's own time of the previous update, as its status line prints it
  const status = Array.from(document.querySelectorAll('.jp-NotebookPanel .widget-html-content'))
    .map((e) => /update: ([0-9.]+) ms \(previous\)/.exec(e.textContent)).find(Boolean);
  return {drawn: first(L.drawn), shown: first(L.shown), busy,
          update: status ? Number(status[1]) : null,
          frame_made: frame && frame.made,
          frames: L.drawn.filter((t) => t > ref).length};
}
"""

#: mark the sliders to press (by their labels) and the file browser's state
FIND = r"""
(labels) => {
  const found = {};
  for (const s of document.querySelectorAll('.jp-NotebookPanel .widget-slider')) {
    const label = s.querySelector('.widget-label');
    const name = label && Object.keys(labels).find((k) => labels[k] === label.textContent.trim());
    if (name && !(name in found)) { s.dataset.labBench = name; found[name] = true; }
  }
  return Object.keys(found);
}
"""


#: where the figure and the 3D view are while the sliders are pressed (viewport pixels)
LAYOUT = r"""
() => {
  const box = (sel) => {
    const e = document.querySelector(sel);
    if (!e) return null;
    const b = e.getBoundingClientRect();
    return [b.left, b.top, b.right, b.bottom].map(Math.round);
  };
  return {figure: box('.ismpc-live-figure-canvas'), view3d: box('.ismpc-meshcat'),
          viewport: [window.innerWidth, window.innerHeight]};
}
"""


def stats(values: list[float | None]) -> dict[str, Any]:
    """p50 / p90 / max / n of the values that are not None (ms, one decimal)."""
    vals = sorted(v for v in values if v is not None)
    if not vals:
        return {"p50": None, "p90": None, "n": 0}
    p90 = vals[min(len(vals) - 1, int(round(0.9 * (len(vals) - 1))))]
    return {"p50": round(statistics.median(vals), 1), "p90": round(p90, 1),
            "max": round(vals[-1], 1), "n": len(vals)}


@dataclass
class LabPresses:
    """The presses of one tree (this checkout, or the ``against`` revision)."""

    drawn: dict[str, list[float | None]] = field(default_factory=dict)
    shown: dict[str, list[float | None]] = field(default_factory=dict)
    parts: dict[str, dict[str, list[float]]] = field(default_factory=dict)
    frames: dict[str, list[int]] = field(default_factory=dict)
    updates: list[float] = field(default_factory=list)
    layout: dict[str, Any] = field(default_factory=dict)

    def add(self, slider: str, out: dict[str, Any]) -> None:
        """One press's figures (the PRESS script's result)."""
        self.drawn.setdefault(slider, []).append(out["drawn"])
        self.shown.setdefault(slider, []).append(out["shown"])
        self.frames.setdefault(slider, []).append(out["frames"])
        if out.get("update") is not None:
            self.updates.append(out["update"])
        # the message's arrival is seen after JupyterLab's own handler, which draws: the
        # trip and the drawing are one part
        marks = (0.0, out["busy"], out["frame_made"], out["drawn"], out["shown"])
        if all(m is not None for m in marks):
            parts = self.parts.setdefault(slider, {})
            for name, a, b in zip(("to_kernel", "kernel", "to_page", "to_screen"),
                                  marks, marks[1:], strict=False):
                parts.setdefault(name, []).append(b - a)

    def report(self) -> dict[str, Any]:
        """Figures per slider: ``shown_ms``, ``drawn_ms``, ``breakdown_ms`` (medians),
        ``frames_per_press`` (median)."""
        return {
            "shown_ms": {k: stats(v) for k, v in self.shown.items()},
            "drawn_ms": {k: stats(v) for k, v in self.drawn.items()},
            "breakdown_ms": {k: {p: round(statistics.median(v), 1) for p, v in parts.items()}
                             for k, parts in self.parts.items()},
            "frames_per_press": {k: statistics.median(v) for k, v in self.frames.items()},
            # the dashboard's update in the kernel (its status line's "update ... ms",
            # Python's clock): the part of ``kernel`` that is the dashboard's own work
            "dashboard_update_ms": stats(self.updates),
            "layout_px": self.layout,
        }


def export_revision(rev: str, dest: Path) -> Path:
    """``git archive`` of the package at ``rev`` into ``dest`` (the folder to put first on
    ``PYTHONPATH``)."""
    repo = Path(__file__).resolve().parents[2]
    archive = subprocess.run(["git", "-C", str(repo), "archive", rev, "ismpc_edu"],
                             check=True, capture_output=True).stdout
    dest.mkdir(parents=True, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(dest, filter="data")
    return dest


@contextlib.contextmanager
def lab_servers(work: Path, against: str | None) -> Iterator[dict[str, Any]]:
    """JupyterLab on a copy of the course's notebooks, for this tree (``"new"``) and, with
    ``against``, for that revision's package (``"base"``)."""
    from ismpc_edu.bench.browser_session import jupyter_server

    if not (NOTEBOOKS / f"{NOTEBOOK}.ipynb").is_file():
        raise FileNotFoundError(f"{NOTEBOOKS / NOTEBOOK}.ipynb: lab_nb04 needs the "
                                "repository's notebooks/ (a source checkout)")
    trees = {"new": None}
    if against:
        trees = {"base": export_revision(against, work / "base"), **trees}
    with contextlib.ExitStack() as stack:
        servers = {}
        for label, tree in trees.items():
            root = work / label / "notebooks"
            shutil.copytree(NOTEBOOKS, root, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
            path = os.pathsep.join(p for p in (str(tree) if tree else None,
                                               os.environ.get("PYTHONPATH")) if p)
            # the student's kernel: not the test suite's short runs
            env: dict[str, str | None] = {"ISMPC_EDU_TEST": None, "PYTHONPATH": path or None}
            servers[label] = stack.enter_context(jupyter_server(root, "lab", env=env))
        yield servers


def open_notebook(browser: Any, server: Any, workspace: str) -> Any:
    """A fresh page with notebook 04 open (fresh workspace, file browser open), all its
    cells run, the live figure drawn."""
    from ismpc_edu.bench.browser_session import open_in_lab, run_all_cells

    page = browser.new_page(viewport={"width": VIEWPORT[0], "height": VIEWPORT[1]})
    page.add_init_script(HOOKS)
    open_in_lab(page, server, f"{NOTEBOOK}.ipynb", workspace)
    run_all_cells(page, timeout_ms=600_000)
    page.wait_for_function(
        "() => Array.from(document.querySelectorAll('.ismpc-live-figure-canvas'))"
        ".some(c => Number(c.dataset.frames || 0) > 0)", timeout=120_000)
    page.wait_for_timeout(3000)  # the last cell's frames, the background at the shown size
    return page


def press_sliders(page: Any, presses: int, into: LabPresses, quiet_ms: float = 350.0,
                  timeout_ms: float = 6000.0) -> list[str]:
    """Press the arrow keys on each slider of :data:`SLIDERS` (``presses`` times, half
    right, half left); returns the sliders found."""
    found = page.evaluate(FIND, SLIDERS)
    for name in SLIDERS:
        if name not in found:
            continue
        handle = page.locator(f"[data-lab-bench='{name}'] .noUi-handle").first
        handle.scroll_into_view_if_needed()
        handle.focus()
        page.wait_for_timeout(300)
        into.layout = page.evaluate(LAYOUT)
        for j in range(presses):
            handle.press("ArrowRight" if j < presses // 2 else "ArrowLeft")
            into.add(name, page.evaluate(PRESS, [quiet_ms, timeout_ms]))
    return found


def measure_lab_nb04(browser: Any, presses: int = 8, rounds: int = 2,
                     against: str | None = None) -> dict[str, Any]:
    """The ``lab_nb04`` figures (module docstring): ``rounds`` pages per tree, ``presses``
    per slider and page; with ``against``, that revision's figures under ``"against"``
    and the ratios new / base of the medians of ``shown``."""
    from ismpc_edu.bench.browser_session import JupyterServer

    result: dict[str, LabPresses] = {}
    notes: dict[str, str] = {}
    with tempfile.TemporaryDirectory(prefix="ismpc-bench-lab-") as tmp, \
            lab_servers(Path(tmp), against) as servers:
        for rnd in range(rounds):
            for label, server in servers.items():
                print(f"[bench --browser] lab_nb04 ({label}, round {rnd + 1})",
                      file=sys.stderr, flush=True)
                assert isinstance(server, JupyterServer)
                page = open_notebook(browser, server, f"bench{rnd}")
                try:
                    found = press_sliders(page, presses, result.setdefault(label, LabPresses()))
                    missing = sorted(set(SLIDERS) - set(found))
                    if missing:
                        notes[f"{label} round {rnd + 1}"] = f"sliders not found: {missing}"
                finally:
                    page.close()
                    server.shutdown_kernels()
    out = {"notebook": f"notebooks/{NOTEBOOK}.ipynb",
           "front_end": f"JupyterLab at {VIEWPORT[0]}x{VIEWPORT[1]}, file browser open",
           "presses_per_slider": presses * rounds, **result["new"].report(), "notes": notes}
    if against:
        base = result["base"].report()
        out["against"] = {"rev": against, **base}
        out["ratio_shown_p50"] = {
            k: (round(v["p50"] / base["shown_ms"][k]["p50"], 2)
                if v["p50"] and base["shown_ms"].get(k, {}).get("p50") else None)
            for k, v in out["shown_ms"].items()}
    return out

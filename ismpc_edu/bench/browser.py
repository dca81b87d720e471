"""Real-browser benchmark of the LIP-level dashboards: key press / drag -> redrawn figure.

``ismpc-edu bench --browser --json`` starts JupyterLab (free port, token, a temporary
folder) and Debian chromium, opens one small notebook per dashboard (``%matplotlib
widget``, the dashboard exactly as the course notebooks build it), runs it, and then for
every slider of the dashboard:

* focuses the slider's handle and presses the arrow keys (``presses`` times, half
  right, half left, so the value comes back), and measures in the page, with the page's
  own clock, from the ``keydown`` event to the last repaint of the figure that follows
  (a ``drawImage`` onto the figure's on-screen canvas; for the dashboard without a
  figure, the paper-check explorer, the last change of its status/table HTML), waiting
  until nothing has changed for ``quiet_ms``;
* for a few sliders, drags the handle (pointer down, ``drag_steps`` moves 25 ms apart,
  up) and measures from the ``pointerup`` to the last repaint: how long the figure
  takes to settle after the release (if updates piled up, this grows with the drag).

For notebook 04 (restriction) the MeshCat view's update is also timed (the last change
of its rendered-frames counter `data-renders`: when the view is drawn), reported as
``lip3d.<slider>``; ``lip3d_received.<slider>`` is when its commands arrived.

The DART dashboards of notebooks 07/08 (``dart_push``, ``dart_ramps``: not in the default
set, select them with ``dashboards=``; about 2-3 min each) start from one finished
comparison (``dash.run()``, as after the notebook's button) and are timed twice per
slider:

* a key press on Δmax or r -> the last change of the Props. 1-2 bound status
  (``slider_ms``: what the 100 ms target is about; each press also starts a DART re-run
  in the kernel, so the next presses are answered while DART runs; a press that changes
  no line of the status is counted in ``notes``; w_m does not enter the status);
* a drag's release -> the re-run's results shown: the last change of the recorded 3D
  page, the plots and the "done" state (``dart_rerun_ms``; the kernel's own time of the
  re-run, read from that state, in ``dart_rerun_kernel_s``), for Δmax, r and w_m (w_m
  re-runs both robots, the others the robust one). The drags go alternately
  right and left, each further out, so that every release is a new value (the dashboard
  caches runs by value).

Every dashboard is measured with each figure mechanism of ``modes`` (``"canvas"``: the
data-only :class:`~ismpc_edu.viz.live_figure.LiveFigure`, the default; ``"ipympl"``:
blitted PNG frames), one after the other in the same run, so that they are compared on
the same machine state. The first mode gives ``slider_ms`` and ``drag_settle_ms``; every
mode is in ``by_mode``. ``breakdown_ms`` splits a key press (medians, from the page's
WebSocket traffic): ``to_kernel`` (key -> the slider's message leaves the page),
``kernel_and_wire`` (-> the last message received before the figure's last repaint:
compute, rendering/encoding in the kernel, transport) and ``front_end`` (-> that repaint).

``lab_nb04`` (in the default set) is notebook 04 itself as the student opens it:
JupyterLab at 1280 x 720 with the file browser open, key press -> the first changed
figure frame drawn and shown (:mod:`ismpc_edu.bench.browser_lab`), under ``lab_nb04``.

It is a benchmark (numbers to read, on a machine whose load is reported beside them),
not a test.
"""

from __future__ import annotations

import contextlib
import json
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: the dashboards as the course notebooks build them: (module, class, arguments)
DASHBOARDS: dict[str, tuple[str, str, str]] = {
    "restriction": ("restriction_dashboard", "RestrictionDashboard", "duration=5.0"),
    "lip": ("lip_dashboard", "LipDashboard", ""),
    "nominal": ("nominal_dashboard", "NominalDashboard", "duration=6.0"),
    "disturbance": ("disturbance_dashboard", "DisturbanceDashboard", "duration=6.0"),
    "paper_check": ("paper_check_dashboard", "PaperCheckExplorer", ""),
    "sweep": ("sweep_dashboard", "SweepDashboard", ""),
    # for diagnosis (not in the default set): notebook 04's dashboard without its 3D view
    "restriction_no3d": ("restriction_dashboard", "RestrictionDashboard",
                         "duration=5.0, show_3d=False"),
    # notebooks 07/08 (not in the default set: each re-run is seconds of DART)
    "dart_push": ("dart_dashboard", "DartComparison", '"push", duration=10.0'),
    "dart_ramps": ("dart_dashboard", "DartComparison", '"ramps", duration=10.0'),
    # for diagnosis: notebook 07's dashboard without its recorded 3D page
    "dart_push_no3d": ("dart_dashboard", "DartComparison",
                       '"push", duration=10.0, show_3d=False'),
}

#: notebook 04 as the student opens it (ismpc_edu.bench.browser_lab), not a generated one
LAB = "lab_nb04"

#: the DART dashboards: the sliders whose key presses are timed (those that enter the
#: Props. 1-2 status: w_m does not) and those dragged and released (re-run timed); the
#: duration slider is left alone. DART_SETUP runs before the measurement (one finished
#: comparison: the nominal run cached, the 3D page shown).
DART = {"dart_push": (("delta_max", "r"), ("delta_max", "r", "w_m")),
        "dart_ramps": (("delta_max", "r"), ("delta_max", "r")),
        "dart_push_no3d": (("delta_max", "r"), ("delta_max", "r", "w_m"))}
DART_SETUP = """
for _attr in ("bounds", "view3d", "state"):
    getattr(dash, _attr).add_class("bench-" + _attr)
dash.run()"""

#: sliders that are dragged as well as pressed
DRAGGED = {"restriction": ("delta_max", "r"), "lip": ("x_z",), "disturbance": ("w_m",)}

#: instrumentation installed in the page before any of JupyterLab's scripts
PAGE_HOOKS = r"""
(() => {
  const B = window.__bench = {draws: [], frames: [], keys: [], downs: [], ups: [],
                              html: [], d3: [], d3draw: [], bounds: [], view3d: [], state: []};
  const draw = CanvasRenderingContext2D.prototype.drawImage;
  CanvasRenderingContext2D.prototype.drawImage = function (...args) {
    const out = draw.apply(this, args);
    const c = this.canvas;
    if (c && c.isConnected && c.closest && c.closest('.bench-dashboard')) {
      const now = performance.now();
      B.draws.push(now);
      // a whole frame (not a legend's pixels put back over the lines by LiveFigure)
      if (args.length <= 5) B.frames.push(now);
    }
    return out;
  };
  // the non-ipympl figure (an ipywidgets.Image): a new PNG loaded into the <img>
  document.addEventListener('load', (e) => {
    const t = e.target;
    if (t && t.tagName === 'IMG' && t.closest && t.closest('.bench-dashboard')) {
      B.draws.push(performance.now());
    }
  }, true);
  document.addEventListener('keydown', () => B.keys.push(performance.now()), true);
  // the kernel connection's traffic (for the breakdown of a key press)
  B.sent = []; B.recv = [];
  const Send = WebSocket.prototype.send;
  WebSocket.prototype.send = function (...args) {
    B.sent.push(performance.now());
    if (!this.__benchHooked) {
      this.__benchHooked = true;
      this.addEventListener('message', () => B.recv.push(performance.now()));
    }
    return Send.apply(this, args);
  };
  document.addEventListener('pointerdown', () => B.downs.push(performance.now()), true);
  document.addEventListener('pointerup', () => B.ups.push(performance.now()), true);
  const watch = () => {
    const root = document.querySelector('.bench-dashboard');
    if (!root) { setTimeout(watch, 200); return; }
    new MutationObserver((records) => {
      const now = performance.now();
      for (const r of records) {
        const el = r.target.nodeType === 1 ? r.target : r.target.parentElement;
        if (!el) continue;
        if (el.closest('.ismpc-meshcat')) {
          if (r.attributeName === 'data-commands') B.d3.push(now);
          if (r.attributeName === 'data-renders') B.d3draw.push(now);
        } else if (el.closest('.widget-html')) {
          B.html.push(now);
          // the DART dashboards' parts (bench-* classes added by DART_SETUP)
          for (const k of ['bounds', 'view3d', 'state']) {
            if (el.closest('.bench-' + k)) B[k].push(now);
          }
        }
      }
    }).observe(root, {subtree: true, childList: true, characterData: true, attributes: true,
                      attributeFilter: ['data-commands', 'data-renders']});
  };
  watch();
})();
"""

#: wait in the page until nothing changed for `quiet` ms after the reference event
SETTLE = r"""
async ([kind, quiet, timeout, series]) => {
  const B = window.__bench;
  const ref = (kind === 'key' ? B.keys : B.ups).at(-1);
  const after = (xs) => xs.filter((t) => t > ref);
  const start = performance.now();
  const watched = series || ['draws', 'html', 'd3', 'd3draw'];
  for (;;) {
    await new Promise((r) => setTimeout(r, 15));
    const events = watched.flatMap((k) => after(B[k]));
    const last = events.length ? Math.max(...events) : null;
    const now = performance.now();
    if (last !== null && now - last > quiet) break;
    if (now - start > timeout) break;
  }
  const last = (xs) => { const a = after(xs); return a.length ? a.at(-1) - ref : null; };
  const down = B.downs.length ? B.downs.at(-1) : ref;
  const lastDraw = after(B.draws).at(-1);
  const sent = after(B.sent)[0];
  const recv = lastDraw === undefined ? [] : after(B.recv).filter((t) => t <= lastDraw);
  return {draw: last(B.draws), html: last(B.html), d3: last(B.d3), d3draw: last(B.d3draw),
          bounds: last(B.bounds),
          sent: sent === undefined ? null : sent - ref,
          recv: recv.length ? recv.at(-1) - ref : null,
          n_draws: after(B.frames).length,
          n_during: [...B.draws, ...B.html].filter((t) => t > down && t <= ref).length};
}
"""


#: intervals between the page's animation frames over `ms` (p50, max, frames)
FRAME_INTERVALS = r"""
async (ms) => {
  const ts = [];
  await new Promise((done) => {
    const t0 = performance.now();
    const f = (t) => { ts.push(t); if (t - t0 < ms) requestAnimationFrame(f); else done(); };
    requestAnimationFrame(f);
  });
  const d = ts.slice(1).map((t, i) => t - ts[i]).sort((a, b) => a - b);
  return {p50: Math.round(d[d.length >> 1]), max: Math.round(d.at(-1)), frames: d.length};
}
"""

#: after a drag's release on a DART dashboard: wait for the re-run's end (its "done" state
#: after the release, then `quiet` ms without a change of the 3D page, plots or state);
#: None if no run started within 3 s (the value did not change)
RERUN = r"""
async ([quiet, timeout]) => {
  const B = window.__bench;
  const ref = B.ups.at(-1);
  const after = (xs) => xs.filter((t) => t > ref);
  const text = () => (document.querySelector('.bench-state') || {}).textContent || '';
  const start = performance.now();
  for (;;) {
    await new Promise((r) => setTimeout(r, 25));
    const now = performance.now();
    const events = [...after(B.view3d), ...after(B.draws), ...after(B.state)];
    const last = events.length ? Math.max(...events) : null;
    if (last === null && now - start > 3000) return null;
    if (last !== null && /done|failed/.test(text()) && now - last > quiet) break;
    if (now - start > timeout) break;
  }
  const last = (xs) => { const a = after(xs); return a.length ? a.at(-1) - ref : null; };
  return {view3d: last(B.view3d), draw: last(B.draws), state: last(B.state), text: text()};
}
"""


def _notebook(module: str, cls: str, args: str, mode: str = "canvas",
              setup: str = "") -> dict[str, Any]:
    import nbformat

    code = f"""%matplotlib widget
import ipywidgets as W
import ismpc_edu.widgets.dashboard as _base
_base.FIGURE_MODE = {mode!r}
from ismpc_edu.widgets.{module} import {cls}
dash = {cls}({args})
for _name, _w in vars(dash).items():
    if isinstance(_w, (W.FloatSlider, W.IntSlider)):
        _w.add_class("bench-slider-" + _name)
dash.widget.add_class("bench-dashboard"){setup}
dash.widget"""
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(code)]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    return nb


def _median(values: list[float]) -> float | None:
    vals = [v for v in values if v is not None]
    return round(statistics.median(vals), 1) if vals else None


def _stats(values: list[float]) -> dict[str, Any]:
    vals = sorted(v for v in values if v is not None)
    if not vals:
        return {"p50": None, "p90": None, "n": 0}
    p90 = vals[min(len(vals) - 1, int(round(0.9 * (len(vals) - 1))))]
    return {"p50": round(statistics.median(vals), 1), "p90": round(p90, 1), "n": len(vals),
            "max": round(vals[-1], 1)}


@dataclass
class BrowserBench:
    """Settings of the benchmark (see the module docstring)."""

    dashboards: tuple[str, ...] = ("restriction", "lip", "nominal", "disturbance",
                                   "paper_check", "sweep", LAB)
    presses: int = 8
    drags: int = 3
    drag_steps: int = 16
    quiet_ms: float = 350.0
    timeout_ms: float = 6000.0
    viewport: tuple[int, int] = (1600, 1000)
    modes: tuple[str, ...] = ("canvas", "ipympl")
    #: lab_nb04: pages opened per tree (each: ``presses`` per slider), and a git revision
    #: measured the same way, page for page (before/after)
    lab_rounds: int = 2
    lab_against: str | None = None
    raw: dict[str, list[float]] = field(default_factory=dict)
    rerun: dict[str, list[float | None]] = field(default_factory=dict)
    rerun_kernel: dict[str, list[float]] = field(default_factory=dict)
    frame_interval: dict[str, dict[str, Any]] = field(default_factory=dict)
    frames: dict[str, list[int]] = field(default_factory=dict)
    parts: dict[str, dict[str, list[float]]] = field(default_factory=dict)

    def run(self) -> dict[str, Any]:
        from ismpc_edu.bench.browser_session import chromium, jupyter_server

        unknown = set(self.dashboards) - set(DASHBOARDS) - {LAB}
        if unknown:
            from ismpc_edu.core.exceptions import ParameterError

            raise ParameterError(f"dashboards must be among {sorted([*DASHBOARDS, LAB])}, "
                                 f"got {sorted(unknown)}")
        from ismpc_edu.widgets.dashboard import FIGURE_MODES

        if not self.modes or set(self.modes) - set(FIGURE_MODES):
            from ismpc_edu.core.exceptions import ParameterError

            raise ParameterError(f"modes must be among {list(FIGURE_MODES)}, "
                                 f"got {list(self.modes)}")
        import nbformat

        load0 = os.getloadavg()
        t_start = time.perf_counter()
        per_mode: dict[str, dict[str, Any]] = {}
        notes: dict[str, str] = {}
        lab: dict[str, Any] | None = None
        generated = [n for n in self.dashboards if n != LAB]
        shots: Path | None = None
        with tempfile.TemporaryDirectory(prefix="ismpc-bench-") as tmp:
            root = Path(tmp) / "nb"
            root.mkdir()
            for mode in self.modes:
                for name in generated:
                    nbformat.write(_notebook(*DASHBOARDS[name], mode=mode,
                                             setup=DART_SETUP if name in DART else ""),
                                   root / f"bench_{name}_{mode}.ipynb")
            with jupyter_server(root, "lab") as server, chromium() as browser:
                for name in generated:
                    # the modes one after the other per dashboard: same machine state
                    for mode in self.modes:
                        slider_ms, drag_ms = per_mode.setdefault(mode, ({}, {}))
                        print(f"[bench --browser] {name} ({mode})", file=sys.stderr,
                              flush=True)
                        page = browser.new_page(viewport={"width": self.viewport[0],
                                                          "height": self.viewport[1]})
                        try:
                            notes.update(self._measure(page, server, name, mode, slider_ms,
                                                       drag_ms))
                        except Exception as exc:  # noqa: BLE001 - reported, others run
                            # a private folder (mkdtemp, 0700), kept: the note names it
                            shots = shots or Path(tempfile.mkdtemp(prefix="ismpc-bench-shots-"))
                            shot = shots / f"{name}-{mode}-failed.png"
                            with contextlib.suppress(Exception):
                                page.screenshot(path=str(shot))
                            notes[f"{name} ({mode})"] = (
                                f"failed: {type(exc).__name__}: {str(exc)[:200]} "
                                f"(screenshot {shot})")
                        finally:
                            page.close()
                            server.shutdown_kernels()
                if LAB in self.dashboards:
                    from ismpc_edu.bench.browser_lab import measure_lab_nb04

                    try:
                        lab = measure_lab_nb04(browser, self.presses, self.lab_rounds,
                                               self.lab_against)
                    except Exception as exc:  # noqa: BLE001 - reported with the rest
                        notes[LAB] = f"failed: {type(exc).__name__}: {str(exc)[:300]}"
        first = self.modes[0]
        slider_ms, drag_ms = per_mode.get(first, ({}, {}))
        self.raw = {f"{kind}:{m}:{k}": v for m, (sl, dr) in per_mode.items()
                    for kind, d in (("press", sl), ("drag", dr)) for k, v in d.items()}
        return {
            "front_end": f"JupyterLab, figures by {first!r} (LiveFigure when 'canvas'), "
                         "Debian chromium (headless)",
            "slider_ms": {k: _stats(v) for k, v in slider_ms.items()},
            "drag_settle_ms": {k: _stats(v) for k, v in drag_ms.items()},
            "by_mode": {m: {"slider_ms": {k: _stats(v) for k, v in sl.items()},
                            "drag_settle_ms": {k: _stats(v) for k, v in dr.items()}}
                        for m, (sl, dr) in per_mode.items()},
            # DART dashboards (dashboards=("dart_push", ...)): release -> re-run shown
            "dart_rerun_ms": {k: _stats(v) for k, v in self.rerun.items()},
            "dart_rerun_kernel_s": {k: _median(v) for k, v in self.rerun_kernel.items()},
            "dart_frame_interval_ms": self.frame_interval,
            "breakdown_ms": {k: {part: _median(v) for part, v in parts.items()}
                             for k, parts in self.parts.items()},
            # figure repaints per key press (1 = one frame per update, nothing redrawn twice)
            "frames_per_press": {k: statistics.median(v) for k, v in self.frames.items()},
            # notebook 04 in JupyterLab as the student opens it (module docstring)
            LAB: lab,
            "presses_per_slider": self.presses,
            "drags_per_slider": self.drags,
            "load_avg_1min": {"start": round(load0[0], 2),
                              "end": round(os.getloadavg()[0], 2)},
            "cpus": os.cpu_count(),
            "wall_s": round(time.perf_counter() - t_start, 1),
            "notes": notes,
        }

    def _measure(self, page: Any, server: Any, name: str, mode: str,
                 slider_ms: dict[str, list[float]],
                 drag_ms: dict[str, list[float]]) -> dict[str, str]:
        """Open the dashboard's notebook, run it, press and drag its sliders."""
        from ismpc_edu.bench.browser_session import run_all_cells

        page.add_init_script(PAGE_HOOKS)
        page.goto(server.page(f"lab/tree/bench_{name}_{mode}.ipynb?reset"))
        run_all_cells(page)
        page.wait_for_selector(".bench-dashboard", timeout=60_000)
        page.wait_for_timeout(3000)  # the first frames, the resent full frame
        handles = page.locator(".bench-dashboard [class*='bench-slider-']")
        names = [c.split("bench-slider-")[1].split()[0]
                 for c in handles.evaluate_all("els => els.map(e => e.className)")]
        if name == "sweep":
            return {name: (f"sliders {names}: they set the next sweep's size; the figure is "
                           "redrawn by the Run button, not by a slider")}
        if name in DART:
            return self._measure_dart(page, handles, names, name, mode, slider_ms)
        for i, sl in enumerate(names):
            handle = handles.nth(i).locator(".noUi-handle")
            handle.scroll_into_view_if_needed()
            handle.focus()
            for j in range(self.presses):
                key = "ArrowRight" if j < self.presses // 2 else "ArrowLeft"
                handle.press(key)
                out = page.evaluate(SETTLE, ["key", self.quiet_ms, self.timeout_ms])
                fig = out["draw"] if out["draw"] is not None else out["html"]
                slider_ms.setdefault(f"{name}.{sl}", []).append(fig)
                self.frames.setdefault(f"{mode}:{name}.{sl}", []).append(out["n_draws"])
                if out["draw"] is not None and out["sent"] is not None \
                        and out["recv"] is not None:
                    parts = self.parts.setdefault(f"{mode}:{name}.{sl}", {})
                    parts.setdefault("to_kernel", []).append(out["sent"])
                    parts.setdefault("kernel_and_wire", []).append(out["recv"] - out["sent"])
                    parts.setdefault("front_end", []).append(out["draw"] - out["recv"])
                # the 3D view: when it is drawn (what the student sees), and when its
                # commands arrived (diagnosis: the rest is the viewer's wait + render)
                if out["d3draw"] is not None:
                    slider_ms.setdefault(f"lip3d.{sl}", []).append(out["d3draw"])
                if out["d3"] is not None:
                    slider_ms.setdefault(f"lip3d_received.{sl}", []).append(out["d3"])
            if sl in DRAGGED.get(name, ()):
                box = handle.bounding_box()
                x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
                for d in range(self.drags):
                    sign = 1 if d % 2 == 0 else -1
                    page.mouse.move(x, y)
                    page.mouse.down()
                    for s in range(1, self.drag_steps + 1):
                        page.mouse.move(x + sign * 6 * s, y)
                        page.wait_for_timeout(25)
                    page.mouse.up()
                    x += sign * 6 * self.drag_steps
                    out = page.evaluate(SETTLE, ["up", 600.0, 15_000.0])
                    fig = out["draw"] if out["draw"] is not None else out["html"]
                    if fig is None and out["n_during"] > 0:
                        fig = 0.0  # the last frame came before the release: settled
                    drag_ms.setdefault(f"{name}.{sl}", []).append(fig)
        return {}


    def _measure_dart(self, page: Any, handles: Any, names: list[str], name: str, mode: str,
                      slider_ms: dict[str, list[float]]) -> dict[str, str]:
        """A DART dashboard: key press -> bound status, release -> re-run shown."""
        import re

        state = ".bench-dashboard .bench-state"
        done = (f"(document.querySelector('{state}') || {{}}).textContent"
                ".match(/done|failed/) !== null")
        page.wait_for_function(done, timeout=180_000)  # the set-up comparison is shown
        page.wait_for_timeout(1000)
        # how often the page's main thread gets to draw a frame (the recorded 3D page's
        # WebGL, software-rendered in headless chromium, competes with the widgets)
        self.frame_interval[name] = page.evaluate(FRAME_INTERVALS, 2000)
        notes = {}
        pressed, released = DART[name]
        for sl in dict.fromkeys(pressed + released):
            if sl not in names:
                notes[f"{name}.{sl}"] = f"no such slider (sliders: {names})"
                continue
            handle = handles.nth(names.index(sl)).locator(".noUi-handle")
            handle.scroll_into_view_if_needed()
            handle.focus()
            unchanged = 0
            for j in range(self.presses if sl in pressed else 0):
                handle.press("ArrowRight" if j < self.presses // 2 else "ArrowLeft")
                # a press that changes no line of the status sends none: 2 s is "unchanged"
                out = page.evaluate(SETTLE, ["key", self.quiet_ms, 2000.0, ["bounds"]])
                if out["bounds"] is None:
                    unchanged += 1
                else:
                    slider_ms.setdefault(f"{name}.{sl}", []).append(out["bounds"])
            if unchanged:
                notes[f"{name}.{sl} presses"] = (f"{unchanged} of {self.presses} changed no "
                                                 "line of the bound status (not timed)")
            # the run the last press started ends (cached: the presses came back)
            page.wait_for_timeout(200)
            page.wait_for_function(done, timeout=180_000)
            if sl not in released:
                continue
            for d in range(self.drags):
                # +a, -2a, +3a, ... from where the handle is (it stops at the track's
                # ends): every release a value not simulated before
                box = handle.bounding_box()
                x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
                step = (1 if d % 2 == 0 else -1) * (d + 1) * 2.0
                page.mouse.move(x, y)
                page.mouse.down()
                for s in range(1, self.drag_steps + 1):
                    page.mouse.move(x + step * s, y)
                    page.wait_for_timeout(25)
                page.mouse.up()
                out = page.evaluate(RERUN, [500.0, 120_000.0])
                key = f"{name}.{sl}"
                if out is None:
                    notes[f"{key} drag {d}"] = "the release started no run (value unchanged)"
                    continue
                shown = [v for v in (out["view3d"], out["draw"], out["state"]) if v is not None]
                self.rerun.setdefault(key, []).append(max(shown) if shown else None)
                m = re.search(r"done in ([0-9.]+) s", out["text"])
                if m:
                    self.rerun_kernel.setdefault(key, []).append(float(m.group(1)))
        return notes


def run_browser_bench(**kwargs: Any) -> dict[str, Any]:
    """Run :class:`BrowserBench` with ``kwargs`` and return its figures."""
    return BrowserBench(**kwargs).run()


def main(argv: list[str] | None = None) -> int:
    """``python -m ismpc_edu.bench.browser [--dashboards a,b] [--modes canvas]``."""
    import argparse

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dashboards", help=f"comma-separated, among {sorted(DASHBOARDS)}")
    p.add_argument("--modes", help="comma-separated figure modes (canvas, ipympl, image)")
    p.add_argument("--presses", type=int)
    p.add_argument("--drags", type=int)
    p.add_argument("--lab-rounds", type=int, help="lab_nb04: pages opened per tree")
    p.add_argument("--against", metavar="REV",
                   help="lab_nb04: also git revision REV's package, page for page")
    args = p.parse_args(argv)
    kwargs: dict[str, Any] = {}
    for k in ("dashboards", "modes"):
        if getattr(args, k):
            kwargs[k] = tuple(v.strip() for v in getattr(args, k).split(",") if v.strip())
    for k in ("presses", "drags", "lab_rounds"):
        if getattr(args, k) is not None:
            kwargs[k] = getattr(args, k)
    if args.against:
        kwargs["lab_against"] = args.against
    print(json.dumps(run_browser_bench(**kwargs), indent=2))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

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
of its received-commands counter), reported as ``lip3d.<slider>``.

Every dashboard is measured with each figure mechanism of ``modes`` (``"canvas"``: the
data-only :class:`~ismpc_edu.viz.live_figure.LiveFigure`, the default; ``"ipympl"``:
blitted PNG frames), one after the other in the same run, so that they are compared on
the same machine state. The first mode gives ``slider_ms`` and ``drag_settle_ms``; every
mode is in ``by_mode``. ``breakdown_ms`` splits a key press (medians, from the page's
WebSocket traffic): ``to_kernel`` (key -> the slider's message leaves the page),
``kernel_and_wire`` (-> the last message received before the figure's last repaint:
compute, rendering/encoding in the kernel, transport) and ``front_end`` (-> that repaint).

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
}

#: sliders that are dragged as well as pressed
DRAGGED = {"restriction": ("delta_max", "r"), "lip": ("x_z",), "disturbance": ("w_m",)}

#: instrumentation installed in the page before any of JupyterLab's scripts
PAGE_HOOKS = r"""
(() => {
  const B = window.__bench = {draws: [], frames: [], keys: [], downs: [], ups: [],
                              html: [], d3: []};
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
        } else if (el.closest('.widget-html')) B.html.push(now);
      }
    }).observe(root, {subtree: true, childList: true, characterData: true, attributes: true,
                      attributeFilter: ['data-commands']});
  };
  watch();
})();
"""

#: wait in the page until nothing changed for `quiet` ms after the reference event
SETTLE = r"""
async ([kind, quiet, timeout]) => {
  const B = window.__bench;
  const ref = (kind === 'key' ? B.keys : B.ups).at(-1);
  const after = (xs) => xs.filter((t) => t > ref);
  const start = performance.now();
  for (;;) {
    await new Promise((r) => setTimeout(r, 15));
    const events = [...after(B.draws), ...after(B.html), ...after(B.d3)];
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
  return {draw: last(B.draws), html: last(B.html), d3: last(B.d3),
          sent: sent === undefined ? null : sent - ref,
          recv: recv.length ? recv.at(-1) - ref : null,
          n_draws: after(B.frames).length,
          n_during: [...B.draws, ...B.html].filter((t) => t > down && t <= ref).length};
}
"""


def _notebook(module: str, cls: str, args: str, mode: str = "canvas") -> dict[str, Any]:
    import nbformat

    code = f"""%matplotlib widget
import ipywidgets as W
import ismpc_edu.widgets.base as _base
_base.FIGURE_MODE = {mode!r}
from ismpc_edu.widgets.{module} import {cls}
dash = {cls}({args})
for _name, _w in vars(dash).items():
    if isinstance(_w, (W.FloatSlider, W.IntSlider)):
        _w.add_class("bench-slider-" + _name)
dash.widget.add_class("bench-dashboard")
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
                                   "paper_check", "sweep")
    presses: int = 8
    drags: int = 3
    drag_steps: int = 16
    quiet_ms: float = 350.0
    timeout_ms: float = 6000.0
    viewport: tuple[int, int] = (1600, 1000)
    modes: tuple[str, ...] = ("canvas", "ipympl")
    raw: dict[str, list[float]] = field(default_factory=dict)
    frames: dict[str, list[int]] = field(default_factory=dict)
    parts: dict[str, dict[str, list[float]]] = field(default_factory=dict)

    def run(self) -> dict[str, Any]:
        from .browser_session import chromium, jupyter_server

        unknown = set(self.dashboards) - set(DASHBOARDS)
        if unknown:
            from .exceptions import ParameterError

            raise ParameterError(f"dashboards must be among {sorted(DASHBOARDS)}, "
                                 f"got {sorted(unknown)}")
        from .widgets.base import FIGURE_MODES

        if not self.modes or set(self.modes) - set(FIGURE_MODES):
            from .exceptions import ParameterError

            raise ParameterError(f"modes must be among {list(FIGURE_MODES)}, "
                                 f"got {list(self.modes)}")
        import nbformat

        load0 = os.getloadavg()
        t_start = time.perf_counter()
        per_mode: dict[str, dict[str, Any]] = {}
        notes: dict[str, str] = {}
        with tempfile.TemporaryDirectory(prefix="ismpc-bench-") as tmp:
            root = Path(tmp) / "nb"
            root.mkdir()
            for mode in self.modes:
                for name in self.dashboards:
                    nbformat.write(_notebook(*DASHBOARDS[name], mode=mode),
                                   root / f"bench_{name}_{mode}.ipynb")
            with jupyter_server(root, "lab") as server, chromium() as browser:
                for name in self.dashboards:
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
                            shot = (Path(tempfile.gettempdir())
                                    / f"ismpc-bench-{name}-{mode}-failed.png")
                            with contextlib.suppress(Exception):
                                page.screenshot(path=str(shot))
                            notes[f"{name} ({mode})"] = (
                                f"failed: {type(exc).__name__}: {str(exc)[:200]} "
                                f"(screenshot {shot})")
                        finally:
                            page.close()
                            server.shutdown_kernels()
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
            "breakdown_ms": {k: {part: _median(v) for part, v in parts.items()}
                             for k, parts in self.parts.items()},
            # figure repaints per key press (1 = one frame per update, nothing redrawn twice)
            "frames_per_press": {k: statistics.median(v) for k, v in self.frames.items()},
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
        from .browser_session import run_all_cells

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
                if out["d3"] is not None:
                    slider_ms.setdefault(f"lip3d.{sl}", []).append(out["d3"])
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


def run_browser_bench(**kwargs: Any) -> dict[str, Any]:
    """Run :class:`BrowserBench` with ``kwargs`` and return its figures."""
    return BrowserBench(**kwargs).run()


if __name__ == "__main__":  # pragma: no cover
    print(json.dumps(run_browser_bench(), indent=2))

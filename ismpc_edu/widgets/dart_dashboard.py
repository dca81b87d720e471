"""Notebooks 07-08 dashboard: the NAO in DART, nominal vs robust IS-MPC side by side.

DART runs take seconds, so they start from a button, report progress (a bar that moves
with the simulated ticks of both runs), and end in

* a MeshCat animation replaying both runs side by side (a recorded, self-contained page:
  it works on JupyterHub and Binder without any port forwarding), recorded inside the
  DART loop by a per-tick callback (:class:`~ismpc_edu.viz.dart_recording.DartRecorder`);
* the CoM / ZMP of both runs on the disturbed axis (y for the push, x for the ramps), with
  the ZMP bounds, and the disturbance with its estimate.

The simulations are :func:`ismpc_edu.dart.simulate_dart.run_dart_scenario` (the same
IS-MPC controller object as the LIP loop).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import ipywidgets as widgets
import numpy as np

from ..params import GaitParams, preset
from ..result import SimulationResult
from ..viz.plots import COLOURS
from .base import Dashboard, FigurePane, html_status, new_figure, set_limits, slider

#: Colours of the two robots in the side-by-side view (nominal greyish red, robust blue).
ROBOT_RGBA = {"nominal": (0.80, 0.45, 0.40, 1.0), "robust": (0.35, 0.55, 0.85, 1.0)}


@dataclass
class DartSnapshot:
    """Last DART comparison.

    Attributes
    ----------
    results : dict
        ``{"nominal": SimulationResult, "robust": SimulationResult}``.
    summaries : dict
        Their :meth:`~ismpc_edu.result.SimulationResult.summary` plus ``fell`` and
        ``fall_time``.
    page_bytes : int
        Size of the recorded MeshCat page.
    """

    results: dict[str, SimulationResult]
    summaries: dict[str, dict[str, Any]]
    page_bytes: int = 0
    wall_s: dict[str, float] = field(default_factory=dict)


class DartComparison(Dashboard):
    """Nominal vs robust IS-MPC on the DART NAO for one of the paper's scenarios.

    Parameters
    ----------
    scenario : {"push", "ramps"}
        Sim. 1 (lateral push, Fig. 3) or Sim. 2 (unknown ramps, Fig. 4).
    duration : float
        Simulated time (s); the slider starts there.
    gait : GaitParams
        Defaults to the ``nao_dart`` preset (walking height 0.26 m).
    show_3d : bool
        Build the recorded MeshCat page after each comparison.

    Attributes
    ----------
    duration : FloatSlider
    run_button : Button
    progress : IntProgress
    log : Output
    view3d : HTML
        The recorded side-by-side page (an iframe).
    last : DartSnapshot or None
    """

    def __init__(self, scenario: str = "push", duration: float = 10.0,
                 gait: GaitParams | None = None, seed: int = 0, show_3d: bool = True,
                 fps: float = 25.0) -> None:
        super().__init__()
        if scenario not in ("push", "ramps"):
            raise ValueError(f"scenario must be 'push' or 'ramps', got {scenario!r}")
        self.scenario = scenario
        self.gait = gait or preset("nao_dart")
        self.seed = int(seed)
        self.show_3d = bool(show_3d)
        self.fps = float(fps)
        self.axis = 1 if scenario == "push" else 0
        self.duration = slider("duration [s]", float(duration), 1.0, 12.0, 0.5, ".1f", False)
        self.run_button = widgets.Button(description="Run nominal + robust in DART",
                                         button_style="success", icon="play",
                                         layout=widgets.Layout(width="300px"))
        self.run_button.on_click(lambda _b: self.run())
        self.progress = widgets.IntProgress(value=0, min=0, max=200, description="DART",
                                            style={"description_width": "50px"})
        self.log = widgets.Output(layout=widgets.Layout(max_height="80px", overflow="auto"))
        self.view3d = widgets.HTML(value="<i>3D view appears after a run</i>",
                                   layout=widgets.Layout(width="100%"))
        self.last: DartSnapshot | None = None
        self._build()
        self.status.value = html_status([("DART", "press the button to run", None)])
        self.widget = widgets.VBox([
            widgets.HBox([self.duration, self.run_button, self.progress]),
            self.log, self.view3d,
            self.pane.widget, self.status,
        ])

    def _build(self) -> None:
        fig, axes = new_figure((13, 4.6), 1, 2)
        self.fig, self.axes = fig, axes
        a, b = axes[0]
        name = "xy"[self.axis]
        what = "lateral push (Fig. 3)" if self.scenario == "push" else "unknown ramps (Fig. 4)"
        a.set_title(f"(a) {what}: CoM and ZMP ({name})")
        self.lines: dict[str, dict[str, Any]] = {}
        self.a_lo, = a.plot([], [], color=COLOURS["bounds"], lw=1.2, label="ZMP bounds (5)")
        self.a_hi, = a.plot([], [], color=COLOURS["bounds"], lw=1.2)
        for kind, ls in (("nominal", "--"), ("robust", "-")):
            self.lines[kind] = {
                "com": a.plot([], [], color=COLOURS["com"], ls=ls, lw=2, label=f"CoM {kind}")[0],
                "zmp": a.plot([], [], color=COLOURS["zmp"], ls=ls, lw=1.3,
                              label=f"ZMP {kind}")[0],
                "w": b.plot([], [], color=COLOURS["w"], ls=ls, lw=1.5,
                            label=f"w {kind}" if kind == "robust" else None)[0],
                "w_hat": b.plot([], [], color=COLOURS["w_hat"], ls=ls, lw=1.5,
                                label=f"$w_m$ {kind}")[0],
            }
        self.a_fall = a.axvline(-1.0, color="k", lw=2, ls=":", label="nominal falls")
        a.set_xlabel("t [s]")
        a.set_ylabel(f"{name} [m]")
        a.legend(loc="upper left", fontsize=9, ncol=2)
        b.set_title("(b) disturbance w and the controller's $w_m$")
        b.set_xlabel("t [s]")
        b.set_ylabel("w [m/s$^2$]")
        b.legend(loc="upper left", fontsize=9)
        fig.tight_layout()
        animated = [self.a_lo, self.a_hi, self.a_fall]
        for d in self.lines.values():
            animated.extend(d.values())
        self.pane = FigurePane(fig, animated)

    def run(self) -> DartSnapshot:
        """Run both controllers (what the button does), then redraw and rebuild the 3D view."""
        return self._run_from_button(self.run_button)

    def compute(self) -> None:
        from ..dart.simulate_dart import run_dart_scenario
        from ..viz.dart_recording import DartRecorder

        results: dict[str, SimulationResult] = {}
        summaries: dict[str, dict[str, Any]] = {}
        walls: dict[str, float] = {}
        self.progress.value = 0
        every = max(int(round(1.0 / (self.fps * self.gait.control_dt))), 1)
        for i, kind in enumerate(("nominal", "robust")):
            recorder = DartRecorder(every=every, rgba=ROBOT_RGBA[kind], name=kind) \
                if self.show_3d else None

            def moved(k: int, n: int, base: int = 100 * i) -> None:
                self.progress.value = base + int(100 * k / max(n, 1))

            res = run_dart_scenario(self.scenario, kind, gait=self.gait,
                                    duration=float(self.duration.value), seed=self.seed,
                                    progress_callback=moved, callback=recorder)
            if recorder is not None:
                res.extra["recording"] = recorder.finish(label=res.label)
            results[kind] = res
            s = res.summary()
            s.update(fell=bool(res.extra.get("fell")), fall_time=res.extra.get("fall_time"))
            summaries[kind] = s
            walls[kind] = res.wall_s
        self.progress.value = 200
        page = 0
        if self.show_3d:
            from ..viz.recording import recorded_scene

            runs = []
            for k in ("nominal", "robust"):
                rec = results[k].extra["recording"]
                rec.name = k
                runs.append(rec)
            scene = recorded_scene(runs)
            html = scene.embed_html(height=440)
            self.view3d.value = html
            page = len(html)
        self.last = DartSnapshot(results=results, summaries=summaries, page_bytes=page,
                                 wall_s=walls)

    def draw(self) -> None:
        s = self.last
        assert s is not None
        j = self.axis
        rob = s.results["robust"]
        self.a_lo.set_data(rob.t, rob.zmp_lower[:, j])
        self.a_hi.set_data(rob.t, rob.zmp_upper[:, j])
        t_end = 0.0
        vals = [rob.zmp_lower[:, j], rob.zmp_upper[:, j]]
        wvals = []
        for kind, res in s.results.items():
            ln = self.lines[kind]
            ln["com"].set_data(res.t, res.com[:, j])
            ln["zmp"].set_data(res.t, res.zmp[:, j])
            ln["w"].set_data(res.t, res.w[:, j])
            ln["w_hat"].set_data(res.t, res.w_m[:, j])
            t_end = max(t_end, float(res.t[-1]) if res.t.size else 0.0)
            vals.append(res.com[:, j])
            wvals += [res.w[:, j], res.w_m[:, j]]
        ft = s.summaries["nominal"].get("fall_time")
        self.a_fall.set_xdata([ft if ft is not None else -1.0] * 2)
        a, b = self.axes[0]
        xlim = (0.0, max(round(t_end + 0.5), 1.0))
        lo = float(np.nanmin(np.concatenate(vals)))
        hi = float(np.nanmax(np.concatenate(vals)))
        pad = 0.3 * (hi - lo) + 0.01
        set_limits(self.pane, a, xlim=xlim, ylim=(round(lo - pad, 2), round(hi + pad, 2)))
        w = np.concatenate(wvals)
        wl, wh = float(np.nanmin(w)), float(np.nanmax(w))
        set_limits(self.pane, b, xlim=xlim,
                   ylim=(round(min(wl, -0.1) - 0.1, 1), round(max(wh, 0.1) + 0.1, 1)))
        items = []
        for kind in ("nominal", "robust"):
            sm = s.summaries[kind]
            fell = sm["fell"]
            items.append((f"{kind}: fell", f"{fell} (t = {sm['fall_time']:.2f} s)" if fell
                          else "no", not fell))
            items.append((f"{kind}: infeasible QPs", str(sm["infeasible_steps"]), None))
            items.append((f"{kind}: steps completed", str(sm["steps_completed"]), None))
            items.append((f"{kind}: wall time", f"{s.wall_s[kind]:.1f} s", None))
        if self.show_3d:
            items.append(("3D page", f"{s.page_bytes / 1e6:.1f} MB", None))
        self.status.value = html_status(items)


def dart_available() -> tuple[bool, str]:
    """Whether the DART plant can be imported here, and why not."""
    try:
        import dartpy  # noqa: F401

        from ..dart import simulate_dart  # noqa: F401
    except Exception as exc:  # noqa: BLE001 - any import failure means "not here"
        return False, f"{type(exc).__name__}: {exc}"
    return True, "ok"

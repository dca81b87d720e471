"""Notebooks 07-08 dashboard: the NAO in DART under the sliders, nominal vs robust IS-MPC.

The sliders are the paper's: Δmax (range of the disturbance class, (11)), r (slope of the
restriction (19)), the kind of restriction R(t), and for the push the push's acceleration
w_m (the mid-range of Sim. 1, (9)). Moving one

1. updates the status of Props. 1-2 for the chosen values at once (Eqs. (22), (23), (20),
   or the sufficient condition (24) for another R(t)): a few microseconds of arithmetic,
   sent before anything else;
2. on release, re-runs DART: the robust run (Δmax, r and R(t) change only the robust
   controller; the nominal run is cached and re-run only when w_m or the duration change),
   with a progress bar that moves with the simulated ticks;
3. when the run ends, the CoM / ZMP plots and the recorded MeshCat page of both robots are
   replaced together.

In a kernel, the re-run is an asyncio task that yields to the kernel every 25 ticks, so a
newer slider value cancels a run in progress (only the latest value is simulated) and the
progress bar and status keep arriving. Outside a kernel (scripts, tests) it runs at once.

The MeshCat page replays both runs side by side (a self-contained page: it works on
JupyterHub and Binder without port forwarding), recorded inside the DART loop by a per-tick
callback (:class:`~ismpc_edu.viz.dart_recording.DartRecorder`). The simulations are
:class:`ismpc_edu.dart.closed_loop.DartClosedLoop` (the same IS-MPC controller object as
the LIP loop).
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import ipywidgets as widgets
import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import restriction_margin, restriction_slope_bounds
from ismpc_edu.core.params import RESTRICTION_KINDS, GaitParams, RobustParams, preset
from ismpc_edu.sim.plots import COLOURS
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.widgets.dashboard import (
    Dashboard,
    FigurePane,
    html_status,
    new_figure,
    set_limits,
    slider,
)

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
        Their :meth:`~ismpc_edu.sim.result.SimulationResult.summary` plus ``fell`` and
        ``fall_time``.
    page_bytes : int
        Size of the recorded MeshCat page.
    wall_s : dict
        Wall time of each DART run (s); a cached nominal run keeps its time.
    rerun : tuple of str
        The runs simulated for this snapshot (the others came from the cache).
    params : dict
        The slider values the snapshot was computed with.
    """

    results: dict[str, SimulationResult]
    summaries: dict[str, dict[str, Any]]
    page_bytes: int = 0
    wall_s: dict[str, float] = field(default_factory=dict)
    rerun: tuple[str, ...] = ()
    params: dict[str, Any] = field(default_factory=dict)
    update_s: float = 0.0


def running_loop(background: bool | None = None) -> asyncio.AbstractEventLoop | None:
    """The event loop to run DART in the background on, else None (run at once).

    ``background=None``: the running loop when this is a Jupyter kernel (which handles
    widget messages on that loop), else None. Another running loop in the same thread is
    not a kernel's (e.g. playwright's sync API keeps one running), so it is not used.
    ``True``: the running loop whatever it is (tests driving ``asyncio.run``); ``False``:
    None.
    """
    if background is False:
        return None
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return None
    if background:
        return loop
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython comes with ipywidgets
        return None
    shell = get_ipython()
    return loop if shell is not None and getattr(shell, "kernel", None) is not None else None


class DartComparison(Dashboard):
    """Nominal vs robust IS-MPC on the DART NAO for one of the paper's scenarios, driven by
    the sliders Δmax, r, R(t) (and w_m for the push).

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
    rerun_on_change : bool
        Initial value of the "re-run DART on release" box.

    Attributes
    ----------
    delta_max, r, w_m : FloatSlider
        Δmax (m/s²), r (m/s), and (push only, else None) the push's w_m (m/s²).
    kind : Dropdown
        The restriction R(t).
    bounds : HTML
        Props. 1-2 for the chosen values (updated at once on every change).
    auto : Checkbox
        Re-run DART when a slider is released.
    duration : FloatSlider
    run_button : Button
    progress : IntProgress
    view3d : HTML
        The recorded side-by-side page (an iframe).
    last : DartSnapshot or None
    """

    def __init__(self, scenario: str = "push", duration: float = 10.0,
                 gait: GaitParams | None = None, seed: int = 0, show_3d: bool = True,
                 fps: float = 25.0, rerun_on_change: bool = True) -> None:
        super().__init__()
        from ismpc_edu.core.footsteps import FootstepPlan
        from ismpc_edu.sim.scenarios import make_scenario

        if scenario not in ("push", "ramps"):
            raise ParameterError(f"scenario must be 'push' or 'ramps', got {scenario!r}")
        self.scenario = scenario
        self.gait = gait or preset("nao_dart")
        self.seed = int(seed)
        self.show_3d = bool(show_3d)
        self.fps = float(fps)
        self.axis = 1 if scenario == "push" else 0
        base = make_scenario(scenario, self.gait, seed=self.seed, duration=float(duration))
        self.base_robust: RobustParams = base.robust
        self.proposition = base.robust.proposition
        self.v_max = float(FootstepPlan.generate(self.gait).max_centre_speed().max())
        b0 = restriction_slope_bounds(self.gait, base.robust.delta_max, self.proposition,
                                      self.v_max)
        self.duration = slider("duration [s]", float(duration), 1.0, 12.0, 0.5, ".1f", False)
        self.delta_max = slider("Δmax [m/s²]", base.robust.delta_max, 0.0, 0.5, 0.01, ".2f",
                                False)
        self.r = slider("r [m/s]", round(b0.r_min, 3), 0.0, 0.12, 0.001, ".3f", False)
        self.kind = widgets.Dropdown(options=list(RESTRICTION_KINDS[1:]) + ["none"],
                                     value="linear", description="R(t)",
                                     style={"description_width": "150px"},
                                     layout=widgets.Layout(width="300px"))
        # Delta^max enters the QP only through r (R(t) = r t): with r fixed a new
        # Delta^max changes the bounds shown, not the run; ticked, r follows Delta^max
        # (r_min of the scenario's proposition) and its slider is disabled
        self.r_auto = widgets.Checkbox(value=False, indent=False,
                                       description="r = r_min(Δmax) (Prop. "
                                                   f"{base.robust.proposition})")
        self.r_auto.observe(self._on_r_auto, names="value")
        self.delta_max.observe(self._follow_delta_max, names="value")
        # the true push w (the paper's w); the controller's w_m is the observer's ŵ
        self.w_m: widgets.FloatSlider | None = None
        if scenario == "push":
            self.w_m = slider("w (push) [m/s²]", 0.71, 0.0, 1.5, 0.01, ".2f", False)
        self.auto = widgets.Checkbox(value=bool(rerun_on_change),
                                     description="re-run DART on release", indent=False)
        self.run_button = widgets.Button(description="Run nominal + robust in DART",
                                         button_style="success", icon="play",
                                         layout=widgets.Layout(width="300px"))
        self.run_button.on_click(lambda _b: self.request_run())
        self.progress = widgets.IntProgress(value=0, min=0, max=200, description="DART",
                                            style={"description_width": "50px"})
        self.state = widgets.HTML(value="<b>DART</b>: press the button or move a slider")
        self.bounds = widgets.HTML(layout=widgets.Layout(flex="1 1 300px", min_width="0"))
        self.log = widgets.Output(layout=widgets.Layout(max_height="80px", overflow="auto"))
        self.view3d = widgets.HTML(value="<i>3D view appears after a run</i>",
                                   layout=widgets.Layout(width="100%"))
        self.last: DartSnapshot | None = None
        self._cache: dict[tuple, tuple[SimulationResult, Any]] = {}
        self._generation = 0
        self._task: asyncio.Task | None = None
        #: run DART in the background (None: when in a Jupyter kernel; see running_loop)
        self.background: bool | None = None
        self.runs_started = 0
        self.runs_superseded = 0
        self._build()
        self.status.value = html_status([("DART", "no run yet", None)])
        self.show_bounds()
        controls = [self.delta_max, self.r, self.r_auto, self.kind] + (
            [self.w_m] if self.w_m else [])
        for c in (self.delta_max, self.r, self.kind, *([self.w_m] if self.w_m else []),
                  self.duration):
            c.observe(self._on_param, names="value")
        wrap = widgets.Layout(flex_flow="row wrap", width="100%")
        self.widget = widgets.VBox([
            widgets.HBox([widgets.VBox(controls + [self.duration]), self.bounds],
                         layout=wrap),
            widgets.HBox([self.auto, self.run_button, self.progress, self.state],
                         layout=wrap),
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
        for ax in (a, b):  # before the first run: the time axis of the run to come
            ax.set_xlim(0.0, float(self.duration.value))
        fig.tight_layout()
        animated = [self.a_lo, self.a_hi, self.a_fall]
        for d in self.lines.values():
            animated.extend(d.values())
        self.pane = FigurePane(fig, animated)

    # ------------------------------------------------------------------ parameters
    def params(self) -> dict[str, Any]:
        """The slider values: ``delta_max``, ``r``, ``kind``, ``w_m`` (push), ``duration``."""
        out: dict[str, Any] = {"delta_max": float(self.delta_max.value),
                               "r": float(self.r.value), "kind": str(self.kind.value),
                               "duration": float(self.duration.value)}
        if self.w_m is not None:
            out["w_m"] = float(self.w_m.value)
        return out

    def robust_params(self) -> RobustParams:
        """The robust controller's parameters for the slider values."""
        p = self.params()
        return RobustParams(delta_max=p["delta_max"], restriction=p["kind"],
                            r=p["r"] if p["kind"] in ("linear", "saturated") else None,
                            proposition=self.proposition,
                            saturation=self.base_robust.saturation,
                            time_constant=self.base_robust.time_constant)

    def bound_items(self) -> list[tuple[str, str, bool | None]]:
        """Props. 1-2 for the slider values: ``(label, value, ok)`` lines."""
        from ismpc_edu.core.restriction import make_restriction

        g, p = self.gait, self.params()
        dm, r, kind = p["delta_max"], p["r"], p["kind"]
        b1 = restriction_slope_bounds(g, dm, 1, self.v_max)
        b2 = restriction_slope_bounds(g, dm, 2, self.v_max)
        mine = b1 if self.proposition == 1 else b2
        items: list[tuple[str, str, bool | None]] = [
            ("scenario's proposition", f"Prop. {self.proposition} (Eq. "
                                       f"{21 + self.proposition})", None)]
        if kind == "linear":
            for b, eq in ((b1, 22), (b2, 23)):
                ok = b.r_min <= r * (1 + 1e-9)
                items.append((f"Prop. {b.proposition}: r ≥ r_min (Eq. {eq})",
                              f"{b.r_min:.4f} m/s {'✓' if ok else '✗'}", ok))
            ok20 = r <= b1.r_max * (1 + 1e-9)
            empty = (f"box empty after d/(2r) = {g.zmp_box / (2 * r):.2f} s < T_c"
                     if not ok20 and r > 0 else "")
            items.append(("r ≤ r_max = d/(2 T_c) (Eq. 20)",
                          f"{b1.r_max:.4f} m/s {'✓' if ok20 else '✗ ' + empty}", ok20))
            guaranteed = bool(mine.r_min <= r * (1 + 1e-9) and ok20)
        else:
            res = make_restriction(kind, r=r, saturation=self.base_robust.saturation,
                                   time_constant=self.base_robust.time_constant,
                                   zmp_box=g.zmp_box)
            m = restriction_margin(g, res, dm, self.proposition, self.v_max)
            items.append((f"β ≥ γ_max + μ_max (Eq. 24) for R(t) = {kind}",
                          f"{m.beta:.2e} vs {m.gamma_max + m.mu_max:.2e} m "
                          f"{'✓' if m.satisfied else '✗'}", m.satisfied))
            items.append(("R(t) ≤ d/2 on [0, T_c] (Eq. 17)",
                          "✓" if m.respects_17 else "✗", m.respects_17))
            guaranteed = bool(m.satisfied and m.respects_17)
        items.append((f"Δmax tolerable (Prop. {self.proposition})",
                      f"{mine.delta_max_tolerable:.3f} m/s²", dm <= mine.delta_max_tolerable))
        items.append(("recursive feasibility guaranteed", "yes" if guaranteed else "no",
                      guaranteed))
        if kind in ("linear", "saturated"):
            items.append(("Δmax in the run", "through r only: r follows Δmax (r_min)"
                          if self.r_auto.value else "none: r is fixed, so a new Δmax "
                          "changes the bounds above, not the run (tick r = r_min(Δmax))",
                          None))
        return items

    def r_from_delta_max(self) -> float:
        """r_min of the scenario's proposition for the Delta^max slider, on the r slider's
        step and range (what ``r_auto`` sets)."""
        b = restriction_slope_bounds(self.gait, float(self.delta_max.value), self.proposition,
                                     self.v_max)
        r = round(b.r_min / self.r.step) * self.r.step
        return float(min(max(r, self.r.min), self.r.max))

    def _on_r_auto(self, _change: Any = None) -> None:
        self.r.disabled = bool(self.r_auto.value)
        if self.r_auto.value:
            self.r.value = self.r_from_delta_max()
        self.show_bounds()

    def _follow_delta_max(self, _change: Any = None) -> None:
        if self.r_auto.value:
            self.r.value = self.r_from_delta_max()

    def show_bounds(self) -> None:
        """Refresh the Props. 1-2 status (immediate feedback on every slider change)."""
        self.bounds.value = html_status(self.bound_items())

    # ------------------------------------------------------------------ running
    def _on_param(self, _change: Any = None) -> None:
        self.show_bounds()
        if self.auto.value:
            self.request_run()
        else:
            self.state.value = "<b>DART</b>: values changed, press the button to re-run"

    def request_run(self) -> None:
        """Re-run DART for the current values: an asyncio task in a kernel (a newer request
        supersedes a run in progress), at once elsewhere."""
        self._generation += 1
        self.state.value = "<b>DART</b>: running…"
        loop = running_loop(self.background)
        if loop is None:
            self.update()
            return
        if self._task is None or self._task.done():
            self._task = loop.create_task(self._run_async())

    async def _run_async(self) -> None:
        """The re-run as a kernel task; an error is shown in the dashboard (a task's
        exception would otherwise only reach the kernel's log)."""
        try:
            await self._rerun_latest()
        except Exception as exc:  # noqa: BLE001 - shown to the student, not swallowed
            import html as _html

            self.state.value = (f"<b>DART</b>: <span style='color:#cf222e'>failed: "
                                f"{_html.escape(type(exc).__name__)}: "
                                f"{_html.escape(str(exc))}</span>")

    async def _rerun_latest(self) -> None:
        while True:
            gen = self._generation
            t0 = time.perf_counter()
            steps = self._runs()
            superseded = False
            for _ in steps:
                await asyncio.sleep(0.001)
                if gen != self._generation:
                    superseded = True
                    break
            if superseded:
                self.runs_superseded += 1
                continue
            self.draw()
            self.pane.redraw()
            self.n_updates += 1
            self._done(t0)
            if gen == self._generation:
                return

    def _done(self, t0: float) -> None:
        elapsed = time.perf_counter() - t0
        if self.last is not None:
            self.last.update_s = elapsed
        self.state.value = f"<b>DART</b>: done in {elapsed:.1f} s"

    def run(self) -> DartSnapshot:
        """Run both controllers now (what the button does outside a kernel), then redraw and
        rebuild the 3D view."""
        self._generation += 1
        return self._run_from_button(self.run_button)

    def update(self) -> None:
        t0 = time.perf_counter()
        super().update()
        self._done(t0)

    def compute(self) -> None:
        for _ in self._runs():
            pass

    def _simulate(self, kind: str, p: dict[str, Any], base: int) -> Iterator[None]:
        """One DART run as a generator (yields every 25 ticks); stores it in the cache."""
        from ismpc_edu.dart.closed_loop import DartClosedLoop
        from ismpc_edu.sim.scenarios import ScenarioOptions
        from ismpc_edu.viz.dart_recording import DartRecorder

        every = max(int(round(1.0 / (self.fps * self.gait.control_dt))), 1)
        opts = ScenarioOptions(push_acceleration=p["w_m"]) if "w_m" in p else None
        loop = DartClosedLoop(self.scenario, kind, gait=self.gait,
                              robust=self.robust_params() if kind == "robust" else None,
                              duration=p["duration"], seed=self.seed, scenario_options=opts)
        recorder = DartRecorder(every=every, rgba=ROBOT_RGBA[kind], name=kind) \
            if self.show_3d else None
        self.runs_started += 1
        while not loop.done:
            tick = loop.step()
            if recorder is not None:
                recorder(loop, tick)
            if tick.k % 25 == 0:
                self.progress.value = base + int(100 * tick.k / max(loop.n_ticks, 1))
                yield
        res = loop.result()
        rec = recorder.finish(label=res.label) if recorder is not None else None
        if rec is not None:
            rec.name = kind
        self._cache[self._key(kind, p)] = (res, rec)
        self.progress.value = base + 100

    def _key(self, kind: str, p: dict[str, Any]) -> tuple:
        common = (p["duration"], p.get("w_m"), self.seed, self.show_3d)
        if kind == "nominal":
            return ("nominal", *common)
        # with r given (linear, saturated) Delta^max does not enter the QP: the same run
        dm = None if p["kind"] in ("linear", "saturated") else p["delta_max"]
        return ("robust", *common, dm, p["r"], p["kind"])

    def _runs(self) -> Iterator[None]:
        """Both runs (cached ones are not re-simulated), then the snapshot and 3D page."""
        p = self.params()
        self.progress.value = 0
        rerun = []
        for i, kind in enumerate(("nominal", "robust")):
            if self._key(kind, p) not in self._cache:
                rerun.append(kind)
                yield from self._simulate(kind, p, 100 * i)
            self.progress.value = 100 * (i + 1)
        # keep the cache small: only the entries of the current values
        keys = {self._key(k, p) for k in ("nominal", "robust")}
        for k in list(self._cache):
            if k not in keys:
                del self._cache[k]
        results = {k: self._cache[self._key(k, p)][0] for k in ("nominal", "robust")}
        summaries: dict[str, dict[str, Any]] = {}
        for kind, res in results.items():
            sm = res.summary()
            sm.update(fell=bool(res.extra.get("fell")), fall_time=res.extra.get("fall_time"))
            summaries[kind] = sm
        page = 0
        if self.show_3d:
            from ismpc_edu.viz.recording import recorded_scene

            runs = [self._cache[self._key(k, p)][1] for k in ("nominal", "robust")]
            # played once (not looped): the page goes idle when the replay ends and
            # leaves the sliders the browser's time; MeshCat's play / reset / time
            # controls replay it
            html = recorded_scene(runs, loop=False).embed_html(height=440)
            self.view3d.value = html
            page = len(html)
        self.last = DartSnapshot(results=results, summaries=summaries, page_bytes=page,
                                 wall_s={k: r.wall_s for k, r in results.items()},
                                 rerun=tuple(rerun), params=p)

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
            how = "simulated now" if kind in s.rerun else "cached"
            items.append((f"{kind}: DART wall time", f"{s.wall_s[kind]:.1f} s ({how})", None))
        p = s.params
        shown = f"Δmax = {p['delta_max']:.2f} m/s², r = {p['r']:.3f} m/s, R(t) = {p['kind']}"
        if "w_m" in p:
            shown += f", w_m = {p['w_m']:.2f} m/s²"
        items.insert(0, ("run for", shown, None))
        if self.show_3d:
            items.append(("3D page", f"{s.page_bytes / 1e6:.1f} MB", None))
        self.status.value = html_status(items)


def dart_available() -> tuple[bool, str]:
    """Whether the DART plant can be imported here, and why not."""
    try:
        import dartpy  # noqa: F401

        from ismpc_edu.dart import simulate_dart  # noqa: F401
    except Exception as exc:  # noqa: BLE001 - any import failure means "not here"
        return False, f"{type(exc).__name__}: {exc}"
    return True, "ok"

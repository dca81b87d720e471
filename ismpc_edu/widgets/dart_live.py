"""Push the NAO yourself: the DART closed loop walking live in MeshCat, with push buttons.

The robots walk the ``nao_dart`` footstep plan on flat ground; no push is scripted. The
student presses *push left / right / forward* (force in N and duration in s from the
sliders): the force is applied to the CoM in DART (:meth:`DartClosedLoop.apply_push`), the
controller is never told, the observer estimates it (w_hat) and, for robust IS-MPC, it
becomes w_m of the robust stability constraint (15) and the restricted ZMP constraint (18)
keeps room for it. Nominal IS-MPC ((7), (5)) feels only what its state shows.

What runs where
---------------
* :class:`ismpc_edu.dart.closed_loop.DartClosedLoop` (one per robot: nominal, robust or
  both side by side), stepped one 100 Hz control tick at a time;
* a :class:`~ismpc_edu.viz.meshcat_scene.MeshcatScene` with ``backend="widget"``: MeshCat's
  own viewer inside an anywidget, fed over the kernel connection (no port, works on
  JupyterHub / Binder / Voilà);
* CoM, ZMP and w_hat plots against ``t - now`` (the last :data:`WINDOW_S` seconds), so the
  axes stay put and each redraw only blits the lines;
* the walk is an asyncio task of the kernel: between ticks it yields, so button presses
  are handled while the robots walk, and it is paced to ``speed`` times real time (never
  faster). When the kernel stops, the task stops with it; nothing else (no thread, no
  server process) is left behind. :meth:`DartLive.stop` ends it from code.

A fall (torso tilt > 40 deg or CoM below 0.17 m, :mod:`ismpc_edu.dart.walker`) is an event:
it is listed with its time and reason, marked on the plots, and that robot stops.
"""

from __future__ import annotations

import asyncio
import html
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import ipywidgets as widgets
import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.sim.plots import COLOURS
from ismpc_edu.widgets.dart_dashboard import ROBOT_RGBA, running_loop
from ismpc_edu.widgets.dashboard import FigurePane, html_status, new_figure, set_limits, slider

#: Seconds of history shown by the scrolling plots.
WINDOW_S = 5.0
#: Push directions of the buttons (unit vectors in the world frame: x forward, y left).
DIRECTIONS = {"left": (0.0, 1.0, 0.0), "right": (0.0, -1.0, 0.0), "forward": (1.0, 0.0, 0.0)}
#: Lateral distance between the two robots in the side-by-side view (m).
SEPARATION = 0.35
MODES = ("nominal", "robust", "both")


@dataclass
class LiveEvent:
    """A push or a fall, at simulated time ``t`` (s)."""

    t: float
    robot: str
    kind: str
    text: str


@dataclass
class LiveStats:
    """What the walk did so far.

    Attributes
    ----------
    ticks : int
        Control ticks simulated (per robot).
    sim_s, wall_s : float
        Simulated and wall time since the walk (re)started or the speed changed.
    realtime_factor : float
        ``sim_s / wall_s`` (1.0: real time; at most the ``speed`` asked for).
    frames : int
        3D frames sent; ``plot_frames``: plot redraws.
    """

    ticks: int = 0
    sim_s: float = 0.0
    wall_s: float = 0.0
    frames: int = 0
    plot_frames: int = 0
    events: list[LiveEvent] = field(default_factory=list)

    @property
    def realtime_factor(self) -> float:
        return self.sim_s / self.wall_s if self.wall_s > 0 else 0.0


class DartLive:
    """The DART NAO walking live in the MeshCat widget; the student pushes it.

    Parameters
    ----------
    mode : {"nominal", "robust", "both"}
        Which controller(s) walk; ``both`` puts them side by side (nominal on the left).
    gait : GaitParams
        Default: the ``nao_dart`` preset.
    robust : RobustParams
        Robust IS-MPC's parameters; default: those of the push scenario (Sim. 1:
        Δmax = 0.08 m/s², linear R(t) with r from Eq. (22)). The mid-range w_m is the
        observer's estimate.
    duration : float
        Length of the walk (s); the footstep plan ends about then.
    speed : float
        Pace as a fraction of real time (0.1-1).
    scene_every, plot_every : int
        Send a 3D frame every ``scene_every`` ticks (20 per second by default), redraw the
        plots every ``plot_every`` ticks (6.7 per second). Measured unpaced with both
        robots (``walk_for``): DART is about 40 % of the time, packing the MeshCat
        commands and encoding the plot images the rest.
    height : int
        Height of the 3D view (px).

    Attributes
    ----------
    loops : dict
        ``{"nominal"/"robust": DartClosedLoop}`` of the current walk.
    scene : MeshcatScene
    history : dict
        Per robot, deques of ``(t, com_y, zmp_y, w_hat_y)``.
    stats : LiveStats
    widget : ipywidgets.VBox
    """

    def __init__(self, mode: str = "both", gait: GaitParams | None = None,
                 robust: RobustParams | None = None, duration: float = 12.0,
                 speed: float = 1.0, scene_every: int = 5, plot_every: int = 15,
                 height: int = 280) -> None:
        from ismpc_edu.viz.meshcat_scene import MeshcatScene

        if mode not in MODES:
            raise ParameterError(f"mode must be one of {MODES}, got {mode!r}")
        if not 0.5 <= duration <= 60.0:
            raise ParameterError(f"duration must be in [0.5, 60] s, got {duration!r}")
        self.gait = gait or preset("nao_dart")
        self.robust = robust or RobustParams(delta_max=0.08, restriction="linear",
                                             proposition=1)
        self.walk_duration = float(duration)
        self.scene_every = max(int(scene_every), 1)
        self.plot_every = max(int(plot_every), 1)
        self.scene = MeshcatScene(backend="widget", height=height)
        # the 3D view takes the width the status column leaves (JupyterLab at 1280 x 720
        # with the file browser open: about 540 px); view, buttons and plots fit one
        # 720 px screen (tests/test_browser_lab_layout.py)
        self.scene.widget.layout = widgets.Layout(flex="1 1 400px", min_width="0")
        # two rows of controls that fit 848 px (JupyterLab's output area at 1280 px with
        # the file browser open): the 3D view and the plots below them on one screen
        self.mode = widgets.ToggleButtons(options=list(MODES), value=mode,
                                          description="IS-MPC",
                                          style={"description_width": "50px",
                                                 "button_width": "76px"})
        self.force = slider("push force [N]", 8.0, 0.0, 40.0, 0.5, ".1f", True, "236px")
        self.push_duration = slider("push duration [s]", 0.3, 0.05, 2.0, 0.05, ".2f", True,
                                     "236px")
        self.speed = slider("speed [× real time]", float(speed), 0.1, 1.0, 0.05, ".2f", True,
                            "250px")
        for sl in (self.force, self.push_duration):
            sl.style.description_width = "92px"
        small = widgets.Layout(width="80px")
        self.start_button = widgets.Button(description="walk", icon="play",
                                           button_style="success", layout=small)
        self.stop_button = widgets.Button(description="stop", icon="stop", layout=small)
        self.push_buttons = {
            d: widgets.Button(description=f"push {d}", button_style="warning",
                              icon={"left": "arrow-left", "right": "arrow-right",
                                    "forward": "arrow-up"}[d],
                              layout=widgets.Layout(width="110px"))
            for d in DIRECTIONS}
        self.start_button.on_click(lambda _b: self.start())
        self.stop_button.on_click(lambda _b: self.stop())
        for d, b in self.push_buttons.items():
            b.on_click(lambda _b, d=d: self.push(d))
        self.speed.observe(lambda _c: self._reset_pace(), names="value")
        self.mode.observe(lambda _c: self._on_mode(), names="value")
        self.status = widgets.HTML()
        self.events_html = widgets.HTML(layout=widgets.Layout(max_height="140px",
                                                              overflow="auto"))
        self.loops: dict[str, Any] = {}
        self.history: dict[str, deque] = {}
        self.stats = LiveStats()
        self._task: asyncio.Task | None = None
        #: walk on the running loop (None: only in a Jupyter kernel; see running_loop)
        self.background: bool | None = None
        self._running = False
        self._fall_marked: dict[str, float] = {}
        self._build_figure()
        self.reset()
        wrap = widgets.Layout(flex_flow="row wrap", width="100%")
        self.widget = widgets.VBox([
            widgets.HBox([self.mode, self.start_button, self.stop_button, self.speed],
                         layout=wrap),
            widgets.HBox([*self.push_buttons.values(), self.force, self.push_duration],
                         layout=wrap),
            widgets.HBox([self.scene.widget,
                          widgets.VBox([self.status, self.events_html],
                                       layout=widgets.Layout(flex="0 1 290px",
                                                             min_width="0"))],
                         layout=wrap),
            self.pane.widget,
        ])

    # ------------------------------------------------------------------ building
    def _build_figure(self) -> None:
        fig, axes = new_figure((13, 3.2), 1, 2)
        self.fig, self.axes = fig, axes
        a, b = axes[0]
        a.set_title("(a) lateral CoM and ZMP (y), scrolling")
        b.set_title("(b) lateral w and the observer's $\\hat w$")
        self.lines: dict[str, dict[str, Any]] = {}
        for kind, ls in (("nominal", "--"), ("robust", "-")):
            self.lines[kind] = {
                "com": a.plot([], [], color=COLOURS["com"], ls=ls, lw=2, label=f"CoM {kind}")[0],
                "zmp": a.plot([], [], color=COLOURS["zmp"], ls=ls, lw=1.2,
                              label=f"ZMP {kind}")[0],
                "w": b.plot([], [], color=COLOURS["w"], ls=ls, lw=1.5, label=f"w {kind}")[0],
                "w_hat": b.plot([], [], color=COLOURS["w_hat"], ls=ls, lw=2,
                                label=f"$\\hat w$ {kind}")[0],
                "fall": a.axvline(-99.0, color="k", lw=2.5, ls=":"),
            }
        for ax in (a, b):
            ax.set_xlim(-WINDOW_S, 0.0)
            ax.set_xlabel("t − now [s]")
        a.set_ylim(-0.15, 0.15)
        a.set_ylabel("y [m]")
        b.set_ylim(-3.0, 3.0)
        b.set_ylabel("w [m/s$^2$]")
        a.legend(loc="upper left", fontsize=9, ncol=2)
        b.legend(loc="upper left", fontsize=9, ncol=2)
        fig.tight_layout()
        animated = [ln for d in self.lines.values() for ln in d.values()]
        self.pane = FigurePane(fig, animated)

    def kinds(self) -> tuple[str, ...]:
        """The controllers of the current mode."""
        return ("nominal", "robust") if self.mode.value == "both" else (self.mode.value,)

    def reset(self) -> None:
        """New robots at the start of the plan (the scene and plots are cleared)."""
        from ismpc_edu.dart.closed_loop import DartClosedLoop
        from ismpc_edu.dart.options import DartOptions
        from ismpc_edu.viz.dart_recording import footstep_rects

        opts = DartOptions(midrange_source="observer", record_joints=False)
        for name in list(self.scene.robots):
            self.scene.delete(self.scene.robots[name].path)
            del self.scene.robots[name]
        self.loops = {}
        self.history = {}
        kinds = self.kinds()
        for kind in kinds:
            loop = DartClosedLoop("none", kind, gait=self.gait,
                                  robust=self.robust if kind == "robust" else None,
                                  duration=self.walk_duration, options=opts,
                                  label=f"{kind} (live)")
            self.loops[kind] = loop
            self.history[kind] = deque(maxlen=int(WINDOW_S / self.gait.control_dt) + 1)
            y = SEPARATION / 2 * (1 if kind == "nominal" else -1) if len(kinds) == 2 else 0.0
            self.scene.add_robot(loop.walker.skel, kind, offset=(0.0, y, 0.0),
                                 rgba=ROBOT_RGBA[kind] if len(kinds) == 2 else None)
            self.scene.show_footsteps(footstep_rects(loop.plan, loop.gait, None), robot=kind)
        self._fall_marked = {}
        self.stats = LiveStats()
        self._camera(0.0)
        self.scene.flush()
        self._draw()
        self._show_status()

    def _camera(self, x: float) -> None:
        self.scene.frame_camera((x + 0.1, 0.0, 0.2), distance=1.1, azimuth_deg=-60.0,
                                elevation_deg=15.0)

    # ------------------------------------------------------------------ control
    def push(self, direction: str, force: float | None = None,
             duration: float | None = None) -> None:
        """Push every walking robot towards ``direction`` (``left``, ``right``,
        ``forward``) with ``force`` N for ``duration`` s (default: the sliders)."""
        if direction not in DIRECTIONS:
            raise ParameterError(f"direction must be one of {tuple(DIRECTIONS)}, "
                                 f"got {direction!r}")
        f = float(self.force.value if force is None else force)
        dt = float(self.push_duration.value if duration is None else duration)
        vec = f * np.asarray(DIRECTIONS[direction])
        for kind, loop in self.loops.items():
            if loop.done:
                continue
            loop.apply_push(vec, dt, point="com")
            self.stats.events.append(LiveEvent(loop.t, kind, "push",
                                               f"push {direction} {f:.1f} N for {dt:.2f} s"))
        self._show_events()

    def step(self) -> None:
        """One control tick of every walking robot, and the views when due."""
        for kind, loop in self.loops.items():
            if loop.done:
                continue
            tick = loop.step()
            self.history[kind].append((tick.t, float(tick.com[1]), float(tick.zmp[1]),
                                       float(tick.w[1]), float(tick.w_hat[1])))
            if tick.fell:
                fall = loop.result().other_events[-1]
                self.stats.events.append(LiveEvent(
                    tick.t, kind, "fall", f"FELL at t = {fall['t']:.2f} s ({fall['reason']})"))
                self._fall_marked[kind] = float(fall["t"])
                self._show_events()
                self._show_status()
            self._last_tick = tick
            if tick.k % self.scene_every == 0 or tick.fell:
                pushed = bool(np.any(tick.force != 0.0))
                self.scene.show_frame(loop.walker.skel, kind, com=np.asarray(tick.com)[:3],
                                      zmp=np.asarray(tick.zmp)[:3],
                                      push_point=np.asarray(tick.com)[:3],
                                      push_force=tick.force if pushed else np.zeros(3),
                                      trails=False)
        self.stats.ticks += 1
        if self.stats.ticks % self.scene_every == 0:
            self.stats.frames += 1
            self.scene.flush()
        if self.stats.ticks % 50 == 0:
            xs = [float(loop.walker.skel.getCOM()[0]) for loop in self.loops.values()]
            self._camera(float(np.mean(xs)))
        if self.stats.ticks % self.plot_every == 0:
            self._draw()
            self._show_status()

    @property
    def done(self) -> bool:
        """Every robot has finished its walk or fallen."""
        return all(loop.done for loop in self.loops.values())

    def walk_for(self, seconds: float) -> LiveStats:
        """Walk ``seconds`` of simulated time now, as fast as possible (scripts, tests);
        the same ticks and views as the live walk."""
        t0 = time.perf_counter()
        n = int(round(seconds / self.gait.control_dt))
        for _ in range(n):
            if self.done:
                break
            self.step()
        self.stats.sim_s += n * self.gait.control_dt
        self.stats.wall_s += time.perf_counter() - t0
        self._draw()
        self._show_status()
        return self.stats

    def start(self) -> None:
        """Start (or restart after the end or a fall) the live walk in the kernel's event
        loop; without a running loop (a script), use :meth:`walk_for`."""
        if self.done:
            self.reset()
        loop = running_loop(self.background)
        if loop is None:
            raise RuntimeError("not in a Jupyter kernel: start() walks live in the kernel's "
                               "event loop; use walk_for(seconds) in a script")
        if self._task is not None and not self._task.done():
            return
        self._running = True
        self._task = loop.create_task(self._walk())

    def stop(self) -> None:
        """Stop the live walk (the robots stay where they are; *walk* goes on)."""
        self._running = False
        if self._task is not None and not self._task.done():
            self._task.cancel()
        self._show_status()

    def _reset_pace(self) -> None:
        self._pace_wall = time.perf_counter()
        self._pace_sim = self.stats.ticks * self.gait.control_dt

    def _on_mode(self) -> None:
        self.stop()
        self.reset()

    async def _walk(self) -> None:
        dt = self.gait.control_dt
        self._reset_pace()
        self.stats.sim_s = self.stats.wall_s = 0.0
        wall0, sim0 = time.perf_counter(), self.stats.ticks
        try:
            while self._running and not self.done:
                self.step()
                sim = self.stats.ticks * dt
                ahead = (sim - self._pace_sim) / float(self.speed.value) - (
                    time.perf_counter() - self._pace_wall)
                if ahead > 0.0:
                    await asyncio.sleep(ahead)
                elif self.stats.ticks % 3 == 0:
                    await asyncio.sleep(0)
                self.stats.sim_s = (self.stats.ticks - sim0) * dt
                self.stats.wall_s = time.perf_counter() - wall0
        except Exception as exc:  # noqa: BLE001 - shown as an event, not lost in a log
            self.stats.events.append(LiveEvent(self.stats.ticks * dt, "walk", "error",
                                               f"stopped: {type(exc).__name__}: {exc}"))
            self._show_events()
        finally:
            self._running = False
            self.scene.flush()
            self._draw()
            self._show_status()

    # ------------------------------------------------------------------ views
    def _draw(self) -> None:
        now = max((loop.t for loop in self.loops.values()), default=0.0)
        wmax = 0.0
        for kind, ln in self.lines.items():
            h = self.history.get(kind)
            if not h:
                for key in ("com", "zmp", "w", "w_hat"):
                    ln[key].set_data([], [])
                ln["fall"].set_xdata([-99.0, -99.0])
                continue
            arr = np.asarray(h)
            t = arr[:, 0] - now
            ln["com"].set_data(t, arr[:, 1])
            ln["zmp"].set_data(t, arr[:, 2])
            ln["w"].set_data(t, arr[:, 3])
            ln["w_hat"].set_data(t, arr[:, 4])
            wmax = max(wmax, float(np.max(np.abs(arr[:, 3:5]))))
            tf = self._fall_marked.get(kind)
            ln["fall"].set_xdata([tf - now if tf is not None else -99.0] * 2)
        b = self.axes[0][1]
        lim = max(3.0, float(np.ceil(wmax * 1.2)))
        set_limits(self.pane, b, ylim=(-lim, lim))
        self.pane.redraw()
        self.stats.plot_frames += 1

    def lateral_com(self) -> dict[str, float]:
        """Latest lateral CoM (m) of each robot."""
        return {k: float(h[-1][1]) for k, h in self.history.items() if h}

    def _show_status(self) -> None:
        items: list[tuple[str, str, bool | None]] = []
        state = "walking" if self._running else ("finished" if self.done else "stopped")
        items.append(("walk", state, None))
        for kind, loop in self.loops.items():
            h = self.history.get(kind)
            now = f"t = {h[-1][0]:.2f} s, lateral CoM y = {h[-1][1] * 1e3:+.1f} mm" if h \
                else "t = 0.00 s"
            fell = loop.fell
            items.append((kind, now + (" · FELL" if fell else ""), not fell))
        if self.stats.wall_s > 0:
            items.append(("real-time factor", f"{self.stats.realtime_factor:.2f} "
                                              f"(asked {self.speed.value:.2f})", None))
        self.status.value = html_status(items)

    def _show_events(self) -> None:
        rows = []
        for e in reversed(self.stats.events[-30:]):
            colour = "#cf222e" if e.kind in ("fall", "error") else "#24292f"
            rows.append(f"<div style='color:{colour};font-size:15px'>t = {e.t:5.2f} s · "
                        f"<b>{html.escape(e.robot)}</b>: {html.escape(e.text)}</div>")
        self.events_html.value = "".join(rows)

    def _ipython_display_(self) -> None:  # pragma: no cover - needs a front end
        from IPython.display import display

        display(self.widget)

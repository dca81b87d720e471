"""A 3D view of a LIP closed loop in MeshCat: footsteps, CoM, ZMP, ZMP bounds, push.

The LIP has no body, so the view shows what the model has: the footstep plan (ZMP
constraint boxes), the CoM as a sphere at height ``z_c`` with its drop line, the ZMP, the
current ZMP bounds (5) and the restricted box at the end of the first prediction interval
(18), the path of the CoM, and the disturbance as an arrow (scaled by the robot mass).
It uses :class:`ismpc_edu.viz.meshcat_scene.MeshcatScene`: ``backend="widget"`` for the
live view over the kernel connection, ``"memory"`` for tests and static pages.

One update (:meth:`LipScene.show`, with :meth:`LipScene.set_path` inside the same
:meth:`LipScene.batch`) leaves the kernel as one message holding only what changed: every
overlay is an object created once and moved by its transform (the leg too), and a command
the scene already holds unchanged (the camera's angles, a bound box that did not move) is
not sent again. Measured in chromium (``ismpc-edu bench --browser``): the kernel's
main-thread work after the figure's frame delays the 3D message (ipykernel's IOPub thread
waits for the GIL), so the less the kernel does per update, the sooner it arrives.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import numpy as np

from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.viz import meshcat_overlays as ov
from ismpc_edu.viz.meshcat_geometry import buffer_geometry, material, scene_object
from ismpc_edu.viz.meshcat_scene import MeshcatScene

#: Mass used to draw the disturbance w as a force arrow (the paper's 3.2 N / 0.71 m/s^2).
ARROW_MASS = 4.5


class LipScene:
    """MeshCat view of a LIP run at a chosen instant.

    Parameters
    ----------
    backend : {"widget", "memory", "server"}
        See :class:`~ismpc_edu.viz.meshcat_scene.MeshcatScene`.
    height : int
        View height in pixels.

    Attributes
    ----------
    scene : MeshcatScene
    shown_time : float or None
        The instant last shown by :meth:`show`.
    """

    ROBOT = "lip"

    #: camera distance (m) and angles: close enough that the CoM, its leg and the
    #: current support box fill the view
    CAMERA = {"distance": 0.5, "azimuth_deg": -65.0, "elevation_deg": 25.0}

    def __init__(self, backend: str = "widget", height: int = 360) -> None:
        self.scene = MeshcatScene(backend=backend, height=height, skip_unchanged=True)
        # a light background: the coloured overlays stand out (MeshCat's default blue
        # gradient swallows the blue footsteps and the dark CoM path on a projector)
        self.scene.set_property("/Background", "top_color", [1.0, 1.0, 1.0])
        self.scene.set_property("/Background", "bottom_color", [0.80, 0.84, 0.90])
        # the footsteps are the ground reference: MeshCat's grid and axes only clutter
        self.scene.set_property("/Grid", "visible", False)
        self.scene.set_property("/Axes", "visible", False)
        self.caption = _caption(None)
        self._caption_due = self.caption.value
        self._batches = 0
        self._plan_id: int | None = None
        self._path_version = 0
        self.shown_time: float | None = None
        self.shown_com: np.ndarray | None = None

    @property
    def widget(self) -> Any:
        """The live widget (``backend="widget"``)."""
        return self.scene.widget

    @contextlib.contextmanager
    def batch(self, defer_caption: bool = False) -> Iterator[None]:
        """Send what is drawn inside (e.g. :meth:`set_path` and :meth:`show`) as one
        message when the block ends, then update the caption (its own message, after the
        3D one), or leave that to :meth:`update_caption` (``defer_caption``)."""
        self._batches += 1
        try:
            with self.scene.batch():
                yield
            self.scene.flush()
        finally:
            self._batches -= 1
        if self._batches == 0 and not defer_caption:
            self.update_caption()

    def update_caption(self) -> None:
        """Name the instant last shown in the caption (a message only if it changed)."""
        if self.caption.value != self._caption_due:
            self.caption.value = self._caption_due

    @property
    def panel(self) -> Any:
        """The live widget under its caption (what each colour is, the instant shown)."""
        import ipywidgets as widgets

        return widgets.VBox([self.caption, self.scene.widget])

    def set_plan(self, plan, gait) -> None:
        """Draw the footstep plan (once per plan)."""
        if self._plan_id == id(plan):
            return
        d = gait.zmp_box
        feet = [plan.initial_left, plan.initial_right, *plan.supports]
        rects = [ov.Rect(f.x, f.y, d, d) for f in feet]
        self.scene.show_footsteps(rects, robot=self.ROBOT)
        centre = plan.zmp_centre(min(3.0, plan.duration))
        self.scene.frame_camera((float(centre[0]), float(centre[1]), 0.15), **self.CAMERA)
        self._plan_id = id(plan)

    def set_path(self, result: SimulationResult) -> None:
        """Draw the whole CoM path of ``result`` at height z_c (replaces the previous)."""
        z = result.gait.com_height
        pts = np.column_stack([result.com, np.full(len(result.com), z)])
        pts = pts[np.all(np.isfinite(pts), axis=1)][::2]
        if len(pts) < 2:
            return
        self._path_version += 1
        key = f"lip/path/{self._path_version}"
        obj = scene_object(buffer_geometry(pts.astype(np.float32), key=key),
                           material(ov.COLORS["com"], "LineBasicMaterial", key=key),
                           kind="Line", key=key)
        self.scene.set_object(self.scene.overlay_path("com_path", self.ROBOT), obj)

    def _show_leg(self, zmp: np.ndarray, com: np.ndarray) -> None:
        """The massless leg of the inverted pendulum: a segment from the ZMP to the CoM
        (the LIP of Eq. (1) pivots about the ZMP); a unit segment created once, put in
        place by its transform."""
        path = self.scene.overlay_path("leg", self.ROBOT)
        if path not in self.scene.state.objects:
            self.scene.set_object(path, ov.segment_object(ov.COLORS["trail"], key="lip/leg"))
        self.scene.set_transform(path, ov.segment_pose(zmp, com))

    def show(self, result: SimulationResult, t: float, restricted: tuple | None = None) -> None:
        """Put the CoM, ZMP, bounds and push arrow of ``result`` at time ``t``.

        ``restricted`` is ``(lower, upper)`` (2,) arrays of the restricted box to draw.
        """
        if result.t.size == 0:
            return
        k = int(np.clip(np.searchsorted(result.t, t), 0, result.t.size - 1))
        z = result.gait.com_height
        com = np.array([*result.com[k], z])
        if not np.all(np.isfinite(com)):
            return
        with self.batch():
            self._show(result, k, com, restricted)
            self.shown_time = float(result.t[k])
            self.shown_com = com
            self._caption_due = _caption_html(self.shown_time)

    def _show(self, result: SimulationResult, k: int, com: np.ndarray,
              restricted: tuple | None) -> None:
        z = result.gait.com_height
        self.scene.show_com(com, robot=self.ROBOT)
        self.scene.show_zmp(result.zmp[k], robot=self.ROBOT)
        self._show_leg(np.array([*result.zmp[k], 0.0]), com)
        lo, hi = result.zmp_lower[k], result.zmp_upper[k]
        bounds = ov.Rect(float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2),
                         float(hi[0] - lo[0]), float(hi[1] - lo[1]))
        rect = None
        if restricted is not None:
            rlo, rhi = np.asarray(restricted[0]), np.asarray(restricted[1])
            size = np.maximum(rhi - rlo, 0.0)
            rect = ov.Rect(float((rlo[0] + rhi[0]) / 2), float((rlo[1] + rhi[1]) / 2),
                           float(size[0]), float(size[1]))
        self.scene.show_zmp_bounds(bounds, rect, robot=self.ROBOT)
        force = np.array([*result.w[k], 0.0]) * ARROW_MASS
        self.scene.show_push(com, force, scale=0.05, robot=self.ROBOT)
        # framed on the robot: the camera follows the CoM (half-way down to the ground)
        self.scene.frame_camera((float(com[0]), float(com[1]), z / 2), **self.CAMERA)


def _css(name: str) -> str:
    r, g, b, _a = ov.COLORS[name]
    return f"rgb({int(255 * r)},{int(255 * g)},{int(255 * b)})"


def _caption(t: float | None) -> Any:
    """The 3D view's legend as a widget (created once; :meth:`LipScene.show` only sets its
    value)."""
    import ipywidgets as widgets

    return widgets.HTML(_caption_html(t))


def _caption_html(t: float | None) -> str:
    """The 3D view's legend: what each colour is (and the instant shown)."""
    when = "" if t is None else f" at t<sub>k</sub> = {t:.2f} s"
    items = [("com", "● CoM at z<sub>c</sub>"), ("zmp", "● ZMP"),
             ("zmp_bounds", "□ ZMP bounds (5)"), ("zmp_restricted", "□ restricted box (18)"),
             ("footstep_edge", "□ footsteps"), ("push", "→ disturbance m·w")]
    legend = " &nbsp; ".join(f"<span style='color:{_css(k)};font-size:18px'>{label[0]}</span>"
                             f"<span style='color:#24292f'>{label[1:]}</span>"
                             for k, label in items)
    return (f"<div style='font-size:14px'><b>3D view (MeshCat){when}</b>: "
            f"{legend}</div>")

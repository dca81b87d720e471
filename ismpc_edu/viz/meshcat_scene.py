"""Mirror dartpy skeletons into a MeshCat scene, with the overlays a teacher needs.

A :class:`MeshcatScene` speaks MeshCat's own command protocol (``set_object``,
``set_transform``, ``set_property``, ``set_animation``, ``delete``: the dictionaries that
meshcat-python lowers and packs with msgpack). It always keeps the latest command per
path in a :class:`SceneState`, so the scene can be

* exported as a self-contained HTML page (:meth:`MeshcatScene.static_html`, no server
  needed: the page inlines MeshCat's viewer bundle and the packed commands),
* shown live in any notebook front end through the kernel's own connection
  (``backend="widget"``, see :mod:`ismpc_edu.viz.meshcat_widget`),
* or shown live through meshcat-python's server in an iframe (``backend="server"``, for
  local use only).

Paths: robot ``name``'s shapes live under ``/meshcat/<name>/<shape node name>`` and its
overlays under ``/meshcat/<name>/overlays/...``; the group ``/meshcat/<name>`` carries the
robot's lateral offset, so two robots (nominal and robust) can stand side by side.
Each shape node's transform is exactly DART's ``getWorldTransform()``; shape-specific
fixes (the cylinder axis, ellipsoid radii) sit in the object's intrinsic matrix.
"""

from __future__ import annotations

import base64
import contextlib
import html
import weakref
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.viz import meshcat_overlays as ov
from ismpc_edu.viz.meshcat_geometry import VIEWER_JS, Json, column_major, pack, shape_node_object

ROOT = "/meshcat"
CAMERA_PATH = "/Cameras/default/rotated/<object>"
def matrix_from_command(cmd: Json) -> np.ndarray:
    """The 4x4 matrix of a ``set_transform`` command (stored column-major)."""
    return np.asarray(cmd["matrix"], dtype=float).reshape(4, 4).T


def clean_name(name: str) -> str:
    """A scene path element from a DART name (no slashes, not empty)."""
    return name.replace("/", "_").strip() or "_"


class SceneState:
    """The latest MeshCat command for each path, replayable in a valid order.

    ``set_object`` replaces a node's object, ``set_transform`` its transform,
    ``set_property`` one property, ``delete`` drops the subtree, ``set_animation``
    replaces the one animation. :meth:`commands` returns objects, then properties, then
    transforms, then the animation, which is what a fresh viewer needs.
    """

    def __init__(self) -> None:
        self.objects: dict[str, Json] = {}
        self.properties: dict[tuple[str, str], Json] = {}
        self.transforms: dict[str, Json] = {}
        self.animation: Json | None = None

    def apply(self, cmd: Json) -> None:
        """Fold one command into the state."""
        kind, path = cmd["type"], cmd.get("path", "")
        if kind == "set_object":
            self.objects[path] = cmd
        elif kind == "set_transform":
            self.transforms[path] = cmd
        elif kind == "set_property":
            self.properties[(path, cmd["property"])] = cmd
        elif kind == "set_animation":
            self.animation = cmd
        elif kind == "delete":
            self._delete(path)
        else:
            raise ValueError(f"unknown MeshCat command type {kind!r}")

    def _delete(self, path: str) -> None:
        def inside(p: str) -> bool:
            return p == path or p.startswith(path.rstrip("/") + "/")

        self.objects = {p: c for p, c in self.objects.items() if not inside(p)}
        self.transforms = {p: c for p, c in self.transforms.items() if not inside(p)}
        self.properties = {k: c for k, c in self.properties.items() if not inside(k[0])}

    def holds(self, cmd: Json) -> bool:
        """Whether the state already holds exactly ``cmd`` (the same object, transform or
        property value on the same path): sending it again would change nothing."""
        kind, path = cmd["type"], cmd.get("path", "")
        if kind == "set_object":
            old = self.objects.get(path)
        elif kind == "set_transform":
            old = self.transforms.get(path)
        elif kind == "set_property":
            old = self.properties.get((path, cmd.get("property")))
        else:
            return False
        return old is not None and old == cmd

    def commands(self) -> list[Json]:
        """All commands needed to rebuild the scene in a fresh viewer."""
        out = [*self.objects.values(), *self.properties.values(), *self.transforms.values()]
        if self.animation is not None:
            out.append(self.animation)
        return out

    def transform(self, path: str) -> np.ndarray:
        """The 4x4 transform last set on ``path`` (identity if none)."""
        cmd = self.transforms.get(path)
        return np.eye(4) if cmd is None else matrix_from_command(cmd)

    def world_transform(self, path: str) -> np.ndarray:
        """Product of the transforms of ``path`` and all its ancestors, as the viewer does."""
        parts = [p for p in path.split("/") if p]
        T = np.eye(4)
        for i in range(1, len(parts) + 1):
            T = T @ self.transform("/" + "/".join(parts[:i]))
        return T


@dataclass
class MirroredSkeleton:
    """Book-keeping for one skeleton mirrored into the scene.

    Attributes
    ----------
    name : str
        Robot name; its group path is ``/meshcat/<name>``.
    node_names : list of str
        Names of the mirrored shape nodes, in the order of :attr:`shape_nodes`.
    shape_nodes : list
        The dartpy ``ShapeNode`` objects (kept to update transforms quickly).
    offset : numpy.ndarray
        Translation of the robot's group (for side-by-side views).
    skipped : list of str
        Shape nodes with a visual aspect whose shape type has no MeshCat counterpart.
    """

    name: str
    node_names: list[str]
    shape_nodes: list[Any]
    offset: np.ndarray
    skipped: list[str] = field(default_factory=list)
    skeleton: Any = None

    @property
    def path(self) -> str:
        return f"{ROOT}/{self.name}"

    def node_path(self, node_name: str) -> str:
        return f"{self.path}/{clean_name(node_name)}"


def visual_shape_nodes(skeleton: Any) -> list[Any]:
    """The skeleton's shape nodes that have a visual aspect and are not hidden."""
    out = []
    for body in skeleton.getBodyNodes():
        for node in body.getShapeNodes():
            if node.hasVisualAspect() and not node.getVisualAspect().isHidden():
                out.append(node)
    return out


def skeleton_transforms(nodes: Sequence[Any]) -> np.ndarray:
    """World transforms ``(n_nodes, 4, 4)`` of the given shape nodes."""
    return np.stack([np.asarray(n.getWorldTransform().matrix(), dtype=float) for n in nodes])


def camera_eye(distance: float, azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Offset of the eye from the target for a camera at the given angles (z up)."""
    az, el = np.deg2rad(azimuth_deg), np.deg2rad(elevation_deg)
    return distance * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])


#: the live (widget) scenes of this kernel: the static course site records each as a
#: stand-alone page (ismpc_edu.course.site)
LIVE_SCENES: weakref.WeakSet = weakref.WeakSet()


class MeshcatScene:
    """A MeshCat scene mirroring dartpy skeletons, plus teaching overlays.

    Parameters
    ----------
    backend : {"memory", "widget", "server"}
        ``"memory"`` only records the scene (for static pages and tests); ``"widget"``
        shows it live through an anywidget over the kernel connection (works on
        JupyterHub / Binder / VS Code); ``"server"`` uses a local meshcat server (one per
        kernel, 127.0.0.1) shown in an iframe.
    height : int
        Height of the live view or embedded page in pixels.
    max_rate : float
        Live backends send at most this many messages per second; transforms sent in
        between are coalesced (latest wins).
    skip_unchanged : bool
        Do not forward to the live view a command the scene already holds unchanged
        (a footstep box, a bound or a camera setting that a slider move left as it was);
        the state, the replay and the static pages are the same either way.

    Examples
    --------
    >>> scene = MeshcatScene()                      # doctest: +SKIP
    >>> scene.add_robot(skeleton, "robust")         # doctest: +SKIP
    >>> for t in ...: world.step(); scene.update(skeleton)   # doctest: +SKIP
    """

    def __init__(self, backend: str = "memory", *, height: int = 420, max_rate: float = 30.0,
                 skip_unchanged: bool = False):
        self.state = SceneState()
        self.skip_unchanged = bool(skip_unchanged)
        #: commands forwarded to the live view / left out because the scene held them already
        self.commands_sent = 0
        self.commands_skipped = 0
        self.backend = backend
        self.height = int(height)
        self.robots: dict[str, MirroredSkeleton] = {}
        self._created: set[str] = set()
        self._trails: dict[str, deque] = {}
        self._live: Any = None
        if backend == "widget":
            from ismpc_edu.viz.meshcat_widget import MeshcatWidget

            self._live = MeshcatWidget(self.state.commands, max_rate=max_rate, height=height)
            LIVE_SCENES.add(self)
        elif backend == "server":
            from ismpc_edu.viz.meshcat_widget import ServerSink

            self._live = ServerSink(max_rate=max_rate)
        elif backend != "memory":
            raise ParameterError(f"backend must be 'memory', 'widget' or 'server', got {backend!r}")
        self.frame_camera((0.0, 0.0, 0.3), distance=1.4)

    # ------------------------------------------------------------------ commands
    def send(self, cmd: Json) -> None:
        """Apply one MeshCat command to the state and forward it to the live view."""
        if self.skip_unchanged and self.state.holds(cmd):
            self.commands_skipped += 1
            return
        self.state.apply(cmd)
        if self._live is not None:
            self._live.push(cmd)
            self.commands_sent += 1

    @contextlib.contextmanager
    def batch(self) -> Iterator[None]:
        """Send the commands issued inside to the live view as one message (coalesced,
        latest per path wins), when the block ends::

            with scene.batch():
                scene.show_com(...); scene.show_zmp(...)   # one message
        """
        hold = getattr(self._live, "hold", None)
        with hold() if hold is not None else contextlib.nullcontext():
            yield

    def set_object(self, path: str, obj: Json) -> None:
        """``set_object``: put a three.js JSON object (see :mod:`meshcat_geometry`) at ``path``."""
        self.send({"type": "set_object", "object": obj, "path": path})

    def set_transform(self, path: str, matrix: np.ndarray) -> None:
        """``set_transform``: set the 4x4 transform of ``path`` relative to its parent."""
        self.send({"type": "set_transform", "path": path, "matrix": column_major(matrix)})

    def set_property(self, path: str, key: str, value: Any) -> None:
        """``set_property``: set one three.js property (``visible``, ``position``, ...)."""
        self.send({"type": "set_property", "path": path, "property": key, "value": value})

    def delete(self, path: str) -> None:
        """``delete``: remove ``path`` and everything under it."""
        self._created = {p for p in self._created if not (p == path or p.startswith(path + "/"))}
        self.send({"type": "delete", "path": path})

    def set_animation(self, animations: list[Json], play: bool = True, loop: bool = True) -> None:
        """``set_animation``: load animation clips (see :mod:`ismpc_edu.viz.recording`)."""
        options = {"play": bool(play), "repetitions": float("inf") if loop else 1}
        self.send({"type": "set_animation", "animations": animations, "options": options,
                   "path": ""})

    def flush(self) -> None:
        """Send whatever the live view's throttle still holds."""
        if self._live is not None:
            self._live.flush()

    # ------------------------------------------------------------------ robots
    def add_robot(
        self,
        skeleton: Any,
        name: str = "robot",
        offset: Sequence[float] = (0.0, 0.0, 0.0),
        rgba: Sequence[float] | None = None,
    ) -> MirroredSkeleton:
        """Mirror every visual shape node of ``skeleton`` under ``/meshcat/<name>``.

        Parameters
        ----------
        skeleton : dartpy.dynamics.Skeleton
            Any skeleton (the NAO, a primitive biped, a terrain skeleton).
        name : str
            Robot name (a path element).
        offset : array_like
            Translation of the whole robot (and its overlays) in the scene, e.g.
            ``(0, 0.4, 0)`` for the second robot of a side-by-side view.
        rgba : array_like, optional
            Colour override for every shape (e.g. a grey "ghost" nominal robot).
        """
        name = clean_name(name)
        objects: dict[str, Json] = {}
        nodes, skipped = [], []
        for node in visual_shape_nodes(skeleton):
            obj = shape_node_object(node, key=f"{ROOT}/{name}/{clean_name(node.getName())}",
                                    rgba=rgba)
            if obj is None:
                skipped.append(node.getName())
                continue
            objects[node.getName()] = obj
            nodes.append(node)
        robot = self.add_robot_objects(name, objects, offset)
        robot.shape_nodes, robot.skipped, robot.skeleton = nodes, skipped, skeleton
        self.update(skeleton, name)
        return robot

    def add_robot_objects(
        self,
        name: str,
        objects: dict[str, Json],
        offset: Sequence[float] = (0.0, 0.0, 0.0),
        order: Sequence[str] | None = None,
    ) -> MirroredSkeleton:
        """Add a robot from its shape objects (``{node name: object}``), no skeleton needed.

        Used for recorded runs; :meth:`add_robot` builds the objects from a skeleton.
        """
        name = clean_name(name)
        if name in self.robots:
            self.delete(self.robots[name].path)
        names = list(order) if order is not None else list(objects)
        robot = MirroredSkeleton(name, names, [], np.asarray(offset, dtype=float))
        for node_name in names:
            self.set_object(robot.node_path(node_name), objects[node_name])
        self.robots[name] = robot
        self.set_transform(robot.path, ov.translation(robot.offset))
        return robot

    def _robot(self, name: str | None) -> MirroredSkeleton:
        if name is None:
            if len(self.robots) != 1:
                raise ParameterError(f"name must be one of {sorted(self.robots)} (the scene "
                                     f"holds {len(self.robots)} robots), got None")
            return next(iter(self.robots.values()))
        try:
            return self.robots[clean_name(name)]
        except KeyError:
            raise KeyError(f"no robot named {name!r}; add it with add_robot()") from None

    def update(self, skeleton: Any = None, name: str | None = None) -> None:
        """Set every mirrored shape node's transform to DART's current world transform.

        ``skeleton`` may be the mirrored skeleton itself or a structurally identical one
        (e.g. a clone driven by another controller); shape nodes are then found by name.
        """
        robot = self._robot(name)
        nodes = robot.shape_nodes
        if skeleton is not None and skeleton is not robot.skeleton:
            nodes = [skeleton.getShapeNode(n) for n in robot.node_names]
        self.set_node_transforms(robot.name, skeleton_transforms(nodes) if nodes else [])

    def set_node_transforms(self, name: str, transforms: Iterable[np.ndarray]) -> None:
        """Set recorded world transforms (one per mirrored node, in node order)."""
        robot = self._robot(name)
        for node_name, T in zip(robot.node_names, transforms, strict=False):
            self.set_transform(robot.node_path(node_name), T)

    # ------------------------------------------------------------------ overlays
    def overlay_path(self, kind: str, robot: str = "robot") -> str:
        """Path of overlay ``kind`` for ``robot`` (it shares the robot's offset)."""
        return f"{ROOT}/{clean_name(robot)}/overlays/{kind}"

    def _ensure(self, prefix: str, make: Callable[[], dict[str, Json]]) -> None:
        if prefix in self._created:
            return
        for sub, obj in make().items():
            self.set_object(f"{prefix}/{sub}", obj)
        self._created.add(prefix)

    def _pose_all(self, prefix: str, poses: dict[str, np.ndarray]) -> None:
        for sub, T in poses.items():
            self.set_transform(f"{prefix}/{sub}", T)

    def show_footsteps(self, rects: Sequence[ov.Rect], robot: str = "robot") -> None:
        """Draw the footstep plan as ZMP-constraint rectangles (replaces a previous plan)."""
        prefix = self.overlay_path("footsteps", robot)
        self.delete(prefix)
        for sub, obj in ov.footstep_objects(rects, key=prefix).items():
            self.set_object(f"{prefix}/{sub}", obj)

    def show_terrain(self, boxes: Sequence[ov.TerrainBox], robot: str = "robot") -> None:
        """Draw terrain boxes (ramps, steps), replacing previous terrain."""
        prefix = self.overlay_path("terrain", robot)
        self.delete(prefix)
        for sub, obj in ov.terrain_objects(boxes, key=prefix).items():
            self.set_object(f"{prefix}/{sub}", obj)

    def show_zmp_bounds(
        self, bounds: ov.Rect, restricted: ov.Rect | None = None, robot: str = "robot"
    ) -> None:
        """Show the current ZMP bounds rectangle and, optionally, the restricted one."""
        for kind, rect, color in (
            ("zmp_bounds", bounds, ov.COLORS["zmp_bounds"]),
            ("zmp_restricted", restricted, ov.COLORS["zmp_restricted"]),
        ):
            if rect is None:
                continue
            prefix = self.overlay_path(kind, robot)
            self._ensure(prefix, lambda c=color, p=prefix: {"box": ov.unit_square_outline(c, p)})
            self.set_transform(f"{prefix}/box", ov.rect_pose(rect))

    def show_zmp(self, zmp: Sequence[float], robot: str = "robot", ground_z: float = 0.0) -> None:
        """Show the measured ZMP as a red dot."""
        prefix = self.overlay_path("zmp", robot)
        self._ensure(prefix, lambda: {"dot": ov.sphere_object(0.012, ov.COLORS["zmp"], prefix)})
        self.set_transform(f"{prefix}/dot", ov.zmp_pose(zmp, ground_z))

    def show_com(self, com: Sequence[float], robot: str = "robot", ground_z: float = 0.0) -> None:
        """Show the CoM as a sphere with its ground projection and a drop line."""
        prefix = self.overlay_path("com", robot)
        self._ensure(prefix, ov.com_objects)
        self._pose_all(prefix, ov.com_poses(com, ground_z))

    def show_push(
        self, point: Sequence[float], force: Sequence[float], scale: float = 0.01,
        robot: str = "robot",
    ) -> None:
        """Show a push as an arrow ending at ``point``, ``scale`` metres per newton."""
        prefix = self.overlay_path("push", robot)
        self._ensure(prefix, lambda: ov.arrow_objects(key=prefix))
        self.set_transform(prefix, ov.arrow_pose(point, force, scale))

    def show_trail(
        self,
        name: str,
        point: Sequence[float],
        n: int = 20,
        stride: int = 3,
        rgba: Sequence[float] = ov.COLORS["trail"],
        robot: str = "robot",
    ) -> None:
        """Append ``point`` to trail ``name`` and draw its last ``n`` samples as dots.

        Dots are spaced ``stride`` samples apart; only the newest ``n * stride`` samples
        are kept.
        """
        prefix = self.overlay_path(f"trail_{clean_name(name)}", robot)
        hist = self._trails.setdefault(prefix, deque(maxlen=n * stride))
        hist.append(np.asarray(point, dtype=float))
        self._ensure(prefix, lambda: ov.trail_objects(n, rgba, key=prefix))
        self._pose_all(prefix, ov.trail_poses(np.array(hist), n, stride))

    def show_frame(
        self,
        skeleton: Any = None,
        robot: str | None = None,
        *,
        com: Sequence[float] | None = None,
        zmp: Sequence[float] | None = None,
        zmp_bounds: ov.Rect | None = None,
        zmp_restricted: ov.Rect | None = None,
        push_point: Sequence[float] | None = None,
        push_force: Sequence[float] | None = None,
        trails: bool = True,
    ) -> None:
        """One live frame: robot transforms plus whichever overlays are given.

        Takes the same keywords as :meth:`ismpc_edu.viz.recording.RunRecorder.record`,
        so one simulation loop can feed a live view and a recording alike.
        """
        name = self._robot(robot).name
        self.update(skeleton, name)
        if com is not None:
            self.show_com(com, robot=name)
            if trails:
                self.show_trail("com", np.asarray(com, dtype=float)[:2], robot=name,
                                rgba=ov.COLORS["com"])
        if zmp is not None:
            self.show_zmp(zmp, robot=name)
            if trails:
                self.show_trail("zmp", np.asarray(zmp, dtype=float)[:2], robot=name,
                                rgba=ov.COLORS["zmp"])
        if zmp_bounds is not None:
            self.show_zmp_bounds(zmp_bounds, zmp_restricted, robot=name)
        if push_force is not None:
            point = push_point if push_point is not None else com
            self.show_push(point if point is not None else (0.0, 0.0, 0.0), push_force,
                           robot=name)

    # ------------------------------------------------------------------ camera
    def frame_camera(
        self,
        target: Sequence[float],
        distance: float = 1.4,
        azimuth_deg: float = -60.0,
        elevation_deg: float = 18.0,
        zoom: float = 1.0,
    ) -> None:
        """Aim the default camera at ``target`` from ``distance`` metres.

        MeshCat's orbit controls always orbit the world origin, and its default camera
        sits 3 m away (a 0.57 m NAO is then a few dozen pixels). So the scene content
        (``/meshcat``, ``/Grid``, ``/Axes``) is shifted by ``-target`` and the camera is
        placed at the given distance and angles from the origin; orbiting then turns
        around the target. Works the same in every backend and in static pages.
        """
        shift = ov.translation(-np.asarray(target, dtype=float))
        for path in (ROOT, "/Grid", "/Axes"):
            self.set_transform(path, shift)
        eye = camera_eye(distance, azimuth_deg, elevation_deg)
        # the camera lives in /Cameras/default/rotated, a frame rotated +90 deg about x
        self.set_property(CAMERA_PATH, "position", [float(eye[0]), float(eye[2]), float(-eye[1])])
        self.set_property(CAMERA_PATH, "zoom", float(zoom))
        self.camera_target = np.asarray(target, dtype=float)

    # ------------------------------------------------------------------ output
    def static_html(
        self, title: str = "ismpc_edu MeshCat view", open_controls: bool | None = None,
        render_share: float | None = None,
    ) -> str:
        """A self-contained HTML page of the current scene (and animation, if any).

        ``open_controls`` opens MeshCat's control panel (default: when animated, so the
        play / pause / time controls show); ``render_share``: see :func:`static_html`.
        """
        if open_controls is None:
            open_controls = self.state.animation is not None
        return static_html(self.state.commands(), title=title, open_controls=open_controls,
                           render_share=render_share)

    def save_html(self, path: str | Path, **kwargs: Any) -> Path:
        """Write :meth:`static_html` to ``path``."""
        path = Path(path)
        path.write_text(self.static_html(**kwargs), encoding="utf-8")
        return path

    def embed_html(self, height: int | None = None, **kwargs: Any) -> str:
        """An ``<iframe srcdoc=...>`` snippet embedding :meth:`static_html` in a notebook."""
        return iframe_srcdoc(self.static_html(**kwargs), height or self.height)

    @property
    def widget(self) -> Any:
        """The live anywidget (``backend="widget"`` only)."""
        if self.backend != "widget":
            raise AttributeError("the scene has no widget: use MeshcatScene(backend='widget')")
        return self._live

    def show(self) -> Any:
        """A displayable object: the live widget, the server iframe or a static page."""
        from IPython.display import HTML

        if self.backend == "widget":
            self.flush()
            return self._live
        if self.backend == "server":
            return HTML(self._live.iframe_html(self.height))
        return HTML(self.embed_html())

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        shown = self.show()
        if hasattr(shown, "_repr_mimebundle_"):
            return shown._repr_mimebundle_(**kwargs)
        return {"text/html": shown.data, "text/plain": repr(self)}

    def __repr__(self) -> str:
        return f"<MeshcatScene backend={self.backend!r} robots={list(self.robots)}>"


def _viewer_js() -> str:
    return VIEWER_JS.read_text(encoding="utf-8")


#: share of the page's time a recorded page's renders may take when it is embedded in
#: another page (a notebook, a dashboard, the course site): see :data:`PAGE_TEMPLATE`
EMBEDDED_RENDER_SHARE = 0.3
#: after a key press, a pointer press/drag or an input on the embedding page, the embedded
#: view renders nothing for this long (ms), so the page answers the student first
INPUT_HOLD_MS = 500

#: The page: MeshCat's viewer bundle, the packed commands and our own render loop.
#:
#: The viewer is created without its own loop (``new MeshCat.Viewer(pane, false)``) and
#: the page runs the loop MeshCat's ``animate()`` would (advance the animation, render when
#: the scene is dirty), with a render budget: the cost of a render is the time from its
#: start to the next animation frame the page gets (WebGL's work, the compositing and the
#: readback included), and what exceeds one 60 Hz frame is paid back by waiting
#: ``excess * (1 - share) / share`` before the next render, so that the renders take at most
#: ``share`` of the page's time. With a GPU (renders of a few ms, the next frame on time)
#: nothing is spaced; in software WebGL (headless chromium: ~100-200 ms a frame) the
#: replay shows fewer frames, at the same speed. Embedded in another page
#: (``window.parent !== window``), ``share`` is :data:`EMBEDDED_RENDER_SHARE` and nothing is
#: rendered for :data:`INPUT_HOLD_MS` after the student's input on that page (key, pointer
#: press or drag); a page of its own renders every frame it is given (``share`` 1).
#: Measured (``python -m ismpc_edu.bench.browser --dashboards dart_push --modes canvas``,
#: 4 rounds alternated with the page before this loop, load 1.2-5.4): the page's frame
#: interval while notebook 07's replay plays, p50 100-217 ms before, 17 ms with the budget.
#: ``window.meshcatBudget`` holds the figures (``renders``; ``times``: the renders' starts;
#: ``costs``: ``[start, cost]`` pairs, ms, page clock) and a test hook, ``slowMs``:
#: busy-wait that long in each render (an artificially slow render).
PAGE_TEMPLATE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<script>{viewer_js}</script>
<script>
(function () {{
  var embedded = window.parent !== window;
  var share = {render_share};
  if (share === null) share = embedded ? {embedded_share} : 1.0;
  var B = window.meshcatBudget = {{
    share: share, holdMs: embedded ? {hold_ms} : 0, frameMs: 1000 / 60, slowMs: 0,
    renders: 0, times: [], costs: [], held: 0, spaced: 0, next: 0, heldUntil: 0
  }};
  // false: no loop of MeshCat's own; the loop below renders (see PAGE_TEMPLATE's notes)
  var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"), false);
  window.viewer = viewer;
  var started = null;
  function frame() {{
    requestAnimationFrame(frame);
    var now = performance.now();
    if (started !== null) {{
      var cost = now - started;
      B.costs.push([started, cost]);
      started = null;
      if (B.costs.length > 300) B.costs.shift();
      var excess = Math.max(0, cost - B.frameMs);
      B.next = B.share < 1 ? now + excess * (1 - B.share) / B.share : 0;
    }}
    if (now < B.heldUntil) {{ B.held++; return; }}
    if (now < B.next) {{ B.spaced++; return; }}
    viewer.animator.update();
    if (!viewer.needs_render) return;
    started = performance.now();
    viewer.render();
    if (B.slowMs > 0) while (performance.now() - started < B.slowMs) {{}}
    B.renders++;
    B.times.push(started);
    if (B.times.length > 300) B.times.shift();
  }}
  requestAnimationFrame(frame);
  if (embedded && B.holdMs > 0) {{
    try {{
      var doc = window.parent.document;
      var hold = function (e) {{
        if (e.type !== "pointermove" || e.buttons) B.heldUntil = performance.now() + B.holdMs;
      }};
      var kinds = ["keydown", "pointerdown", "pointermove", "input"];
      kinds.forEach(function (k) {{ doc.addEventListener(k, hold, true); }});
      window.addEventListener("pagehide", function () {{
        kinds.forEach(function (k) {{ doc.removeEventListener(k, hold, true); }});
      }});
    }} catch (err) {{ /* a parent of another origin: no hold */ }}
  }}
  var commands = [{commands}];
  for (var i = 0; i < commands.length; i++) {{
    var bin = atob(commands[i]), bytes = new Uint8Array(bin.length);
    for (var j = 0; j < bin.length; j++) bytes[j] = bin.charCodeAt(j);
    viewer.handle_command_bytearray(bytes);
  }}
  if ({open_controls}) {{
    viewer.gui.open();
    var folders = viewer.gui.__folders || {{}};
    if (folders["Scene"]) folders["Scene"].close();
  }}
  window.meshcatReady = true;
}})();
</script>
</body>
</html>
"""


def static_html(
    commands: Iterable[Json], title: str = "ismpc_edu MeshCat view", open_controls: bool = False,
    render_share: float | None = None,
) -> str:
    """A self-contained page: MeshCat's viewer bundle plus the packed commands.

    Unlike ``meshcat.Visualizer.static_html()`` this needs no server process; the page
    works offline, from a file, in an iframe ``srcdoc`` and on nbviewer.

    ``render_share`` (0 < share <= 1) caps the share of the page's time its renders take
    (see :data:`PAGE_TEMPLATE`); default: :data:`EMBEDDED_RENDER_SHARE` when the page is
    embedded in another, no cap when it is a page of its own.
    """
    if render_share is not None and not 0.0 < float(render_share) <= 1.0:
        raise ParameterError(f"render_share must be in (0, 1], got {render_share!r}")
    encoded = ",".join(
        '"' + base64.b64encode(pack(c)).decode("ascii") + '"' for c in commands
    )
    return PAGE_TEMPLATE.format(
        title=html.escape(title),
        viewer_js=_viewer_js(),
        commands=encoded,
        open_controls="true" if open_controls else "false",
        render_share="null" if render_share is None else repr(float(render_share)),
        embedded_share=repr(EMBEDDED_RENDER_SHARE),
        hold_ms=int(INPUT_HOLD_MS),
    )


def iframe_srcdoc(page: str, height: int = 420) -> str:
    """Embed an HTML page in a notebook output as an iframe with ``srcdoc``."""
    escaped = page.replace("&", "&amp;").replace('"', "&quot;")
    return (
        f'<div style="height: {int(height)}px; width: 100%; resize: vertical; overflow: hidden">'
        f'<iframe srcdoc="{escaped}" style="width: 100%; height: 100%; border: none" '
        f'allowfullscreen></iframe></div>'
    )

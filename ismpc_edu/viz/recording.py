"""Recorded runs as MeshCat animations in self-contained, offline HTML pages.

A DART simulation fills a :class:`RunRecorder` frame by frame (shape-node world
transforms plus overlay data); :meth:`RunRecorder.finish` returns a plain-data
:class:`RecordedRun`. One or more runs (e.g. nominal and robust, side by side) then become
a MeshCat animation (:func:`recorded_scene`) exported as a page that embeds MeshCat's
viewer and its animation controls (play / pause / reset / time scrubber / speed):
:func:`animation_html`, :func:`write_html`, :func:`show_runs` (notebook iframe).

Rendering: the page renders under a budget (see
:data:`ismpc_edu.viz.meshcat_scene.PAGE_TEMPLATE`): embedded in a notebook or dashboard,
software-rendered WebGL takes at most a fixed share of the page's time, and nothing is
rendered right after the student's input on the page. A looped replay (``loop=True``)
still renders all the time within that share; the DART dashboards play it once
(``loop=False``), so their page goes idle when the replay ends.

Size: frames are resampled to ``fps`` (30 by default) and every track is a float32 typed
array (msgpack ext, as meshcat packs geometry), with constant tracks dropped, so a 10 s
run of a 25-shape robot with all overlays stays well under 3 MB, most of which is the
~0.85 MB viewer bundle.

Example
-------
>>> rec = RunRecorder(skeleton, name="robust")                      # doctest: +SKIP
>>> for k in range(n):                                              # doctest: +SKIP
...     world.step()
...     record_skeleton_frame(rec, skeleton, world.getTime(), com=skeleton.getCOM(),
...                           zmp=zmp, zmp_bounds=Rect(...), push_force=f, push_point=p)
>>> run = rec.finish(footsteps=rects)                               # doctest: +SKIP
>>> show_runs([nominal_run, run])                                   # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import umsgpack

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.viz import meshcat_overlays as ov
from ismpc_edu.viz.meshcat_geometry import Json, shape_node_object
from ismpc_edu.viz.meshcat_scene import (
    MeshcatScene,
    clean_name,
    iframe_srcdoc,
    skeleton_transforms,
    visual_shape_nodes,
)

_OVERLAY_FIELDS = ("com", "zmp", "zmp_bounds", "zmp_restricted", "push_point", "push_force")
_WIDTH = {"com": 3, "zmp": 3, "zmp_bounds": 5, "zmp_restricted": 5, "push_point": 3,
          "push_force": 3}


@dataclass
class RecordedRun:
    """A finished run: per-frame shape transforms plus the teacher's overlay data.

    Attributes
    ----------
    times : numpy.ndarray
        Frame times, shape ``(n,)``, increasing [s].
    node_names : list of str
        Names of the recorded shape nodes.
    transforms : numpy.ndarray
        World transforms, shape ``(n, k, 4, 4)`` (``k = len(node_names)``).
    node_objects : dict
        ``{node name: three.js JSON object}``: the robot's look (geometry, colour).
    name : str
        Robot name in the scene (a path element).
    com : numpy.ndarray or None
        CoM positions ``(n, 3)``.
    zmp : numpy.ndarray or None
        Measured ZMP ``(n, 3)`` (z = ground height).
    zmp_bounds, zmp_restricted : numpy.ndarray or None
        Current and restricted ZMP bounds, rows ``(x, y, length, width, yaw)``.
    push_point, push_force : numpy.ndarray or None
        Push application point [m] and force [N], ``(n, 3)``; zero force = no push.
    footsteps : list of Rect
        The footstep plan (ZMP-constraint boxes).
    terrain : list of TerrainBox
        Ramps / steps.
    label : str
        Free text (e.g. ``"robust, r = 0.035"``).
    """

    times: np.ndarray
    node_names: list[str]
    transforms: np.ndarray
    node_objects: dict[str, Json]
    name: str = "robot"
    com: np.ndarray | None = None
    zmp: np.ndarray | None = None
    zmp_bounds: np.ndarray | None = None
    zmp_restricted: np.ndarray | None = None
    push_point: np.ndarray | None = None
    push_force: np.ndarray | None = None
    footsteps: list[ov.Rect] = field(default_factory=list)
    terrain: list[ov.TerrainBox] = field(default_factory=list)
    label: str = ""

    def __post_init__(self) -> None:
        self.times = np.asarray(self.times, dtype=float)
        self.transforms = np.asarray(self.transforms, dtype=float)
        n = len(self.times)
        if self.transforms.shape != (n, len(self.node_names), 4, 4):
            raise ParameterError(
                f"transforms must be (n_frames={n}, n_nodes={len(self.node_names)}, 4, 4), "
                f"got {self.transforms.shape}"
            )
        if n and np.any(np.diff(self.times) < 0):
            i = int(np.argmax(np.diff(self.times) < 0))
            raise ParameterError(f"times must be non-decreasing, got times[{i}]={self.times[i]:g}"
                                 f" > times[{i + 1}]={self.times[i + 1]:g}")
        for f in _OVERLAY_FIELDS:
            value = getattr(self, f)
            if value is not None:
                value = np.asarray(value, dtype=float)
                if f == "zmp" and value.ndim == 2 and value.shape[1] == 2:
                    value = np.column_stack([value, np.zeros(len(value))])
                if value.shape != (n, _WIDTH[f]):
                    raise ParameterError(f"{f} must be ({n}, {_WIDTH[f]}), got {value.shape}")
                setattr(self, f, value)

    @property
    def n_frames(self) -> int:
        return len(self.times)

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0]) if self.n_frames else 0.0

    # plain data in and out -------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Save as ``.npz`` (arrays as arrays; objects and plan as a msgpack blob)."""
        meta = {
            "node_names": self.node_names,
            "node_objects": self.node_objects,
            "name": self.name,
            "label": self.label,
            "footsteps": [[r.x, r.y, r.length, r.width, r.yaw, r.z] for r in self.footsteps],
            "terrain": [[list(b.size), np.asarray(b.transform).reshape(-1).tolist()]
                        for b in self.terrain],
        }
        arrays = {f: getattr(self, f) for f in _OVERLAY_FIELDS if getattr(self, f) is not None}
        path = Path(path)
        np.savez_compressed(
            path, times=self.times, transforms=self.transforms,
            meta=np.frombuffer(umsgpack.packb(meta), dtype=np.uint8), **arrays,
        )
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    @classmethod
    def load(cls, path: str | Path) -> RecordedRun:
        """Load a run written by :meth:`save`."""
        with np.load(path) as data:
            meta = umsgpack.unpackb(data["meta"].tobytes())
            arrays = {f: data[f] for f in _OVERLAY_FIELDS if f in data}
            times, transforms = data["times"], data["transforms"]
        return cls(
            times, list(meta["node_names"]), transforms, dict(meta["node_objects"]),
            name=meta["name"], label=meta["label"],
            footsteps=[ov.Rect(*r) for r in meta["footsteps"]],
            terrain=[ov.TerrainBox(tuple(s), np.asarray(t).reshape(4, 4))
                     for s, t in meta["terrain"]],
            **arrays,
        )

    # views ------------------------------------------------------------------------
    def to_html(self, **kwargs: Any) -> str:
        """A self-contained animated page of this run (see :func:`animation_html`)."""
        return animation_html([self], **kwargs)

    def save_html(self, path: str | Path, **kwargs: Any) -> Path:
        """Write :meth:`to_html` to ``path``."""
        return write_html([self], path, **kwargs)

    def show(self, height: int = 420, **kwargs: Any) -> Any:
        """Notebook display (iframe with the page as ``srcdoc``)."""
        return show_runs([self], height=height, **kwargs)

    def _repr_html_(self) -> str:
        return iframe_srcdoc(self.to_html(), 420)


def _rect_row(value: Any) -> np.ndarray:
    if isinstance(value, ov.Rect):
        return np.array([value.x, value.y, value.length, value.width, value.yaw])
    return np.asarray(value, dtype=float).reshape(5)


class RunRecorder:
    """Collects frames of a DART run for :class:`RecordedRun`.

    Parameters
    ----------
    skeleton : dartpy.dynamics.Skeleton
        The robot; its visual shape nodes (and their looks) are captured now.
    name : str
        Robot name in the scene.
    rgba : array_like, optional
        Colour override for all shapes.
    every : int
        Keep one call in ``every`` (e.g. 10 with a 1 kHz simulation loop).
    """

    def __init__(
        self, skeleton: Any, name: str = "robot", rgba: Sequence[float] | None = None,
        every: int = 1,
    ) -> None:
        self.name = name
        self.every = max(int(every), 1)
        self._calls = 0
        self.nodes = []
        self.node_objects: dict[str, Json] = {}
        for node in visual_shape_nodes(skeleton):
            obj = shape_node_object(node, key=f"{name}/{clean_name(node.getName())}", rgba=rgba)
            if obj is not None:
                self.nodes.append(node)
                self.node_objects[node.getName()] = obj
        self.node_names = [n.getName() for n in self.nodes]
        self.skeleton = skeleton
        self.times: list[float] = []
        self.transforms: list[np.ndarray] = []
        self.overlays: dict[str, list[np.ndarray]] = {f: [] for f in _OVERLAY_FIELDS}

    def record(
        self,
        t: float,
        skeleton: Any = None,
        *,
        com: Sequence[float] | None = None,
        zmp: Sequence[float] | None = None,
        zmp_bounds: ov.Rect | Sequence[float] | None = None,
        zmp_restricted: ov.Rect | Sequence[float] | None = None,
        push_point: Sequence[float] | None = None,
        push_force: Sequence[float] | None = None,
    ) -> bool:
        """Record one frame at time ``t``; returns whether it was kept (see ``every``).

        Overlay values left out of a frame are filled from the previous frame (the push
        force with zero) when the run is finished.
        """
        self._calls += 1
        if (self._calls - 1) % self.every:
            return False
        nodes = self.nodes
        if skeleton is not None and skeleton is not self.skeleton:
            nodes = [skeleton.getShapeNode(n) for n in self.node_names]
        self.times.append(float(t))
        self.transforms.append(skeleton_transforms(nodes) if nodes else np.zeros((0, 4, 4)))
        values = {"com": com, "zmp": zmp, "zmp_bounds": zmp_bounds,
                  "zmp_restricted": zmp_restricted, "push_point": push_point,
                  "push_force": push_force}
        for f, v in values.items():
            row = np.full(_WIDTH[f], np.nan)
            if v is not None:
                if f in ("zmp_bounds", "zmp_restricted"):
                    row = _rect_row(v)
                else:
                    a = np.asarray(v, dtype=float).reshape(-1)
                    row[: a.size] = a
                    if f == "zmp" and a.size == 2:
                        row[2] = 0.0
            self.overlays[f].append(row)
        return True

    def finish(
        self,
        footsteps: Sequence[ov.Rect] = (),
        terrain: Sequence[ov.TerrainBox] = (),
        label: str = "",
    ) -> RecordedRun:
        """The recorded :class:`RecordedRun`."""
        n = len(self.times)
        overlays: dict[str, np.ndarray | None] = {}
        for f, rows in self.overlays.items():
            a = np.array(rows).reshape(n, _WIDTH[f]) if rows else np.zeros((0, _WIDTH[f]))
            if n == 0 or np.all(np.isnan(a)):
                overlays[f] = None
                continue
            if f == "push_force":
                a = np.nan_to_num(a, nan=0.0)
            else:
                a = _forward_fill(a)
            overlays[f] = a
        transforms = np.array(self.transforms).reshape(n, len(self.node_names), 4, 4)
        return RecordedRun(
            np.array(self.times), list(self.node_names), transforms, dict(self.node_objects),
            name=self.name, footsteps=list(footsteps), terrain=list(terrain), label=label,
            **overlays,
        )


def record_skeleton_frame(recorder: RunRecorder, skeleton: Any, t: float, **overlays: Any):
    """Record ``skeleton``'s current shape transforms (and overlay data) at time ``t``.

    Same as ``recorder.record(t, skeleton, **overlays)``; see :meth:`RunRecorder.record`.
    """
    return recorder.record(t, skeleton, **overlays)


def _forward_fill(a: np.ndarray) -> np.ndarray:
    out = a.copy()
    valid = ~np.isnan(out).any(axis=1)
    first = int(np.argmax(valid))
    out[:first] = out[first]
    for i in range(first + 1, len(out)):
        if not valid[i]:
            out[i] = out[i - 1]
    return out


# ------------------------------------------------------------------------ animation
def resample(times: np.ndarray, fps: float) -> np.ndarray:
    """Indices of the frames nearest to a uniform ``fps`` grid over ``times``."""
    times = np.asarray(times, dtype=float)
    if len(times) == 0:
        return np.zeros(0, dtype=int)
    grid = np.arange(times[0], times[-1] + 0.5 / fps, 1.0 / fps)
    idx = np.clip(np.searchsorted(times, grid), 0, len(times) - 1)
    prev = np.clip(idx - 1, 0, len(times) - 1)
    closer_prev = np.abs(times[prev] - grid) <= np.abs(times[idx] - grid)
    return np.where(closer_prev, prev, idx)


def quaternions_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w; three.js order) of rotation matrices ``(m, 3, 3)``.

    Signs are made continuous along the sequence so interpolation takes the short way.
    """
    R = np.asarray(R, dtype=float)
    m = len(R)
    q = np.empty((m, 4))
    tr = np.trace(R, axis1=1, axis2=2)
    for i in range(m):
        r = R[i]
        if tr[i] > 0:
            s = 2.0 * np.sqrt(tr[i] + 1.0)
            q[i] = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s,
                    0.25 * s]
        elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
            s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
            q[i] = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s,
                    (r[2, 1] - r[1, 2]) / s]
        elif r[1, 1] > r[2, 2]:
            s = 2.0 * np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
            q[i] = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s,
                    (r[0, 2] - r[2, 0]) / s]
        else:
            s = 2.0 * np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
            q[i] = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s,
                    (r[1, 0] - r[0, 1]) / s]
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    for i in range(1, m):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


def _f32(values: np.ndarray) -> umsgpack.Ext:
    return umsgpack.Ext(0x17, np.ascontiguousarray(values, dtype=np.float32).tobytes())


def pose_tracks(poses: np.ndarray, frames: np.ndarray) -> tuple[list[Json], np.ndarray]:
    """Animation tracks for a sequence of 4x4 poses (possibly with scale).

    Returns ``(tracks, first pose)``. Tracks whose value never changes are dropped (the
    first pose, set as the node's transform, covers them). Times are frame numbers
    (the clip's ``fps`` scales them), values float32 typed arrays.
    """
    poses = np.asarray(poses, dtype=float)
    M = poses[:, :3, :3]
    scale = np.linalg.norm(M, axis=1)  # column norms, (m, 3)
    R = M / np.where(scale > 0, scale, 1.0)[:, None, :]
    channels = {
        ".position": ("vector3", poses[:, :3, 3]),
        ".quaternion": ("quaternion", quaternions_xyzw(R)),
        ".scale": ("vector3", scale),
    }
    tracks = []
    times = _f32(frames)
    for name, (kind, values) in channels.items():
        if np.ptp(values, axis=0).max() < 1e-7:
            continue
        tracks.append({"name": name, "type": kind, "times": times, "values": _f32(values)})
    return tracks, poses[0]


def _padded(idx: np.ndarray, n_frames: int) -> np.ndarray:
    """Frame indices padded to ``n_frames`` by holding the last one."""
    if len(idx) >= n_frames:
        return idx[:n_frames]
    return np.concatenate([idx, np.full(n_frames - len(idx), idx[-1])])


def _run_poses(run: RecordedRun, idx: np.ndarray, trail_dots: int, trail_stride: int):
    """``{relative path: (m, 4, 4) poses}`` for every animated node of ``run``."""
    poses: dict[str, np.ndarray] = {}
    for k, name in enumerate(run.node_names):
        poses[clean_name(name)] = run.transforms[idx, k]
    if run.com is not None:
        per = [ov.com_poses(c) for c in run.com[idx]]
        for sub in ("sphere", "ground", "drop"):
            poses[f"overlays/com/{sub}"] = np.stack([p[sub] for p in per])
        ground = run.com[idx].copy()
        ground[:, 2] = ov.GROUND_EPS
        _trail(poses, "overlays/trail_com", ground, trail_dots, trail_stride)
    if run.zmp is not None:
        poses["overlays/zmp/dot"] = np.stack([ov.zmp_pose(z) for z in run.zmp[idx]])
        _trail(poses, "overlays/trail_zmp", run.zmp[idx], trail_dots, trail_stride)
    for f in ("zmp_bounds", "zmp_restricted"):
        rows = getattr(run, f)
        if rows is not None:
            poses[f"overlays/{f}/box"] = np.stack([ov.rect_pose(ov.Rect(*r)) for r in rows[idx]])
    if run.push_force is not None:
        points = run.push_point[idx] if run.push_point is not None else run.com[idx] \
            if run.com is not None else np.zeros((len(idx), 3))
        poses["overlays/push"] = np.stack(
            [ov.arrow_pose(p, f) for p, f in zip(points, run.push_force[idx], strict=True)]
        )
    return poses


def _trail(poses: dict, prefix: str, points: np.ndarray, n: int, stride: int) -> None:
    if n <= 0:
        return
    m = len(points)
    for i in range(n):
        j = np.clip(np.arange(m) - i * stride, 0, m - 1)
        T = np.tile(np.eye(4), (m, 1, 1))
        T[:, :3, 3] = points[j]
        poses[f"{prefix}/{i}"] = T


def _run_objects(run: RecordedRun, trail_dots: int) -> dict[str, Json]:
    """``{relative path: object}`` for the run's overlays (robot shapes excluded)."""
    objs: dict[str, Json] = {}
    if run.com is not None:
        objs.update({f"overlays/com/{k}": v for k, v in ov.com_objects().items()})
        objs.update({f"overlays/trail_com/{k}": v for k, v in
                     ov.trail_objects(trail_dots, ov.COLORS["com"], key="trail_com").items()})
    if run.zmp is not None:
        objs["overlays/zmp/dot"] = ov.sphere_object(0.012, ov.COLORS["zmp"], key="zmp")
        objs.update({f"overlays/trail_zmp/{k}": v for k, v in
                     ov.trail_objects(trail_dots, ov.COLORS["zmp"], key="trail_zmp").items()})
    for f in ("zmp_bounds", "zmp_restricted"):
        if getattr(run, f) is not None:
            objs[f"overlays/{f}/box"] = ov.unit_square_outline(ov.COLORS[f], key=f)
    if run.push_force is not None:
        objs.update({f"overlays/push/{k}": v for k, v in ov.arrow_objects().items()})
    objs.update({f"overlays/footsteps/{k}": v for k, v in
                 ov.footstep_objects(run.footsteps, key=f"{run.name}/footsteps").items()})
    objs.update({f"overlays/terrain/{k}": v for k, v in
                 ov.terrain_objects(run.terrain, key=f"{run.name}/terrain").items()})
    return objs


def default_offsets(n: int, spacing: float = 0.5) -> list[tuple[float, float, float]]:
    """Lateral offsets placing ``n`` robots side by side, centred on y = 0."""
    return [(0.0, spacing * ((n - 1) / 2 - i), 0.0) for i in range(n)]


def recorded_scene(
    runs: Sequence[RecordedRun],
    offsets: Sequence[Sequence[float]] | None = None,
    fps: float = 30.0,
    loop: bool = True,
    play: bool = True,
    trail_dots: int = 12,
    trail_stride: int = 3,
    camera: bool = True,
) -> MeshcatScene:
    """Build an in-memory scene whose MeshCat animation replays ``runs`` together.

    Parameters
    ----------
    runs : sequence of RecordedRun
        One run, or several (e.g. nominal and robust) shown side by side.
    offsets : sequence of 3-vectors, optional
        Scene offset of each run (default: 0.5 m apart laterally).
    fps : float
        Animation frame rate; recorded frames are resampled to it.
    loop, play : bool
        Animation options (loop forever, else play once / start playing on load). Once
        played, MeshCat's play / reset / time controls replay it.
    trail_dots, trail_stride : int
        Short CoM and ZMP trails: that many dots, ``trail_stride`` frames apart.
    camera : bool
        Frame the camera on the runs.
    """
    runs = list(runs)
    if not runs:
        raise ParameterError("runs must hold at least one RecordedRun, got 0 runs")
    offsets = default_offsets(len(runs)) if offsets is None else [tuple(o) for o in offsets]
    if len(offsets) != len(runs):
        raise ParameterError(f"offsets must hold one offset per run ({len(runs)} runs), "
                             f"got {len(offsets)} offsets")
    scene = MeshcatScene("memory")
    idxs = [resample(r.times, fps) for r in runs]
    n_frames = max(len(i) for i in idxs)
    frames = np.arange(n_frames, dtype=float)
    animations: list[Json] = []
    names: set[str] = set()
    points = []
    for run, idx, offset in zip(runs, idxs, offsets, strict=True):
        name = run.name
        while name in names:
            name += "_"
        names.add(name)
        robot = scene.add_robot_objects(name, run.node_objects, offset, run.node_names)
        root = robot.path
        for rel, obj in _run_objects(run, trail_dots).items():
            scene.set_object(f"{root}/{rel}", obj)
        idx = _padded(idx, n_frames)
        for rel, poses in _run_poses(run, idx, trail_dots, trail_stride).items():
            tracks, first = pose_tracks(poses, frames)
            scene.set_transform(f"{root}/{rel}", first)
            if tracks:
                animations.append({
                    "path": f"{root}/{rel}",
                    "clip": {"fps": float(fps), "name": "default", "tracks": tracks},
                })
        if run.node_names:
            points.append(run.transforms[idx][:, :, :3, 3].reshape(-1, 3) + np.asarray(offset))
    if animations:
        scene.set_animation(animations, play=play, loop=loop)
    if camera and points:
        p = np.concatenate(points)
        lo, hi = p.min(axis=0), p.max(axis=0)
        extent = float(max(hi[0] - lo[0], hi[1] - lo[1]))
        target = ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, float(np.median(p[:, 2])))
        scene.frame_camera(target, distance=float(np.clip(0.9 + 0.9 * extent, 1.2, 8.0)))
    return scene


def animation_html(runs: Sequence[RecordedRun], title: str = "ismpc_edu run",
                   **kwargs: Any) -> str:
    """A self-contained page (viewer + animation controls open) replaying ``runs``."""
    return recorded_scene(runs, **kwargs).static_html(title=title, open_controls=True)


def write_html(runs: Sequence[RecordedRun], path: str | Path, **kwargs: Any) -> Path:
    """Write :func:`animation_html` to ``path`` (what ``ismpc-edu simulate --html`` does)."""
    path = Path(path)
    path.write_text(animation_html(runs, **kwargs), encoding="utf-8")
    return path


def show_runs(runs: Sequence[RecordedRun], height: int = 420, **kwargs: Any) -> Any:
    """Display ``runs`` in a notebook as an embedded page (works offline and on nbviewer)."""
    from IPython.display import HTML

    return HTML(iframe_srcdoc(animation_html(runs, **kwargs), height))

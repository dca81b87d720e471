"""Teaching overlays for the MeshCat scene, as plain objects plus per-frame poses.

Every overlay is a *unit* object (a unit square, a unit arrow, a small sphere) created
once; its data (position, size, direction, magnitude) is carried by the node transform,
possibly with a scale. The same pose functions therefore drive the live view
(``set_transform``) and the recorded view (animation tracks), and a live update is only
a handful of transforms that the widget's throttle can coalesce.

Colours follow the paper's figures: footsteps / ZMP-constraint boxes grey-blue, current
ZMP bounds yellow, restricted bounds orange, measured ZMP red, CoM green, push magenta.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.viz.meshcat_geometry import (
    Y_TO_Z,
    Json,
    box_geometry,
    buffer_geometry,
    cylinder_geometry,
    material,
    scene_object,
    sphere_geometry,
)

#: Height above the ground at which flat overlays are drawn (avoids z-fighting).
GROUND_EPS = 0.002

COLORS: dict[str, tuple[float, float, float, float]] = {
    "footstep": (0.35, 0.55, 0.85, 0.30),
    "footstep_edge": (0.15, 0.30, 0.65, 1.0),
    "zmp_bounds": (0.95, 0.80, 0.10, 1.0),
    "zmp_restricted": (1.00, 0.45, 0.05, 1.0),
    "zmp": (0.90, 0.10, 0.10, 1.0),
    "com": (0.10, 0.70, 0.25, 1.0),
    "push": (0.85, 0.10, 0.75, 1.0),
    "terrain": (0.60, 0.55, 0.50, 1.0),
    "trail": (0.20, 0.20, 0.20, 1.0),
}


@dataclass(frozen=True)
class Rect:
    """A ground rectangle: a footstep's ZMP-constraint box or the ZMP bounds.

    Attributes
    ----------
    x, y : float
        Centre in the world frame [m].
    length, width : float
        Size along the rectangle's own x (forward) and y axes [m].
    yaw : float
        Heading [rad].
    z : float
        Height of the supporting ground [m].
    """

    x: float
    y: float
    length: float
    width: float
    yaw: float = 0.0
    z: float = 0.0


@dataclass(frozen=True)
class TerrainBox:
    """A box of terrain (a ramp segment or a step) with its pose in the world.

    Attributes
    ----------
    size : tuple of float
        Edge lengths along the box axes [m].
    transform : numpy.ndarray
        4x4 world pose of the box centre.
    """

    size: tuple[float, float, float]
    transform: np.ndarray = field(default_factory=lambda: np.eye(4))

    @staticmethod
    def ramp(
        x_start: float,
        length: float,
        width: float,
        slope_deg: float,
        thickness: float = 0.02,
        y: float = 0.0,
        z_start: float = 0.0,
    ) -> TerrainBox:
        """A ramp rising along +x from ``(x_start, y, z_start)`` with the given slope.

        The box's top face starts at ``z_start`` and climbs ``length * tan(slope)``.
        """
        a = np.deg2rad(slope_deg)
        c, s = np.cos(a), np.sin(a)
        run = length * c
        centre_top = np.array([x_start + run / 2, y, z_start + length * s / 2])
        normal = np.array([-s, 0.0, c])
        T = np.eye(4)
        T[:3, :3] = [[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]]
        T[:3, 3] = centre_top - normal * thickness / 2
        return TerrainBox((float(length), float(width), float(thickness)), T)


def translation(p: Sequence[float]) -> np.ndarray:
    """4x4 translation."""
    T = np.eye(4)
    T[:3, 3] = np.asarray(p, dtype=float)[:3]
    return T


def rect_pose(rect: Rect) -> np.ndarray:
    """Pose of the unit square (side 1, centred) that draws ``rect``: T R_z diag(l, w, 1)."""
    c, s = np.cos(rect.yaw), np.sin(rect.yaw)
    T = np.eye(4)
    T[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag(
        [max(rect.length, 1e-6), max(rect.width, 1e-6), 1.0]
    )
    T[:3, 3] = [rect.x, rect.y, rect.z + GROUND_EPS]
    return T


def unit_square_outline(rgba: Sequence[float], key: str | None = None) -> Json:
    """A closed unit-square outline (``LineLoop``) in the xy plane, centred."""
    v = np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]], float)
    return scene_object(
        buffer_geometry(v, key=key),
        material(rgba, "LineBasicMaterial", key=key, linewidth=2),
        kind="LineLoop",
        key=key,
    )


def unit_square_fill(rgba: Sequence[float], key: str | None = None) -> Json:
    """A thin translucent unit plate (1 x 1 x 1 mm) in the xy plane, centred."""
    return scene_object(box_geometry((1.0, 1.0, 0.001), key), material(rgba, key=key), key=key)


def sphere_object(radius: float, rgba: Sequence[float], key: str | None = None) -> Json:
    """A small sphere marker."""
    return scene_object(sphere_geometry(radius, 12, key), material(rgba, key=key), key=key)


def footstep_objects(rects: Sequence[Rect], key: str = "footsteps") -> dict[str, Json]:
    """Static footstep boxes: a translucent plate plus an outline for each rectangle.

    Returns ``{relative path: object}``; the rectangle poses are baked into the objects'
    intrinsic matrices, so no transform is needed.
    """
    out: dict[str, Json] = {}
    for i, r in enumerate(rects):
        pose = rect_pose(r)
        fill = unit_square_fill(COLORS["footstep"], key=f"{key}/{i}/fill")
        fill["object"]["matrix"] = pose.T.reshape(-1).tolist()
        edge = unit_square_outline(COLORS["footstep_edge"], key=f"{key}/{i}/edge")
        edge["object"]["matrix"] = pose.T.reshape(-1).tolist()
        out[f"{i}/fill"] = fill
        out[f"{i}/edge"] = edge
    return out


def terrain_objects(boxes: Sequence[TerrainBox], key: str = "terrain") -> dict[str, Json]:
    """Static terrain boxes (ramps, steps) with their poses baked in."""
    out: dict[str, Json] = {}
    for i, b in enumerate(boxes):
        obj = scene_object(
            box_geometry(b.size, f"{key}/{i}"),
            material(COLORS["terrain"], key=f"{key}/{i}"),
            np.asarray(b.transform, dtype=float),
            key=f"{key}/{i}",
        )
        out[str(i)] = obj
    return out


def com_objects(radius: float = 0.02) -> dict[str, Json]:
    """CoM sphere, its ground projection (a flat disc) and a unit vertical drop line."""
    disc = scene_object(
        cylinder_geometry(radius, radius, 0.002, 24, "com/ground"),
        material(COLORS["com"], key="com/ground"),
        Y_TO_Z,
        key="com/ground",
    )
    line = scene_object(
        buffer_geometry(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), key="com/drop"),
        material(COLORS["com"], "LineBasicMaterial", key="com/drop"),
        kind="Line",
        key="com/drop",
    )
    return {
        "sphere": sphere_object(radius, COLORS["com"], key="com/sphere"),
        "ground": disc,
        "drop": line,
    }


def com_poses(com: Sequence[float], ground_z: float = 0.0) -> dict[str, np.ndarray]:
    """Poses of the CoM overlay: sphere at the CoM, disc below it, drop line between."""
    c = np.asarray(com, dtype=float)
    drop = translation([c[0], c[1], ground_z])
    drop[2, 2] = max(c[2] - ground_z, 1e-6)
    return {
        "sphere": translation(c),
        "ground": translation([c[0], c[1], ground_z + GROUND_EPS]),
        "drop": drop,
    }


def zmp_pose(zmp: Sequence[float], ground_z: float = 0.0) -> np.ndarray:
    """Pose of the measured-ZMP marker (a 2-vector lies on ``ground_z``)."""
    p = np.asarray(zmp, dtype=float)
    z = p[2] if p.size > 2 else ground_z
    return translation([p[0], p[1], z + GROUND_EPS])


def arrow_objects(rgba: Sequence[float] = COLORS["push"], key: str = "push") -> dict[str, Json]:
    """A unit arrow along +x whose *tip* is at the origin (shaft 0.8, head 0.2).

    Scaled along x by the arrow length; the shaft and head radii are absolute.
    """
    y_to_x = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # R_z(-90 deg)
    shaft_tf = np.eye(4)
    shaft_tf[:3, :3] = y_to_x
    shaft_tf[0, 3] = -0.6  # shaft spans x in [-1.0, -0.2]
    head_tf = shaft_tf.copy()
    head_tf[0, 3] = -0.1  # head spans x in [-0.2, 0], tip (three.js +y) at the origin
    return {
        "shaft": scene_object(
            cylinder_geometry(0.008, 0.008, 0.8, 12, f"{key}/shaft"),
            material(rgba, key=f"{key}/shaft"),
            shaft_tf,
            key=f"{key}/shaft",
        ),
        "head": scene_object(
            cylinder_geometry(0.0, 0.022, 0.2, 16, f"{key}/head"),
            material(rgba, key=f"{key}/head"),
            head_tf,
            key=f"{key}/head",
        ),
    }


def rotation_from_x(direction: np.ndarray) -> np.ndarray:
    """A rotation matrix whose first column is the unit vector ``direction``."""
    u = direction / np.linalg.norm(direction)
    helper = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    v = np.cross(helper, u)
    v /= np.linalg.norm(v)
    w = np.cross(u, v)
    return np.column_stack([u, v, w])


def arrow_pose(
    point: Sequence[float], force: Sequence[float], scale: float = 0.01
) -> np.ndarray:
    """Pose of the push arrow: tip at ``point``, pointing along ``force``.

    Parameters
    ----------
    point : array_like
        Application point (world) [m].
    force : array_like
        Force vector [N]; the arrow length is ``scale * |force|`` [m]. A zero force
        shrinks the arrow to nothing (scale 1e-6, so the viewer's matrix decomposition
        stays finite).
    scale : float
        Metres of arrow per newton.
    """
    f = np.asarray(force, dtype=float)
    mag = float(np.linalg.norm(f))
    T = translation(point)
    if mag < 1e-9:
        T[:3, :3] = np.eye(3) * 1e-6
        return T
    T[:3, :3] = rotation_from_x(f) @ np.diag([scale * mag, 1.0, 1.0])
    return T


def segment_object(rgba: Sequence[float], key: str = "segment") -> Json:
    """A unit line segment from the origin to (1, 0, 0); :func:`segment_pose` puts it
    between two points, so moving it is a transform, not a new object."""
    return scene_object(
        buffer_geometry(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), key=key),
        material(rgba, "LineBasicMaterial", key=key),
        kind="Line",
        key=key,
    )


def segment_pose(start: Sequence[float], end: Sequence[float]) -> np.ndarray:
    """Pose of the unit segment of :func:`segment_object` drawn from ``start`` to ``end``:
    translation to ``start``, rotation of x onto ``end - start``, scale by its length
    along x (a zero-length segment shrinks to nothing, scale 1e-6)."""
    a = np.asarray(start, dtype=float)
    d = np.asarray(end, dtype=float) - a
    length = float(np.linalg.norm(d))
    T = translation(a)
    if length < 1e-9:
        T[:3, :3] = np.eye(3) * 1e-6
        return T
    T[:3, :3] = rotation_from_x(d) @ np.diag([length, 1.0, 1.0])
    return T


def trail_objects(n: int, rgba: Sequence[float], radius: float = 0.006, key: str = "trail"):
    """``n`` dots for a short trail; older dots are more transparent."""
    out: dict[str, Json] = {}
    for i in range(n):
        alpha = float(rgba[3]) * (1.0 - 0.8 * i / max(n - 1, 1))
        out[str(i)] = sphere_object(radius, (*rgba[:3], alpha), key=f"{key}/{i}")
    return out


def trail_poses(history: np.ndarray, n: int, stride: int = 1) -> dict[str, np.ndarray]:
    """Poses of a trail's ``n`` dots: dot ``i`` sits on sample ``-1 - i * stride``.

    ``history`` is an (m, 2) or (m, 3) array of past points, oldest first; while fewer
    than ``n`` samples exist, the missing dots sit on the oldest one.
    """
    h = np.asarray(history, dtype=float)
    if h.ndim != 2 or len(h) == 0 or h.shape[1] not in (2, 3):
        raise ParameterError(f"history (the trail's points) must be a non-empty (m, 2) or (m, 3) "
                             f"array, got shape {h.shape}")
    if h.shape[1] == 2:
        h = np.column_stack([h, np.full(len(h), GROUND_EPS)])
    out = {}
    for i in range(n):
        j = max(len(h) - 1 - i * stride, 0)
        out[str(i)] = translation(h[j])
    return out

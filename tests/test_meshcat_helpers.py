"""Shared helpers for the MeshCat tests: a small primitive-shape dartpy skeleton.

(No tests here; pytest imports this module from the tests folder.)
"""

from __future__ import annotations

import dartpy as dart
import numpy as np

#: A saturated orange no overlay or default scene element uses (browser test looks for it).
ROBOT_RGB = (1.0, 0.45, 0.0)


def pose(rpy: tuple[float, float, float], xyz: tuple[float, float, float]) -> np.ndarray:
    """A 4x4 pose from roll-pitch-yaw and a translation."""
    r, p, y = rpy
    cx, sx, cy, sy, cz, sz = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    R = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array(
        [[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]
    ) @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, xyz
    return T


def add_shape(body, shape, rgb, relative: np.ndarray | None = None, name: str | None = None):
    node = body.createShapeNode(shape)
    node.createVisualAspect().setColor(list(rgb))
    if relative is not None:
        node.setRelativeTransform(dart.math.Isometry3(relative))
    if name is not None:
        node.setName(name)
    return node


def make_bot(n_extra: int = 0, rgb=ROBOT_RGB) -> dart.dynamics.Skeleton:
    """A floating torso with a chain of revolute links carrying every primitive type.

    Shape nodes: box (torso), cylinder, capsule, sphere, ellipsoid, cone, plus
    ``n_extra`` boxes on extra links; all with non-trivial relative transforms.
    """
    sk = dart.dynamics.Skeleton("bot")
    _, torso = sk.createFreeJointAndBodyNodePair()
    add_shape(torso, dart.dynamics.BoxShape([0.10, 0.14, 0.20]), rgb, name="torso_box")
    joint, thigh = sk.createRevoluteJointAndBodyNodePair(torso)
    joint.setTransformFromParentBodyNode(dart.math.Isometry3(pose((0, 0, 0), (0, 0.05, -0.1))))
    add_shape(thigh, dart.dynamics.CylinderShape(0.025, 0.12), rgb,
              pose((0.2, 0.1, 0.3), (0.0, 0.0, -0.06)), "thigh_cyl")
    add_shape(thigh, dart.dynamics.CapsuleShape(0.02, 0.10), rgb,
              pose((0.0, 0.4, 0.0), (0.03, 0.0, -0.05)), "thigh_capsule")
    joint2, shin = sk.createRevoluteJointAndBodyNodePair(thigh)
    joint2.setTransformFromParentBodyNode(dart.math.Isometry3(pose((0, 0, 0), (0, 0, -0.12))))
    add_shape(shin, dart.dynamics.SphereShape(0.03), rgb, pose((0, 0, 0), (0, 0, -0.02)),
              "knee_sphere")
    add_shape(shin, dart.dynamics.EllipsoidShape([0.10, 0.04, 0.06]), rgb,
              pose((0.1, -0.2, 0.5), (0, 0, -0.07)), "shin_ellipsoid")
    add_shape(shin, dart.dynamics.ConeShape(0.03, 0.05), rgb,
              pose((0.3, 0, 0), (0, 0, -0.12)), "foot_cone")
    parent = shin
    for i in range(n_extra):
        j, link = sk.createRevoluteJointAndBodyNodePair(parent)
        j.setTransformFromParentBodyNode(dart.math.Isometry3(pose((0, 0, 0), (0, 0.02, -0.01))))
        add_shape(link, dart.dynamics.BoxShape([0.02, 0.02, 0.02]), rgb, name=f"extra_{i}")
        parent = link
    return sk


def set_pose(sk: dart.dynamics.Skeleton, t: float) -> None:
    """A deterministic, non-trivial configuration at 'time' t."""
    n = sk.getNumDofs()
    q = 0.3 * np.sin(1.3 * t + np.arange(n))
    q[3:6] = [0.05 * t, 0.02 * np.sin(t), 0.35]
    sk.setPositions(q)

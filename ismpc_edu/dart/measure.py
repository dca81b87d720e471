"""Measurements on the simulated NAO: ZMP from the contact forces, CoM, fall detection.

Measured ZMP
------------
DART reports, after each step, the contact points of the last collision check with the
constraint force solved at each point (``world.getLastCollisionResult().getContacts()``).
The force ``contact.force`` acts on ``contact.collisionObject1`` (its opposite on
``collisionObject2``); which object is the robot depends on the detector (with FCL it is
often the ground), so each contact is oriented by checking which side belongs to the robot.

With the forces ``f_i`` on the robot at points ``p_i``, the ZMP on the horizontal plane
``z = z0`` is the point about which the horizontal moments vanish:

.. math::

    x_z = \\frac{\\sum_i x_i f_{z,i} - \\sum_i (z_i - z_0) f_{x,i}}{\\sum_i f_{z,i}}, \\quad
    y_z = \\frac{\\sum_i y_i f_{z,i} - \\sum_i (z_i - z_0) f_{y,i}}{\\sum_i f_{z,i}}

with ``z0`` the force-weighted mean contact height (``z0 = 0`` on flat ground).
"""

from __future__ import annotations

from dataclasses import dataclass

import dartpy as dart
import numpy as np

__all__ = [
    "ContactMeasurement",
    "ContactSensor",
    "FallEvent",
    "FallDetector",
    "zmp_from_forces",
    "torso_tilt",
]


def zmp_from_forces(points: np.ndarray, forces: np.ndarray,
                    z0: float | None = None, min_fz: float = 1e-6) -> np.ndarray | None:
    """ZMP of a set of point contact forces on the plane ``z = z0``.

    Parameters
    ----------
    points, forces : ndarray, shape (n, 3)
        Contact points and the forces acting on the robot there (world frame).
    z0 : float, optional
        Height of the plane; default the ``f_z``-weighted mean contact height.
    min_fz : float
        Below this total vertical force (N) there is no ZMP (``None`` is returned).

    Returns
    -------
    ndarray of shape (3,) or None
        ``(x_z, y_z, z0)``.
    """
    if len(points) == 0:
        return None
    p = np.asarray(points, dtype=float)
    f = np.asarray(forces, dtype=float)
    fz = f[:, 2].sum()
    if fz < min_fz:
        return None
    if z0 is None:
        z0 = float(f[:, 2] @ p[:, 2] / fz)
    dz = p[:, 2] - z0
    x = (f[:, 2] @ p[:, 0] - f[:, 0] @ dz) / fz
    y = (f[:, 2] @ p[:, 1] - f[:, 1] @ dz) / fz
    return np.array([x, y, z0])


@dataclass(frozen=True)
class ContactMeasurement:
    """What the contact sensor sees after a physics step.

    Attributes
    ----------
    zmp : ndarray (3,) or None
        Measured ZMP ``(x, y, z0)``; ``None`` when the robot does not touch the ground.
    total_force : ndarray (3,)
        Sum of the contact forces on the robot, N.
    left_force, right_force : float
        Vertical force on the left / right sole, N.
    n_contacts : int
        Number of contact points.
    """

    zmp: np.ndarray | None
    total_force: np.ndarray
    left_force: float
    right_force: float
    n_contacts: int

    def in_contact(self, threshold: float = 2.0) -> tuple[bool, bool]:
        """``(left, right)`` soles carrying more than ``threshold`` N."""
        return self.left_force > threshold, self.right_force > threshold


class ContactSensor:
    """Reads the contact forces on one robot from the world's last collision result.

    Parameters
    ----------
    skel : dartpy.dynamics.Skeleton
        The robot.  Its collision shapes are registered at construction: build the sensor
        after the robot's shapes are final.
    left, right : str
        Names of the sole body nodes (their contacts are split per foot).
    """

    def __init__(self, skel: dart.dynamics.Skeleton, left: str = "l_sole",
                 right: str = "r_sole") -> None:
        self.skel = skel
        self._left, self._right = left, right
        self._acc: list[tuple[np.ndarray, np.ndarray, list[str]]] = []
        #: contact points and forces of the last :meth:`average` (None without contact)
        self.last_points: tuple[np.ndarray, np.ndarray] | None = None
        #: robot body names of :attr:`last_points`' rows
        self.last_names: list[str] = []
        self._register_shapes()

    def _register_shapes(self) -> None:
        """Map the robot's collision shapes (by wrapper identity) to their body names.

        pybind11 returns the same Python wrapper for the same C++ shape while one is alive,
        so holding the wrappers here makes the per-contact lookup an ``id()`` check.
        """
        self._shapes: dict[int, tuple[object, str]] = {}
        for i in range(self.skel.getNumBodyNodes()):
            bn = self.skel.getBodyNode(i)
            for k in range(bn.getNumShapeNodes()):
                sn = bn.getShapeNode(k)
                if sn.hasCollisionAspect():
                    shape = sn.getShape()
                    self._shapes[id(shape)] = (shape, bn.getName())

    def contacts(self, world: dart.simulation.World) -> tuple[np.ndarray, np.ndarray, list[str]]:
        """Contact points, forces on the robot and robot body names (one row per contact)."""
        pts, frc, names = [], [], []
        shapes = self._shapes
        for c in world.getLastCollisionResult().getContacts():
            h1 = shapes.get(id(c.collisionObject1.getShape()))
            h2 = shapes.get(id(c.collisionObject2.getShape()))
            if h1 is not None and h2 is None:
                f, b = np.asarray(c.force), h1[1]
            elif h2 is not None and h1 is None:
                f, b = -np.asarray(c.force), h2[1]
            else:
                continue
            pts.append(np.asarray(c.point))
            frc.append(f)
            names.append(b)
        if not pts:
            return np.zeros((0, 3)), np.zeros((0, 3)), []
        return np.array(pts), np.array(frc), names

    def _summarise(self, pts: np.ndarray, frc: np.ndarray, names: list[str], n_steps: int,
                   z0: float | None) -> ContactMeasurement:
        scale = 1.0 / max(n_steps, 1)
        is_l = np.array([n == self._left for n in names], dtype=bool)
        is_r = np.array([n == self._right for n in names], dtype=bool)
        fz = frc[:, 2] if len(frc) else np.zeros(0)
        total = frc.sum(axis=0) * scale if len(frc) else np.zeros(3)
        return ContactMeasurement(zmp=zmp_from_forces(pts, frc, z0=z0), total_force=total,
                                  left_force=float(fz[is_l].sum() * scale),
                                  right_force=float(fz[is_r].sum() * scale),
                                  n_contacts=int(round(len(pts) * scale)))

    def measure(self, world: dart.simulation.World, z0: float | None = None
                ) -> ContactMeasurement:
        """Instantaneous ZMP and per-foot vertical forces after the last ``world.step()``."""
        pts, frc, names = self.contacts(world)
        return self._summarise(pts, frc, names, 1, z0)

    def accumulate(self, world: dart.simulation.World) -> None:
        """Store the contacts of the last physics step (call after every ``world.step()``)."""
        pts, frc, names = self.contacts(world)
        self._acc.append((pts, frc, names))

    def average(self, z0: float | None = None) -> ContactMeasurement:
        """Measurement of the mean contact wrench over the accumulated steps, then reset.

        The ZMP of the mean wrench over a control period is what a force sensor filtered
        at the control rate reports.  It is much better behaved than the instantaneous one:
        in double support the split of the load between two rigid feet held by stiff
        servos is not unique, and the instantaneous ZMP can jump from foot to foot between
        physics steps, while the mean wrench over 10 ms follows the momentum change.
        """
        acc, self._acc = self._acc, []
        self.last_points = None
        self.last_names = []
        if not acc:
            return ContactMeasurement(None, np.zeros(3), 0.0, 0.0, 0)
        pts = np.vstack([a[0] for a in acc])
        frc = np.vstack([a[1] for a in acc])
        names = [n for a in acc for n in a[2]]
        if len(pts):
            self.last_points = (pts, frc)
            self.last_names = names
        return self._summarise(pts, frc, names, len(acc), z0)


def torso_tilt(skel: dart.dynamics.Skeleton, torso: str = "torso") -> float:
    """Angle (rad) between the torso's z axis and the world vertical."""
    r = skel.getBodyNode(torso).getWorldTransform().rotation()
    return float(np.arccos(np.clip(r[2, 2], -1.0, 1.0)))


@dataclass(frozen=True)
class FallEvent:
    """A detected fall: when, and why (``"tilt"`` or ``"com_height"``)."""

    time: float
    reason: str
    tilt: float
    com_height: float


class FallDetector:
    """Declares a fall when the torso tilts or the CoM drops too far.

    Parameters
    ----------
    skel : dartpy.dynamics.Skeleton
        The robot.
    max_tilt : float
        Torso tilt from the vertical above which the robot has fallen, rad (default 40 deg).
    min_com_height : float
        CoM height above the ground below which the robot has fallen, m.
    ground_height : callable, optional
        ``z_ground(x)`` (default flat ground, 0).
    """

    def __init__(self, skel: dart.dynamics.Skeleton, max_tilt: float = np.radians(40.0),
                 min_com_height: float = 0.17, ground_height=None) -> None:
        self.skel = skel
        self.max_tilt = max_tilt
        self.min_com_height = min_com_height
        self._ground = ground_height or (lambda x: 0.0)
        self.event: FallEvent | None = None

    def check(self, t: float) -> FallEvent | None:
        """The first fall event so far (it is latched), or ``None``."""
        if self.event is not None:
            return self.event
        com = self.skel.getCOM()
        h = float(com[2] - self._ground(com[0]))
        tilt = torso_tilt(self.skel)
        if tilt > self.max_tilt:
            self.event = FallEvent(t, "tilt", tilt, h)
        elif h < self.min_com_height:
            self.event = FallEvent(t, "com_height", tilt, h)
        return self.event

"""The DART world: physics options, flat ground and ramp terrain.

Time step and collision detector
--------------------------------
Chosen from :func:`ismpc_edu.bench.dart.benchmark_physics` (``python -m ismpc_edu.bench.dart``):
the NAO walks the 6-step demo under the 100 Hz kinematic controller for each option, and
the wall-clock rate and the contact quality (CoM error, measured-vs-LIP ZMP in double and
single support) are measured.  Figures on this project's 2-core machine are in
``robots/README.md`` ("Physics").  The default is ``dt = 2 ms`` with DART's own collision
detector (``"dart"``): all four detectors walk, and at 0.5-2 ms they agree to a fraction of
a millimetre; at 2 ms the ``"dart"`` detector keeps the double-support ZMP error of 1 ms
(2.5 vs 2.35 mm RMS, FCL: 4.1 mm) at 1.6 times the speed (8.6 vs 5.5 times real time,
controller included), while 5 ms starts to degrade (6 mm).  Static standing is useless as a
benchmark: every option keeps a standing robot still.

Terrain
-------
:class:`RampTerrain` is a sequence of contiguous ramps along ``x`` (each a thin box rotated
about ``y``) between a flat start and a flat end; its profile ``z(x)`` and slope are available
to planners (:meth:`RampTerrain.height`, :meth:`RampTerrain.slope`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import dartpy as dart
import numpy as np

from ismpc_edu.core.exceptions import ParameterError, check_range

__all__ = [
    "PhysicsOptions",
    "RampTerrain",
    "make_world",
    "make_collision_detector",
    "flat_ground",
    "ramp_skeleton",
]

_DETECTORS = {
    "fcl": "FCLCollisionDetector",
    "dart": "DARTCollisionDetector",
    "bullet": "BulletCollisionDetector",
    "ode": "OdeCollisionDetector",
}


@dataclass(frozen=True)
class PhysicsOptions:
    """Physics settings of the DART world.

    Attributes
    ----------
    time_step : float
        Physics time step, s (the 100 Hz controller holds its commands over
        ``0.01 / time_step`` steps).
    collision_detector : str
        ``"dart"``, ``"fcl"``, ``"bullet"`` or ``"ode"``.
    friction : float
        Coulomb friction coefficient of the ground (DART combines the two bodies'
        coefficients with ``min``; the robot's soles keep DART's default 1.0).
    gravity : float
        Gravity acceleration, m/s^2.
    """

    time_step: float = 0.002
    collision_detector: str = "dart"
    friction: float = 1.0
    gravity: float = 9.81

    def __post_init__(self) -> None:
        check_range("time_step", self.time_step, 0.0, 0.01, low_open=True, unit="s")
        if self.collision_detector not in _DETECTORS:
            raise ParameterError(f"collision_detector must be one of {sorted(_DETECTORS)}, "
                                 f"got {self.collision_detector!r}")


def make_collision_detector(name: str) -> dart.collision.CollisionDetector:
    """Instantiate a DART collision detector by short name (``dart``, ``fcl``, ...)."""
    if name not in _DETECTORS:
        raise ParameterError(f"collision_detector must be one of {sorted(_DETECTORS)}, "
                             f"got {name!r}")
    cls = getattr(dart.collision, _DETECTORS[name])
    return cls()


@dataclass(frozen=True)
class RampTerrain:
    """A sequence of contiguous ramps along ``x``.

    Attributes
    ----------
    slopes_deg : tuple of float
        Slope of each ramp, degrees (positive = uphill when walking towards ``+x``).
    lengths : tuple of float
        Horizontal length of each ramp, m (same length as ``slopes_deg``).
    x_start : float
        Where the first ramp starts; the ground is flat (``z = 0``) before it and flat at
        the final height after the last ramp.
    width : float
        Width (along ``y``) of the terrain, m.
    thickness : float
        Thickness of the boxes, m.
    """

    slopes_deg: tuple[float, ...] = (1.6, -1.6, 1.6, -1.6)
    lengths: tuple[float, ...] = (0.4, 0.4, 0.4, 0.4)
    x_start: float = 0.25
    width: float = 1.2
    thickness: float = 0.05
    _knots: tuple[tuple[float, float], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.slopes_deg) != len(self.lengths):
            raise ParameterError(f"slopes_deg and lengths must have the same length, got "
                                 f"{len(self.slopes_deg)} slopes_deg {tuple(self.slopes_deg)} "
                                 f"and {len(self.lengths)} lengths {tuple(self.lengths)}")
        for i, (s, L) in enumerate(zip(self.slopes_deg, self.lengths, strict=True)):
            check_range(f"slopes_deg[{i}]", s, -30.0, 30.0, low_open=True, high_open=True,
                        unit="deg")
            check_range(f"lengths[{i}]", L, 0.0, None, low_open=True, unit="m")
        knots = [(self.x_start, 0.0)]
        for s, L in zip(self.slopes_deg, self.lengths, strict=True):
            x0, z0 = knots[-1]
            knots.append((x0 + L, z0 + L * math.tan(math.radians(s))))
        object.__setattr__(self, "_knots", tuple(knots))

    @property
    def knots(self) -> np.ndarray:
        """Profile break points ``(x, z)``, shape ``(n_ramps + 1, 2)``."""
        return np.array(self._knots)

    def height(self, x: float | np.ndarray) -> float | np.ndarray:
        """Terrain height ``z(x)`` (flat before the first and after the last ramp)."""
        k = self.knots
        return np.interp(x, k[:, 0], k[:, 1])

    def slope(self, x: float | np.ndarray) -> float | np.ndarray:
        """Terrain slope angle at ``x``, rad (0 on the flat parts)."""
        k = self.knots
        ang = np.radians(np.asarray(self.slopes_deg, dtype=float))
        idx = np.searchsorted(k[:, 0], x, side="right") - 1
        inside = (idx >= 0) & (idx < len(ang))
        out = np.where(inside, ang[np.clip(idx, 0, len(ang) - 1)], 0.0)
        return float(out) if np.ndim(out) == 0 else out


    def sole_placement(self, x: float, heel: float = -0.05, toe: float = 0.09
                       ) -> tuple[float, float]:
        """Height and slope angle of a flat sole resting on the profile.

        The sole frame is at ``x``; the sole spans ``[x + heel, x + toe]``.  The sole rests on
        the upper convex hull of the profile over that span: on a valley (concave kink) the
        hull is the chord from heel to toe (the sole rests on both ends); on a ridge (convex
        kink) it rests flush on the longer of the two ramps, the other part in the air.
        Resting on a single ramp, this is that ramp's height and slope.

        Returns
        -------
        z, angle : float
            Height of the sole frame origin and slope angle of the sole (rad, positive
            uphill along ``+x``; the footstep pitch is ``-angle``).
        """
        xa, xb = x + heel, x + toe
        k = self.knots
        inner = k[(k[:, 0] > xa) & (k[:, 0] < xb)]
        pts = [(xa, float(self.height(xa)))] + [tuple(p) for p in inner]
        pts.append((xb, float(self.height(xb))))
        hull: list[tuple[float, float]] = []
        for p in pts:  # upper hull (monotone chain, x increasing)
            while len(hull) >= 2:
                (x1, z1), (x2, z2) = hull[-2], hull[-1]
                if (x2 - x1) * (p[1] - z1) - (z2 - z1) * (p[0] - x1) >= 0:
                    hull.pop()
                else:
                    break
            hull.append(p)
        segs = list(zip(hull[:-1], hull[1:], strict=True))
        (x1, z1), (x2, z2) = max(segs, key=lambda s: s[1][0] - s[0][0])
        slope = (z2 - z1) / (x2 - x1)
        return z1 + slope * (x - x1), math.atan(slope)


def _add_box(body: dart.dynamics.BodyNode, size: np.ndarray, tf: dart.math.Isometry3,
             rgba: tuple[float, float, float, float], friction: float) -> None:
    sn = body.createShapeNode(dart.dynamics.BoxShape(size))
    sn.setRelativeTransform(tf)
    sn.createVisualAspect().setRGBA(np.array(rgba))
    sn.createCollisionAspect()
    sn.createDynamicsAspect().setFrictionCoeff(friction)


def flat_ground(length: float = 12.0, width: float = 4.0, thickness: float = 0.1,
                friction: float = 1.0, name: str = "ground") -> dart.dynamics.Skeleton:
    """A fixed flat box whose top face is the plane ``z = 0``, centred at the origin."""
    skel = dart.dynamics.Skeleton(name)
    _, body = skel.createWeldJointAndBodyNodePair()
    tf = dart.math.Isometry3()
    tf.set_translation(np.array([0.0, 0.0, -thickness / 2]))
    _add_box(body, np.array([length, width, thickness]), tf, (0.75, 0.75, 0.72, 1.0), friction)
    return skel


def ramp_skeleton(terrain: RampTerrain, before: float = 3.0, after: float = 3.0,
                  friction: float = 1.0, name: str = "ramps") -> dart.dynamics.Skeleton:
    """A fixed skeleton whose top surface follows ``terrain.height``.

    The flat start (``before`` m long, ending at ``x_start``), each ramp, and the flat end
    (``after`` m long) are boxes of ``terrain.thickness`` whose top faces join exactly at the
    profile's break points (the boxes overlap or leave a sliver below the surface only).
    """
    skel = dart.dynamics.Skeleton(name)
    _, body = skel.createWeldJointAndBodyNodePair()
    k = terrain.knots
    pts = [(k[0, 0] - before, 0.0)] + [tuple(p) for p in k] + [(k[-1, 0] + after, k[-1, 1])]
    shades = [(0.72, 0.72, 0.68, 1.0), (0.62, 0.66, 0.72, 1.0)]
    for i in range(len(pts) - 1):
        (x0, z0), (x1, z1) = pts[i], pts[i + 1]
        ang = math.atan2(z1 - z0, x1 - x0)
        seg = math.hypot(x1 - x0, z1 - z0)
        normal = np.array([-math.sin(ang), 0.0, math.cos(ang)])
        centre = np.array([(x0 + x1) / 2, 0.0, (z0 + z1) / 2]) - normal * terrain.thickness / 2
        tf = dart.math.Isometry3()
        c, s = math.cos(-ang), math.sin(-ang)
        tf.set_rotation(np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]))
        tf.set_translation(centre)
        size = np.array([seg, terrain.width, terrain.thickness])
        _add_box(body, size, tf, shades[i % 2], friction)
    return skel


def make_world(terrain: RampTerrain | None = None,
               physics: PhysicsOptions | None = None) -> dart.simulation.World:
    """A DART world with gravity, the chosen collision detector and the ground or ramps.

    Parameters
    ----------
    terrain : RampTerrain, optional
        Ramps to walk on; ``None`` for flat ground.
    physics : PhysicsOptions, optional
        Time step, collision detector, friction, gravity.

    Returns
    -------
    dartpy.simulation.World
        The world, without the robot (add it with ``world.addSkeleton``).
    """
    ph = physics or PhysicsOptions()
    world = dart.simulation.World()
    world.setGravity(np.array([0.0, 0.0, -ph.gravity]))
    world.setTimeStep(ph.time_step)
    world.getConstraintSolver().setCollisionDetector(
        make_collision_detector(ph.collision_detector))
    if terrain is None:
        world.addSkeleton(flat_ground(friction=ph.friction))
    else:
        world.addSkeleton(ramp_skeleton(terrain, friction=ph.friction))
    return world

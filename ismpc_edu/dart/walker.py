"""Full-body walking in DART: the NAO tracks a CoM reference and a footstep plan.

:class:`DartWalker` owns the world, the robot, the kinematic controller and the sensors.  Its
:meth:`DartWalker.tick` is called at the control rate (100 Hz) with the desired horizontal
CoM position and velocity; it builds the whole-body targets (CoM at the walking height above
the terrain, the feet from the plan with swing trajectories, the torso upright), commands
the leg joints, advances the physics by one control period (applying an optional external
force at the torso) and returns what the robot's sensors saw: measured CoM, measured ZMP
(mean contact wrench over the period), contact state and the fall flag.

It knows nothing of IS-MPC: :func:`lip_com_reference` makes a hand-made, LIP-consistent CoM
reference from the plan for demos and tests, and :mod:`ismpc_edu.dart.simulate_dart` drives
the walker with the IS-MPC controller.

Walking height
--------------
With straight legs and the arms down the model's CoM is 0.278 m above the soles (0.298 m with
the arms forward), so the paper's 0.33 m is out of reach.  The default walking height is
``DEFAULT_WALKING_HEIGHT = 0.26`` m: knees bent about 56 deg in the stance, which leaves the
stance leg room to reach the footsteps (hip to ankle 0.178 m of the 0.203 m straight-leg
length) without coming near the straight-knee singularity, while keeping the LIP frequency
``eta = sqrt(g / 0.26) = 6.14 1/s`` close to the paper's (5.45 1/s at 0.33 m).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.dart.frame import SupportFrame
from ismpc_edu.dart.geometry import rpy_matrix
from ismpc_edu.dart.kinematic import (
    FootTarget,
    KinematicController,
    KinematicGains,
    KinematicOutput,
    WholeBodyTarget,
)
from ismpc_edu.dart.measure import ContactMeasurement, ContactSensor, FallDetector, FallEvent
from ismpc_edu.dart.model import StandingPosture, load_nao, set_standing_posture
from ismpc_edu.dart.nao_description import HIP_OFFSET_Z
from ismpc_edu.dart.plan import Footstep, WalkPlan
from ismpc_edu.dart.swing import SwingTrajectory
from ismpc_edu.dart.world import PhysicsOptions, RampTerrain, make_world

__all__ = ["DEFAULT_WALKING_HEIGHT", "PUSH_POINTS", "WalkerTick", "DartWalker",
           "lip_com_reference"]

DEFAULT_WALKING_HEIGHT = 0.26

#: Where a push can act (all on the torso body): ``"com"`` the torso point at the
#: whole-body CoM, ``"torso_com"`` the torso's own CoM (about 9 cm higher), ``"pelvis"``
#: the midpoint of the two hip joints (torso frame ``(0, 0, -0.085)``, about 2 cm below the
#: whole-body CoM at the walking height).
PUSH_POINTS = ("com", "torso_com", "pelvis")


@dataclass(frozen=True)
class WalkerTick:
    """What one control tick returns (all world frame).

    Attributes
    ----------
    t : float
        Time at the end of the tick, s.
    com, com_velocity : ndarray (3,)
        Measured CoM position and velocity.
    zmp : ndarray (3,) or None
        Measured ZMP (mean contact wrench over the tick); ``None`` without contact.
    contact : tuple of bool
        ``(left, right)`` soles loaded (> 2 N on average over the tick).
    fell : bool
        A fall has been detected (latched); ``fall`` holds the event.
    kinematics : KinematicOutput
        Commanded joint velocities and task errors of the tick.
    """

    t: float
    com: np.ndarray
    com_velocity: np.ndarray
    zmp: np.ndarray | None
    contact: tuple[bool, bool]
    fell: bool
    fall: FallEvent | None
    measurement: ContactMeasurement
    kinematics: KinematicOutput
    q: np.ndarray = field(repr=False)
    dq: np.ndarray = field(repr=False)
    zmp_points: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)


class DartWalker:
    """The NAO in a DART world, walking a :class:`WalkPlan` under a CoM reference.

    Parameters
    ----------
    plan : WalkPlan
        Feet and timing (footstep heights and pitches should follow the terrain).
    walking_height : float
        CoM height above the terrain, m.
    terrain : RampTerrain, optional
        Ramps (``None`` = flat ground).
    physics : PhysicsOptions, optional
        Physics time step and collision detector.
    gains : KinematicGains, optional
        Kinematic controller gains.
    control_dt : float
        Control period, s (must be a multiple of the physics time step).
    com_x_offset : float
        Initial CoM x position relative to the feet (sole-frame origins), m.
    mode : str
        Kinematic controller mode: ``"ramp"`` (joint velocities ramped over the tick towards
        end-of-tick references, the default) or ``"hold"`` (zero-order hold), see
        :mod:`ismpc_edu.dart.kinematic`.
    push_point : str
        Where an ``external_force`` acts on the torso: one of :data:`PUSH_POINTS` (see
        :meth:`push_offset`).
    """

    def __init__(self, plan: WalkPlan, walking_height: float = DEFAULT_WALKING_HEIGHT,
                 terrain: RampTerrain | None = None, physics: PhysicsOptions | None = None,
                 gains: KinematicGains | None = None, control_dt: float = 0.01,
                 com_x_offset: float = 0.0, mode: str = "ramp",
                 push_point: str = "com") -> None:
        if push_point not in PUSH_POINTS:
            raise ParameterError(f"push_point must be one of {PUSH_POINTS}, got {push_point!r}")
        self.push_point = push_point
        self.plan = plan
        self.height = walking_height
        self.terrain = terrain
        self.physics = physics or PhysicsOptions()
        self.control_dt = control_dt
        self.substeps = int(round(control_dt / self.physics.time_step))
        if self.substeps < 1 or abs(self.substeps * self.physics.time_step - control_dt) > 1e-9:
            raise ParameterError(
                f"control_dt = {control_dt:g} s must be a multiple of the DART physics time "
                f"step {self.physics.time_step:g} s")
        self.world = make_world(terrain, self.physics)
        self.skel = load_nao()
        lz, rz = plan.left_start.position[2], plan.right_start.position[2]
        ground0 = 0.5 * (lz + rz)
        sep = plan.left_start.position[1] - plan.right_start.position[1]
        err = set_standing_posture(self.skel, StandingPosture(walking_height, sep, com_x_offset),
                                   ground_height=ground0)
        if err > 1e-5:
            raise ParameterError(
                f"com_height (walking height) {walking_height:g} m with the feet {sep:g} m "
                f"apart (step_width) is not reachable by the NAO legs (IK residual "
                f"{err:.2g} m)")
        self._shift_to(plan)
        self.world.addSkeleton(self.skel)
        self.controller = KinematicController(self.skel, control_dt, gains, mode)
        self.sensor = ContactSensor(self.skel)
        ground = terrain.height if terrain is not None else None  # the referee's
        self.fall_detector = FallDetector(self.skel, ground_height=ground)
        self._torso = self.skel.getBodyNode("torso")
        self._torso_com = np.array(self._torso.getLocalCOM())
        self._swing: dict[int, SwingTrajectory] = {}
        self.total_mass = float(self.skel.getMass())
        self.com0 = np.array(self.skel.getCOM())
        #: plan coordinates = world coordinates (this walker reads the terrain)
        self.frame = SupportFrame(np.zeros(3), np.zeros(2), 0.0)
        self.touchdowns: list[dict] = []

    def _shift_to(self, plan: WalkPlan) -> None:
        """Translate the standing robot so its feet are on the plan's initial footsteps."""
        mid = 0.5 * (np.array(plan.left_start.position) + np.array(plan.right_start.position))
        q = self.skel.getPositions()
        lsole = np.array(self.skel.getBodyNode("l_sole").getWorldTransform().translation())
        rsole = np.array(self.skel.getBodyNode("r_sole").getWorldTransform().translation())
        q[3:6] += mid - 0.5 * (lsole + rsole)
        self.skel.setPositions(q)

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return float(self.world.getTime())

    def push_offset(self, point: str | None = None) -> np.ndarray:
        """Point of the torso (torso frame) where a push at ``point`` (default
        ``push_point``) is applied.

        ``"com"``: the point of the torso at the whole-body CoM, so a force ``F`` is exactly
        the paper's disturbance ``w = F / m`` of Eq. (9), with no extra moment about the
        CoM.  ``"torso_com"``: the torso's own CoM, about 0.09 m higher, whose moment
        shifts the ZMP by ``(z_c + 0.09) w / g`` instead of ``z_c w / g`` (35 % more).
        ``"pelvis"``: between the hip joints, a little below the whole-body CoM.
        """
        point = point or self.push_point
        if point == "torso_com":
            return self._torso_com
        if point == "pelvis":
            return np.array([0.0, 0.0, HIP_OFFSET_Z])
        tf = self._torso.getWorldTransform()
        com = np.array(self.skel.getCOM())
        return np.array(tf.rotation()).T @ (com - np.array(tf.translation()))

    def ground_height(self, x: float) -> float:
        """Terrain height under ``x``."""
        return float(self.terrain.height(x)) if self.terrain is not None else 0.0

    def _swing_traj(self, j: int) -> SwingTrajectory:
        if j not in self._swing:
            step = self.plan.steps[j]
            left, right = self.plan.feet_before(j)
            start = left if step.side == "L" else right
            t0, t1 = self.plan.times[j]
            self._swing[j] = SwingTrajectory(start.pose, step.pose, float(t0), float(t1),
                                             self.plan.swing_height)
        return self._swing[j]

    def foot_targets(self, t: float) -> tuple[FootTarget, FootTarget]:
        """Desired left and right sole targets at time ``t``."""
        ph = self.plan.phase(t)
        if ph.swing is None:
            left, right = self.plan.feet_before(ph.step + 1)
            return _still(left), _still(right)
        left, right = self.plan.feet_before(ph.step)
        s = self._swing_traj(ph.step).sample(t)
        moving = FootTarget(s.position, s.rotation, s.velocity, s.angular_velocity)
        return (moving, _still(right)) if ph.swing == "L" else (_still(left), moving)

    def tick(self, com_xy: np.ndarray, com_vxy: np.ndarray,
             external_force: np.ndarray | None = None,
             com_z: float | None = None, com_vz: float = 0.0,
             pushes=()) -> WalkerTick:
        """One control period: targets, joint commands, physics, measurements.

        Parameters
        ----------
        com_xy, com_vxy : array-like (2,)
            Desired horizontal CoM position and velocity at the *end* of the tick
            (``t + control_dt``; at its start in ``"hold"`` mode).
        external_force : array-like (3,), optional
            Force applied to the torso during the whole period (e.g. a push), N, at the
            point chosen by ``push_point``.
        com_z, com_vz : float, optional
            Desired CoM height and vertical velocity; default ``walking_height`` above the
            terrain under the desired CoM.
        pushes : sequence of (force (3,), point str)
            Further forces during the whole period, each at one of :data:`PUSH_POINTS`.

        Returns
        -------
        WalkerTick
        """
        t = self.time
        # ramp mode: references at the end of the tick; hold mode: at its start
        t_ref = t + self.control_dt if self.controller.mode == "ramp" else t
        cx, cy = float(com_xy[0]), float(com_xy[1])
        vx, vy = float(com_vxy[0]), float(com_vxy[1])
        if com_z is None:
            com_z = self.height + self.ground_height(cx)
            if self.terrain is not None:
                com_vz = float(np.tan(self.terrain.slope(cx))) * vx
        left, right = self.foot_targets(t_ref)
        target = WholeBodyTarget(np.array([cx, cy, com_z]), np.array([vx, vy, com_vz]),
                                 left, right)
        return self._advance(target, external_force, pushes)

    def _advance(self, target: WholeBodyTarget, external_force, pushes) -> WalkerTick:
        """Joint commands for ``target`` (torso upright, yaw between the feet), the physics
        over one control period with the pushes, and the measurements."""
        yaw = 0.5 * (_yaw(target.left.rotation) + _yaw(target.right.rotation))
        target.torso_rotation = rpy_matrix(0.0, 0.0, yaw)
        kin = self.controller.compute(target)
        applied = [(np.asarray(f, dtype=float), self.push_offset(p)) for f, p in pushes]
        if external_force is not None:
            applied.append((np.asarray(external_force, dtype=float), self.push_offset()))
        for i in range(self.substeps):
            self.controller.apply_substep(i, self.substeps)
            for j, (f, offset) in enumerate(applied):
                if j == 0:  # the first replaces last step's force, the others add to it
                    self._torso.setExtForce(f, offset, False, True)
                else:
                    self._torso.addExtForce(f, offset, False, True)
            self.world.step(False)
            self.sensor.accumulate(self.world)
        if applied:
            self._torso.clearExternalForces()
        com = np.array(self.skel.getCOM())
        z0 = None if self.terrain is not None else 0.0
        meas = self.sensor.average(z0=z0)
        fall = self.fall_detector.check(self.time)
        return WalkerTick(self.time, com, np.array(self.skel.getCOMLinearVelocity()), meas.zmp,
                          meas.in_contact(), fall is not None, fall, meas, kin,
                          self.skel.getPositions(), self.skel.getVelocities(),
                          self.sensor.last_points)


    def in_plan(self, tick: WalkerTick) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """CoM, CoM velocity and ZMP of ``tick`` in plan coordinates (here: the world)."""
        return tick.com, tick.com_velocity, tick.zmp


def _still(f: Footstep) -> FootTarget:
    p = f.pose
    return FootTarget(p.position, p.rotation)


def _yaw(r: np.ndarray) -> float:
    return float(np.arctan2(r[1, 0], r[0, 0]))


def lip_com_reference(plan: WalkPlan, height: float, dt: float = 0.01,
                      t_end: float | None = None, com0: np.ndarray | None = None,
                      gravity: float = 9.81) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A hand-made CoM reference for demos: the bounded LIP response to a ZMP reference.

    The ZMP follows :meth:`WalkPlan.zmp_reference` (support foot in single support, linear
    between the feet in double support).  With ``eta = sqrt(g / height)``, the unstable
    component is the bounded solution ``x_u(t) = eta int_t^inf exp(-eta (s - t)) x_z(s) ds``
    (ZMP held after ``t_end``), the stable one is integrated forward from the initial CoM,
    and ``x_c = (x_u + x_s) / 2``, ``xdot_c = eta (x_u - x_s) / 2``.  This is *not* IS-MPC:
    no constraints, the whole plan is known.

    Returns
    -------
    t, com, com_velocity : ndarray
        Times ``(n,)`` and the horizontal CoM position and velocity ``(n, 2)``.
    """
    eta = np.sqrt(gravity / height)
    t_end = plan.duration + 1.0 if t_end is None else t_end
    fine = 0.001
    tf = np.arange(0.0, t_end + 3.0 + fine / 2, fine)
    z = plan.zmp_reference(tf)
    a = np.exp(-eta * fine)
    zm = 0.5 * (z[1:] + z[:-1])
    xu = np.empty_like(z)
    xu[-1] = z[-1]
    for k in range(len(tf) - 2, -1, -1):
        xu[k] = a * xu[k + 1] + (1.0 - a) * zm[k]
    c0 = z[0] if com0 is None else np.asarray(com0, dtype=float)[:2]
    xs = np.empty_like(z)
    xs[0] = 2.0 * c0 - xu[0]
    for k in range(len(tf) - 1):
        xs[k + 1] = a * xs[k] + (1.0 - a) * zm[k]
    com = 0.5 * (xu + xs)
    vel = 0.5 * eta * (xu - xs)
    t = np.arange(0.0, t_end + dt / 2, dt)
    idx = np.clip(np.round(t / fine).astype(int), 0, len(tf) - 1)
    return t, com[idx], vel[idx]


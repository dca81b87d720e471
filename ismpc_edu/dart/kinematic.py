"""Kinematic whole-body controller: closed-loop inverse kinematics at the control rate.

At each control tick ``t_k`` (100 Hz, period ``T``) the controller reads the simulated state
and computes leg-joint velocities that make the tasks follow their references (world frame):

* CoM position ``c`` (Jacobian ``getCOMLinearJacobian``),
* each sole pose (``getWorldJacobian`` of the sole frame: angular rows, then linear),
* torso orientation (``getAngularJacobian`` of the torso).

The Jacobians cover the 18 generalised velocities, floating base included; the stacked
18 x 18 system ``J qdot = v`` is solved by weighted, damped least squares
``qdot = (J^T W J + lambda^2 I)^{-1} J^T W v``.  The base part of ``qdot`` is what the
contacts will do to the base if the joints move as commanded: only the 12 leg-joint
velocities are sent, as SERVO (velocity) commands.

Ramp (first-order hold) commands
--------------------------------
A SERVO joint reaches its commanded velocity within one physics step.  Holding the joint
velocities constant over the 10 ms tick (zero-order hold) therefore moves the CoM at
constant velocity inside the tick and delivers the whole tick's CoM acceleration as an
impulse at the tick boundary.  For a walking LIP (CoM acceleration ~1 m/s^2) that impulse
needs a ZMP far outside the sole: the stance foot rocks on its edges and the measured ZMP
jumps from edge to edge (measured here: instantaneous ZMP at the sole edges, stance foot
rolling at 0.05 rad/s).  The controller therefore works with references *at the end of the
tick* ``(x_ref(t_{k+1}), v_ref(t_{k+1}))`` and ramps the joint velocities linearly from the
previous command to the new one during the tick, so the task velocity moves from
``v(t_k)`` to

.. math:: v_{cmd} = v_{ref}(t_{k+1}) + K \\hat e, \\qquad
          \\hat e = x_{ref}(t_{k+1}) - \\big(x(t_k) + T\\,(v(t_k) + v_{ref}(t_{k+1}))/2\\big),

``hat e`` being the error predicted at the end of the tick if only the feedforward ramp were
applied (rotation errors use rotation vectors).  The error then decays as
``(1 - K T)`` per tick (no overshoot for ``K T < 1``).  ``mode="hold"`` keeps the classic
zero-order-hold CLIK ``v = v_ref(t_k) + K (x_ref(t_k) - x(t_k))`` for comparison.

The commands are kept within the joint velocity limits (uniform scaling, so the task
direction is kept) and clipped so that the tick cannot cross a position limit (with a
margin).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import dartpy as dart
import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.dart.geometry import rotation_error
from ismpc_edu.dart.model import leg_dof_indices
from ismpc_edu.dart.nao_description import LEG_JOINTS

__all__ = ["KinematicGains", "FootTarget", "WholeBodyTarget", "KinematicController",
           "KinematicOutput"]


@dataclass(frozen=True)
class KinematicGains:
    """Feedback gains (1/s), task weights and limits of the kinematic controller.

    Attributes
    ----------
    com, foot_position, foot_rotation, torso : float
        Feedback gains of the closed-loop IK (1/s).  With a 100 Hz tick ``K T`` must stay
        below 1 (``K < 100``).
    weight_com, weight_foot, weight_torso : float
        Task weights of the least squares (they matter near singularities or when a task
        cannot be met).
    damping : float
        Damping ``lambda`` of the least squares.
    position_margin : float
        Margin kept from the joint position limits, rad.
    velocity_scale : float
        Fraction of the joint velocity limits the commands may use.
    """

    com: float = 40.0
    foot_position: float = 40.0
    foot_rotation: float = 40.0
    torso: float = 20.0
    weight_com: float = 1.0
    weight_foot: float = 1.0
    weight_torso: float = 0.3
    damping: float = 1e-3
    position_margin: float = 0.02
    velocity_scale: float = 1.0


@dataclass
class FootTarget:
    """Desired sole pose and twist (world frame).

    ``feedback`` scales the foot's feedback gains: a scalar, or 6 factors for the
    ``(rx, ry, rz, x, y, z)`` error components.
    """

    position: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    feedback: float | np.ndarray = 1.0


@dataclass
class WholeBodyTarget:
    """All the references of one control tick (world frame).

    In ``"ramp"`` mode they are the references at the *end* of the tick, in ``"hold"`` mode
    at its start.
    """

    com_position: np.ndarray
    com_velocity: np.ndarray
    left: FootTarget
    right: FootTarget
    torso_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    torso_angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass(frozen=True)
class KinematicOutput:
    """Result of one tick.

    Attributes
    ----------
    qdot_legs : ndarray (12,)
        Leg-joint velocity command reached at the end of the tick.
    com_error : ndarray (3,)
        ``com_ref - com`` at the start of the tick, m.
    left_error, right_error : ndarray (6,)
        Sole pose errors at the start of the tick (rotation vector, rad; position, m).
    torso_error : ndarray (3,)
        Torso orientation error (rotation vector), rad.
    saturated : bool
        The command was scaled or clipped by a velocity or position limit.
    """

    qdot_legs: np.ndarray
    com_error: np.ndarray
    left_error: np.ndarray
    right_error: np.ndarray
    torso_error: np.ndarray
    saturated: bool


class KinematicController:
    """Closed-loop IK driving the 12 leg joints of the NAO in SERVO mode.

    Parameters
    ----------
    skel : dartpy.dynamics.Skeleton
        The NAO skeleton (its leg joints are switched to SERVO).
    dt : float
        Control period ``T``, s.
    gains : KinematicGains, optional
        Gains, weights and limits.
    mode : str
        ``"ramp"`` (default, first-order hold with end-of-tick references) or ``"hold"``
        (zero-order hold).

    Notes
    -----
    Use :meth:`compute` once per tick, then :meth:`apply_substep` before each physics step
    of the tick (or :meth:`step` to do both with a plain hold).
    """

    def __init__(self, skel: dart.dynamics.Skeleton, dt: float = 0.01,
                 gains: KinematicGains | None = None, mode: str = "ramp") -> None:
        if mode not in ("ramp", "hold"):
            raise ParameterError(f"mode must be 'ramp' or 'hold', got {mode!r}")
        self.skel = skel
        self.dt = dt
        self.mode = mode
        self.gains = gains or KinematicGains()
        self.legs = leg_dof_indices(skel)
        self.joints = [skel.getJoint(n) for n in LEG_JOINTS]
        for j in self.joints:
            j.setActuatorType(dart.dynamics.ActuatorType.SERVO)
        self.lower = skel.getPositionLowerLimits()[self.legs] + self.gains.position_margin
        self.upper = skel.getPositionUpperLimits()[self.legs] - self.gains.position_margin
        self.vmax = skel.getVelocityUpperLimits()[self.legs] * self.gains.velocity_scale
        self._lsole = skel.getBodyNode("l_sole")
        self._rsole = skel.getBodyNode("r_sole")
        self._torso = skel.getBodyNode("torso")
        g = self.gains
        self._w = np.concatenate([np.full(3, g.weight_com), np.full(6, g.weight_foot),
                                  np.full(6, g.weight_foot), np.full(3, g.weight_torso)])
        self._ndof = skel.getNumDofs()
        self._leg_list = [int(i) for i in self.legs]
        self._start = np.zeros(len(self.legs))
        self._end = np.zeros(len(self.legs))

    def reset(self) -> None:
        """Forget the previous command (the next ramp starts from the joint velocities)."""
        self._start = self.skel.getVelocities()[self.legs].copy()
        self._end = self._start.copy()

    def _rate(self, err: np.ndarray, v_now: np.ndarray, v_ref: np.ndarray,
              gain: np.ndarray | float) -> np.ndarray:
        """Task velocity command from the error at the start of the tick."""
        if self.mode == "ramp":
            err = err - 0.5 * self.dt * (v_now + v_ref)
        return v_ref + gain * err

    def compute(self, target: WholeBodyTarget) -> KinematicOutput:
        """Leg-joint velocity command for the current state and ``target``.

        Nothing is sent to the robot; the command becomes the end point of the ramp used by
        :meth:`apply_substep`.
        """
        skel, g = self.skel, self.gains
        dq = skel.getVelocities()
        j_c = skel.getCOMLinearJacobian()
        j_l = skel.getWorldJacobian(self._lsole)
        j_r = skel.getWorldJacobian(self._rsole)
        j_t = skel.getAngularJacobian(self._torso)
        e_c = target.com_position - skel.getCOM()
        v_c = self._rate(e_c, j_c @ dq, target.com_velocity, g.com)
        rows_v, errs = [v_c], []
        for bn, jac, tgt in ((self._lsole, j_l, target.left), (self._rsole, j_r, target.right)):
            tf = bn.getWorldTransform()
            err = np.concatenate([rotation_error(tgt.rotation, tf.rotation()),
                                  tgt.position - tf.translation()])
            k = np.broadcast_to(np.asarray(tgt.feedback, dtype=float), (6,)) * np.repeat(
                [g.foot_rotation, g.foot_position], 3)
            v_ref = np.concatenate([tgt.angular_velocity, tgt.velocity])
            rows_v.append(self._rate(err, jac @ dq, v_ref, k))
            errs.append(err)
        e_t = rotation_error(target.torso_rotation, self._torso.getWorldTransform().rotation())
        rows_v.append(self._rate(e_t, j_t @ dq, target.torso_angular_velocity, g.torso))
        jac = np.vstack([j_c, j_l, j_r, j_t])
        v = np.concatenate(rows_v)
        jw = jac * self._w[:, None]
        a = jac.T @ jw + (g.damping**2) * np.eye(self._ndof)
        qd = np.linalg.solve(a, jw.T @ v)[self.legs]
        ratio = float(np.max(np.abs(qd) / self.vmax))
        saturated = ratio > 1.0
        if saturated:
            qd = qd / ratio
        q = skel.getPositions()[self.legs]
        start = self._end if self.mode == "ramp" else np.zeros_like(qd)
        # position reached at the end of the tick: q + T (start + end) / 2 (ramp) or q + T end
        f = 0.5 if self.mode == "ramp" else 1.0
        lo = (self.lower - q) / (f * self.dt) - (start if self.mode == "ramp" else 0.0)
        hi = (self.upper - q) / (f * self.dt) - (start if self.mode == "ramp" else 0.0)
        qd_clip = np.clip(qd, np.minimum(lo, hi), hi)
        saturated = saturated or bool(np.any(qd_clip != qd))
        self._start, self._end = self._end, qd_clip
        return KinematicOutput(qd_clip, e_c, errs[0], errs[1], e_t, saturated)

    def apply_substep(self, i: int, n: int) -> None:
        """Send the command for physics step ``i`` of the ``n`` in the current tick."""
        if self.mode == "ramp":
            a = (i + 1) / n
            self.apply(self._start + a * (self._end - self._start))
        elif i == 0:
            self.apply(self._end)

    def apply(self, qdot_legs: np.ndarray) -> None:
        """Send leg-joint velocity commands (SERVO)."""
        self.skel.setCommands(self._leg_list, np.asarray(qdot_legs, dtype=float))

    def hold(self) -> None:
        """Command zero velocity on every leg joint (and restart the ramp from rest)."""
        self._start = np.zeros(len(self.legs))
        self._end = np.zeros(len(self.legs))
        self.apply(self._end)

    def step(self, target: WholeBodyTarget) -> KinematicOutput:
        """:meth:`compute` then send the end-of-tick command at once (for quasi-static use
        with ``world.step(False)``)."""
        out = self.compute(target)
        self.apply(out.qdot_legs)
        return out

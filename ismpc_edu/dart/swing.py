"""Swing-foot trajectories: lift-off, apex, touch-down on the planned footstep.

Between ``t0`` (lift-off) and ``t1`` (touch-down) the phase ``tau = (t - t0) / (t1 - t0)``
is mapped through the quintic ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` (zero velocity and
acceleration at both ends).  The foot moves as

* horizontal position and height difference: ``p0 + s(tau) (p1 - p0)``;
* plus a vertical bump ``h b(tau)`` with ``b(tau) = 64 tau^3 (1 - tau)^3``: ``b = 1`` at
  mid-swing, and ``b``, ``b'``, ``b''`` vanish at both ends, so the apex is ``h`` above the
  straight line joining the footsteps;
* orientation: ``R0 exp(s(tau) log(R0^T R1))`` (geodesic interpolation).

Hence the foot leaves and lands with zero velocity and acceleration, and lands exactly on the
end pose at ``t1``.  Before ``t0`` it holds the start pose, after ``t1`` the end pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.exceptions import ParameterError, check_range
from ismpc_edu.dart.geometry import Pose, exp_rot, log_rot

__all__ = ["SwingSample", "SwingTrajectory"]


@dataclass(frozen=True)
class SwingSample:
    """Desired foot pose and velocity (world frame) at one instant."""

    position: np.ndarray
    velocity: np.ndarray
    rotation: np.ndarray
    angular_velocity: np.ndarray


@dataclass(frozen=True)
class SwingTrajectory:
    """A swing-foot trajectory from ``start`` at ``t0`` to ``end`` at ``t1``.

    Attributes
    ----------
    start, end : Pose
        Lift-off and touch-down poses of the sole frame.
    t0, t1 : float
        Lift-off and touch-down times, s (``t1 > t0``).
    height : float
        Apex height above the line joining the two positions, m.
    """

    start: Pose
    end: Pose
    t0: float
    t1: float
    height: float = 0.02

    def __post_init__(self) -> None:
        if not self.t1 > self.t0:
            raise ParameterError(f"t1 must be after t0 (t0={self.t0!r} s), got t1={self.t1!r} s")
        check_range("height", self.height, 0.0, None, unit="m")

    def sample(self, t: float) -> SwingSample:
        """Desired pose and twist at time ``t``."""
        T = self.t1 - self.t0
        tau = float(np.clip((t - self.t0) / T, 0.0, 1.0))
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / T
        b = 64.0 * tau**3 * (1.0 - tau) ** 3
        db = 192.0 * tau**2 * (1.0 - tau) ** 2 * (1.0 - 2.0 * tau) / T
        if tau in (0.0, 1.0):
            ds = db = 0.0
        p0, p1 = self.start.position, self.end.position
        up = np.array([0.0, 0.0, 1.0])
        pos = p0 + s * (p1 - p0) + self.height * b * up
        vel = ds * (p1 - p0) + self.height * db * up
        w = log_rot(self.start.rotation.T @ self.end.rotation)  # in the start frame
        rot = self.start.rotation @ exp_rot(s * w)
        omega = self.start.rotation @ (ds * w)  # world frame (w is a fixed axis)
        return SwingSample(pos, vel, rot, omega)

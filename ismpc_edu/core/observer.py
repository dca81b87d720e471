"""Disturbance observer: estimates w of Eq. (9) from the CoM and the measured ZMP.

Model per axis (a Kalman filter on the LIP with the disturbance as a random walk)::

    state  s = (x_c, xdot_c, w),      input x_z (measured ZMP, held over a tick)
    s_dot  = [[0, 1, 0], [eta^2, 0, 1], [0, 0, 0]] s + [0, -eta^2, 0] x_z + noise
    y      = (x_c, xdot_c) + noise     (measured CoM position and velocity)

It is discretised exactly (``scipy.linalg.expm``) and uses the steady-state Kalman
gain (``scipy.linalg.solve_discrete_are``). This plays the role of the ZMP-based
observer of [34] used in Sect. IV: the push is never read by the controller, only its
estimate ``w_hat``, which sets ``w_m^k = w_hat(t_k)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg as sla

from ismpc_edu.core.exceptions import check_range


@dataclass(frozen=True)
class ObserverParams:
    """Noise intensities that set the observer's bandwidth.

    Attributes
    ----------
    disturbance_rate : float
        Std of the disturbance random walk per sqrt(s) (m/s^2/sqrt(s)); larger is faster.
    position_noise, velocity_noise : float
        Measurement noise std of CoM position (m) and velocity (m/s).
    """

    disturbance_rate: float = 5.0
    position_noise: float = 1e-3
    velocity_noise: float = 1e-2

    def __post_init__(self) -> None:
        check_range("disturbance_rate", self.disturbance_rate, 0.0, 1e4, low_open=True)
        check_range("position_noise", self.position_noise, 0.0, 1.0, low_open=True, unit="m")
        check_range("velocity_noise", self.velocity_noise, 0.0, 10.0, low_open=True,
                    unit="m/s")


class DisturbanceObserver:
    """Steady-state Kalman observer of (x_c, xdot_c, w) on both axes, for the LIP natural
    frequency ``eta``, updated every ``dt`` (s, the control period)."""

    def __init__(self, eta: float, dt: float, params: ObserverParams | None = None) -> None:
        self.params = params or ObserverParams()
        self.eta, self.dt = eta, dt
        self.F, self.G, self.H, self.K = _observer_matrices(eta, dt, self.params)
        correct = np.eye(3) - self.K @ self.H
        self._update_matrix = np.hstack([correct @ self.F, (correct @ self.G)[:, None],
                                         self.K])
        # [s; zbar; y]: the estimate s lives in the first three rows (updated in place)
        self._stacked = np.zeros((6, 2))
        self._next = np.zeros((3, 2))
        self._initialised = False

    @property
    def state(self) -> np.ndarray:
        """Current estimate ``(x_c, xdot_c, w)`` (rows) on (x, y) (columns)."""
        return self._stacked[:3]

    def reset(self, com=None, com_velocity=None, zmp=None) -> None:
        """Set the estimate to a measured state with zero disturbance."""
        z = self._stacked
        z[:] = 0.0
        if com is not None:
            z[0] = com
        if com_velocity is not None:
            z[1] = com_velocity
        if zmp is not None:
            z[3] = zmp  # the last measured ZMP until the next update
        self._initialised = True

    def update(self, com, com_velocity, zmp) -> np.ndarray:
        """Predict over the last period with the mean measured ZMP, correct with the CoM;
        returns the disturbance estimate ``w_hat`` on (x, y)."""
        if not self._initialised:
            self.reset(com, com_velocity, zmp)
            return self._stacked[2].copy()
        # predict s- = F s + G zbar, where the ZMP moved (about linearly) from the last to
        # the new measurement (zbar: their mean), then correct s = s- + K (y - H s-).
        # Both in one product: s = [(I - KH) F | (I - KH) G | K] [s; zbar; y]
        z = self._stacked
        z[3] += zmp  # row 3 holds the last measured ZMP
        z[3] *= 0.5
        z[4] = com
        z[5] = com_velocity
        np.matmul(self._update_matrix, z, out=self._next)
        z[:3] = self._next
        z[3] = zmp
        return self._next[2].copy()

    @property
    def estimate(self) -> np.ndarray:
        """Current w_hat (2,)."""
        return self.state[2].copy()


@lru_cache(maxsize=32)
def _observer_matrices(eta: float, dt: float, params: ObserverParams):
    """Exact discretisation and steady-state Kalman gain (cached: widgets rebuild often)."""
    A = np.array([[0.0, 1.0, 0.0], [eta**2, 0.0, 1.0], [0.0, 0.0, 0.0]])
    B = np.array([[0.0], [-(eta**2)], [0.0]])
    M = np.zeros((4, 4))
    M[:3, :3] = A
    M[:3, 3:] = B
    E = sla.expm(M * dt)
    F = E[:3, :3]
    G = E[:3, 3]
    H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    Q = np.diag([1e-10, 1e-8, params.disturbance_rate**2 * dt])
    Rm = np.diag([params.position_noise**2, params.velocity_noise**2])
    P = sla.solve_discrete_are(F.T, H.T, Q, Rm)
    S = H @ P @ H.T + Rm
    K = P @ H.T @ np.linalg.inv(S)  # (3, 2) gain of the a-priori form
    return F, G, H, K

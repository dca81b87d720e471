"""The state observer of the full-body (DART) loop: ``(x_c, xdot_c, x_z, w)`` per axis from
the measured CoM position and velocity and the measured ZMP.

The LIP loop of the paper's Sect. IV needs only the disturbance observer of
:mod:`ismpc_edu.core.observer`; on the robot the ZMP is measured too and the LIP leaves
out what :mod:`ismpc_edu.dart.centroidal` measures, which this observer takes as an input.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg as sla

from ismpc_edu.core.exceptions import check_range


@dataclass(frozen=True)
class StateObserverParams:
    """Noise intensities of :class:`StateObserver` (they set its gains).

    Attributes
    ----------
    com_noise, velocity_noise, zmp_noise : float
        Measurement noise std of the CoM position (m), CoM velocity (m/s) and ZMP (m): the
        sensor noise plus what the LIP does not model (swing-leg dynamics move the
        measured ZMP by about 1 cm in single support on the DART NAO).
    zmp_process : float
        Std of the ZMP's deviation from the commanded ZMP velocity, per sqrt(s) (m/sqrt(s)).
    disturbance_rate : float
        Std of the disturbance random walk per sqrt(s) (m/s^2/sqrt(s)); larger is faster.
        The default 0.5 is slow (to a step of ``w`` the estimate rises to 63 % in 0.09 s
        and to 90 % in 0.17 s at 100 Hz on ``nao_dart``; 3.0: 0.03 s and 0.05 s): with the
        DART loop's whole-body input it follows the ramps' slope best (docs/findings.md,
        "Observer options on the ramps").
    """

    com_noise: float = 1e-3
    velocity_noise: float = 1e-2
    zmp_noise: float = 8e-3
    zmp_process: float = 0.05
    disturbance_rate: float = 0.5

    def __post_init__(self) -> None:
        check_range("com_noise", self.com_noise, 0.0, 1.0, low_open=True, unit="m")
        check_range("velocity_noise", self.velocity_noise, 0.0, 10.0, low_open=True,
                    unit="m/s")
        check_range("zmp_noise", self.zmp_noise, 0.0, 1.0, low_open=True, unit="m")
        check_range("zmp_process", self.zmp_process, 0.0, 10.0, low_open=True,
                    unit="m/sqrt(s)")
        check_range("disturbance_rate", self.disturbance_rate, 0.0, 1e4, low_open=True)


class StateObserver:
    """Steady-state Kalman observer of ``(x_c, xdot_c, x_z, w)`` per axis, from the
    measured CoM position and velocity and the measured ZMP.

    The model is the extended LIP (4) with the disturbance of Eq. (9) as a random walk and
    the ZMP velocity commanded by IS-MPC as its known input::

        s = (x_c, xdot_c, x_z, w),   s_dot = [[0, 1, 0, 0], [eta^2, 0, -eta^2, 1],
                                              [0, 0, 0, 0], [0, 0, 0, 0]] s
                                             + (0, 0, 1, 0) xdot_z + (0, 1, 0, 0) a
                                             + noise
        y = (x_c, xdot_c, x_z) + noise

    ``a`` is an optional *known* CoM acceleration, what the robot's measurements say the
    LIP leaves out (on the DART NAO: :mod:`ismpc_edu.dart.centroidal`), so that ``w`` is
    the external part only; with ``a = 0``, ``w`` is everything the LIP does not explain.
    It is the observer of [28], discretised exactly (zero-order hold on ``xdot_z``) with
    the steady-state Kalman gain, for ``eta``, updated every ``dt`` (s).
    """

    def __init__(self, eta: float, dt: float, params: StateObserverParams | None = None
                 ) -> None:
        self.params = params or StateObserverParams()
        self.eta, self.dt = eta, dt
        self.F, self.G, self.H, self.K = _state_observer_matrices(eta, dt, self.params)
        self.G_a = _acceleration_input(eta, dt)
        self._s = np.zeros((4, 2))
        self._initialised = False

    @property
    def state(self) -> np.ndarray:
        """Current estimate ``(x_c, xdot_c, x_z, w)`` (rows) on (x, y) (columns)."""
        return self._s

    def reset(self, com, com_velocity, zmp) -> None:
        """Set the estimate to a measured state with zero disturbance."""
        self._s[:] = 0.0
        self._s[0], self._s[1], self._s[2] = com, com_velocity, zmp
        self._initialised = True

    def update(self, com, com_velocity, zmp, zmp_velocity=(0.0, 0.0),
               zmp_is_mean: bool = True, acceleration=None) -> np.ndarray:
        """Predict over the last period with the ZMP velocity commanded over it (and the
        known CoM acceleration (2,), if given), correct with the new measurements; returns
        the estimate (4, 2).

        With ``zmp_is_mean`` the measured ZMP is the mean over the last period (a force
        sensor filtered at the control rate), compared with the model's mean
        ``x_z(t_k) - xdot_z dt / 2``: compared with ``x_z(t_k)``, the estimate would lag
        by half of each tick's ZMP motion and IS-MPC realise about half its command.
        """
        y = np.array([com, com_velocity, zmp], dtype=float)
        if zmp_is_mean:
            y[2] += 0.5 * self.dt * np.asarray(zmp_velocity, dtype=float)
        if not self._initialised:
            self.reset(y[0], y[1], y[2])
            return self._s.copy()
        pred = self.F @ self._s + np.outer(self.G, np.asarray(zmp_velocity, dtype=float))
        if acceleration is not None:
            pred += np.outer(self.G_a, np.asarray(acceleration, dtype=float))
        self._s = pred + self.K @ (y - pred[:3])
        return self._s.copy()

    def shift(self, offset) -> None:
        """Translate the position estimates (x_c and x_z) by ``offset`` (2,), e.g. when the
        frame the measurements are expressed in changes."""
        self._s[0] += offset
        self._s[2] += offset


def _state_input_expm(eta: float, dt: float, row: int) -> np.ndarray:
    """``expm`` over dt of the model of :class:`StateObserver` augmented with a held input
    entering state ``row`` (2: the ZMP velocity, 1: a CoM acceleration, like w)."""
    M = np.zeros((5, 5))
    M[:4, :4] = [[0.0, 1.0, 0.0, 0.0], [eta**2, 0.0, -(eta**2), 1.0],
                 [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
    M[row, 4] = 1.0
    return sla.expm(M * dt)


@lru_cache(maxsize=32)
def _state_observer_matrices(eta: float, dt: float, params: StateObserverParams):
    """Exact discretisation and steady-state Kalman gain of :class:`StateObserver`."""
    E = _state_input_expm(eta, dt, 2)
    F, G = E[:4, :4], E[:4, 4]
    H = np.eye(3, 4)
    Q = np.diag([1e-10, 1e-8, params.zmp_process**2 * dt, params.disturbance_rate**2 * dt])
    Rm = np.diag([params.com_noise**2, params.velocity_noise**2, params.zmp_noise**2])
    P = sla.solve_discrete_are(F.T, H.T, Q, Rm)
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + Rm)
    return F, G, H, K


@lru_cache(maxsize=32)
def _acceleration_input(eta: float, dt: float) -> np.ndarray:
    """Exact zero-order-hold input column of a known CoM acceleration (it enters like
    ``w``, Eq. (9))."""
    return _state_input_expm(eta, dt, 1)[:4, 4]

"""The Linear Inverted Pendulum (LIP) and its dynamically extended form.

Conventions: one axis at a time, state ``(x_c, xdot_c, x_z)``; the same functions serve
the sagittal (x) and coronal (y) axes, whose dynamics are identical and decoupled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def natural_frequency(com_height: float, gravity: float = 9.81) -> float:
    """eta = sqrt(g / z_c), the LIP natural frequency of Eq. (1)."""
    return math.sqrt(gravity / com_height)


def divergent_component(x_c, xdot_c, eta: float):
    """Unstable (divergent) component x_u = x_c + xdot_c / eta, Eq. (2)."""
    return np.asarray(x_c) + np.asarray(xdot_c) / eta


def convergent_component(x_c, xdot_c, eta: float):
    """Stable component x_s = x_c - xdot_c / eta, Eq. (3)."""
    return np.asarray(x_c) - np.asarray(xdot_c) / eta


def divergent_component_rate(x_u, x_z, eta: float, w=0.0):
    """Dynamics of x_u: ``xdot_u = eta (x_u - x_z) + w / eta``, Eq. (10) (Sect. II-A for w=0)."""
    return eta * (np.asarray(x_u) - np.asarray(x_z)) + np.asarray(w) / eta


def extended_lip_matrices(eta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous-time matrices of the dynamically extended LIP, Eqs. (4) and (16).

    Returns
    -------
    A : (3, 3) ndarray
        State matrix for ``(x_c, xdot_c, x_z)``.
    B : (3,) ndarray
        Input vector for the ZMP velocity ``xdot_z``.
    E : (3,) ndarray
        Input vector for the (mid-range) disturbance, the extra term of Eq. (16).
    """
    A = np.array([[0.0, 1.0, 0.0], [eta**2, 0.0, -(eta**2)], [0.0, 0.0, 0.0]])
    B = np.array([0.0, 0.0, 1.0])
    E = np.array([0.0, 1.0, 0.0])
    return A, B, E


@dataclass(frozen=True)
class DiscreteLIP:
    """Exact discretisation of Eq. (16) over a step ``dt`` with inputs held constant.

    ``x+ = Ad x + Bd * zmp_velocity + Ed * w`` where the state is ``(x_c, xdot_c, x_z)``.

    The closed form follows from ``x_c(t) = x_z(t) - w/eta^2 + e0 cosh(eta t)
    + (e0' / eta) sinh(eta t)`` with ``e0 = x_c - x_z + w/eta^2`` and ``e0' = xdot_c -
    xdot_z``; it is tested against ``scipy.linalg.expm`` of the augmented matrix.
    """

    eta: float
    dt: float
    Ad: np.ndarray
    Bd: np.ndarray
    Ed: np.ndarray
    #: ``[Ad | Bd | Ed]`` (3, 5): one product propagates state and inputs together
    stacked: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "stacked",
                           np.hstack([self.Ad, self.Bd[:, None], self.Ed[:, None]]))

    @classmethod
    def build(cls, eta: float, dt: float) -> DiscreteLIP:
        """Exact discretisation of Eq. (16) (Eq. (4) when the disturbance is zero)."""
        ch, sh = math.cosh(eta * dt), math.sinh(eta * dt)
        Ad = np.array([[ch, sh / eta, 1.0 - ch], [eta * sh, ch, -eta * sh], [0.0, 0.0, 1.0]])
        Bd = np.array([dt - sh / eta, 1.0 - ch, dt])
        Ed = np.array([(ch - 1.0) / eta**2, sh / eta, 0.0])
        return cls(eta=eta, dt=dt, Ad=Ad, Bd=Bd, Ed=Ed)

    def step(self, state: np.ndarray, zmp_velocity, w=0.0) -> np.ndarray:
        """Propagate one step. ``state`` is (3,) or (3, n_axes); inputs broadcast per axis."""
        state = np.asarray(state, dtype=float)
        if state.ndim == 1:
            u = np.asarray(zmp_velocity, dtype=float)
            w = np.asarray(w, dtype=float)
            return self.Ad @ state + self.Bd * u + self.Ed * w
        # (3, n): x+ = [Ad | Bd | Ed] [x; u; w], one product (the closed loop's hot path)
        z = np.empty((5, state.shape[1]))
        z[:3] = state
        z[3] = zmp_velocity
        z[4] = w
        return self.stacked @ z

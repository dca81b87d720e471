"""Solutions of the notebook exercises (kept out of the notebooks; tested in CI).

Each function has the signature its checker in :mod:`ismpc_edu.course.exercises.checks` expects.
Teachers: ``check_<name>(solutions.<name>)`` must say "right" (``tests/test_exercises.py``).
"""

from __future__ import annotations

import math

from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.params import GaitParams


# notebook 00 -------------------------------------------------------------------------
def eta(com_height: float, gravity: float) -> float:
    """Eq. (1): eta = sqrt(g / z_c), 1/s."""
    return math.sqrt(gravity / com_height)


# notebook 01 -------------------------------------------------------------------------
def divergent_component(x_c, xdot_c, eta):
    """Eq. (2): x_u = x_c + xdot_c / eta."""
    return x_c + xdot_c / eta


def doubling_time(eta: float) -> float:
    """x_u - x_z = (x_u(0) - x_z) e^{eta t} doubles after ln 2 / eta."""
    return math.log(2.0) / eta


# notebook 02 -------------------------------------------------------------------------
def stability_rhs(x_u: float, x_z: float, tail: float, eta: float, delta: float) -> float:
    """Right-hand side of Eq. (7)."""
    return -tail + eta / (1.0 - math.exp(-eta * delta)) * (x_u - x_z)


# notebook 03 -------------------------------------------------------------------------
def robust_rhs(x_u: float, x_z: float, w_m: float, tail: float, eta: float,
               delta: float) -> float:
    """Right-hand side of Eq. (15)."""
    return -tail + eta / (1.0 - math.exp(-eta * delta)) * (x_u - x_z + w_m / eta**2)


def lean(w: float = 0.71, com_height: float = 0.33, gravity: float = 9.81) -> float:
    """Steady x_c - x_z under a constant push: 0 = eta^2 (x_c - x_z) + w."""
    return -w * com_height / gravity


# notebook 04 -------------------------------------------------------------------------
def nominal_drift(w: float, eta: float, zmp_box: float) -> float:
    """(10) with the unpushed ZMP: x_u deviates by w/eta^2 (e^{eta t} - 1); infeasible
    once that exceeds the box width d."""
    return math.log(1.0 + eta**2 * zmp_box / w) / eta


def restriction_shrink(r: float, eta: float, control_horizon: float) -> float:
    """eta * int_0^{T_c} e^{-eta tau} r tau dtau, by parts."""
    T = control_horizon
    return r / eta * (1.0 - math.exp(-eta * T) * (1.0 + eta * T))


def r_min(gait: GaitParams, delta_max: float, v_max: float) -> float:
    """Left-hand side of Eq. (22)."""
    eta, d = gait.eta, gait.delta
    mu = math.exp(-eta * gait.preview_horizon) * (1.0 - math.exp(-eta * d)) / eta * v_max
    gamma = delta_max * math.exp(eta * d) / eta**2
    return (gamma + mu) / (d * (1.0 - math.exp(-eta * gait.control_horizon)))


# notebook 05 -------------------------------------------------------------------------
def tolerable_delta_max(gait: GaitParams, proposition: int) -> float:
    """Equate both sides of (22)/(23) with r = d / (2 T_c) and solve for Delta^max."""
    eta, d, Tc = gait.eta, gait.delta, gait.control_horizon
    v_max = float(FootstepPlan.generate(gait).max_centre_speed().max())
    mu = math.exp(-eta * gait.preview_horizon) * (1.0 - math.exp(-eta * d)) / eta * v_max
    beta = gait.zmp_box / (2 * Tc) * d * (1.0 - math.exp(-eta * Tc))
    per = (math.exp(eta * d) if proposition == 1 else math.exp(eta * d) - 1.0) / eta**2
    return max((beta - mu) / per, 0.0)


# notebook 06 -------------------------------------------------------------------------
IMPLIED_MASS = 3.2 / 0.71  # kg, F = m w


def gamma_prop2(delta_max: float, eta: float, delta: float) -> float:
    """(1/eta) int_0^delta e^{eta s} Delta ds = Delta (e^{eta delta} - 1) / eta^2."""
    return delta_max * (math.exp(eta * delta) - 1.0) / eta**2


# notebooks 07-08 ---------------------------------------------------------------------
def push_force(mass: float, w: float) -> float:
    """F = m w (Eq. 9 is written per unit mass)."""
    return mass * w


def ramp_disturbance(slope_deg: float, gravity: float) -> float:
    """w = -g sin(theta): uphill (theta > 0) decelerates the CoM."""
    return -gravity * math.sin(math.radians(slope_deg))

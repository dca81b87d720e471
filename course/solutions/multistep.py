"""Solutions of the multi-step exercises (:mod:`ismpc_edu.course.exercises.multistep`).

Each function's body sits between ``### BEGIN SOLUTION`` and ``### END SOLUTION``: the
instructor notebook (:mod:`ismpc_edu.course.exercises.grading`) takes these functions verbatim and
nbgrader replaces the marked part by a stub in the student version. Tested by
``tests/test_multistep_exercises.py``.
"""

from __future__ import annotations

import math

import numpy as np


# exercise 1: the restricted ZMP constraint ------------------------------------------
def linear_restriction(r, t):
    """Eq. (19): R(t) = r t (m), t >= 0 in s, r in m/s."""
    ### BEGIN SOLUTION
    return r * np.maximum(np.asarray(t, dtype=float), 0.0)
    ### END SOLUTION


def restricted_bounds(lower, upper, R):
    """Eq. (18): both bounds move in by R (m)."""
    ### BEGIN SOLUTION
    return np.asarray(lower) + R, np.asarray(upper) - R
    ### END SOLUTION


def empty_time(r, d):
    """Eq. (17) fails once 2 r t > d: t = d / (2 r) (s)."""
    ### BEGIN SOLUTION
    return d / (2.0 * r)
    ### END SOLUTION


# exercise 2: tune r --------------------------------------------------------------------
def gamma_max(delta_max, eta, delta):
    """Prop. 1: gamma^max = Delta^max e^{eta delta} / eta^2 (m)."""
    ### BEGIN SOLUTION
    return delta_max * math.exp(eta * delta) / eta**2
    ### END SOLUTION


def r_interval(gait, delta_max, v_max):
    """Eq. (22) as printed (r_min) and Eq. (20) (r_max), m/s."""
    ### BEGIN SOLUTION
    eta, d, tc = gait.eta, gait.delta, gait.control_horizon
    mu = math.exp(-eta * gait.preview_horizon) * (1.0 - math.exp(-eta * d)) / eta * v_max
    r_min = (gamma_max(delta_max, eta, d) + mu) / (d * (1.0 - math.exp(-eta * tc)))
    return r_min, gait.zmp_box / (2.0 * tc)
    ### END SOLUTION


def choose_r(gait, delta_max):
    """The exact-form lower bound (the QP as posed): the smallest slope that keeps every
    class member recursively feasible."""
    ### BEGIN SOLUTION
    from ismpc_edu.core.feasibility import restriction_slope_bounds

    return restriction_slope_bounds(gait, delta_max, 1, form="exact").r_min
    ### END SOLUTION


# exercise 3: the robust stability constraint and the QP ----------------------------------
def stability_weights(eta, delta, C):
    """Left side of (15): e^{-i eta delta}, i = 0..C-1."""
    ### BEGIN SOLUTION
    return np.exp(-eta * delta * np.arange(C))
    ### END SOLUTION


def robust_rhs(x_u, x_z, w_m, tail, eta, delta):
    """Right side of (15), m/s."""
    ### BEGIN SOLUTION
    return -tail + eta / (1.0 - math.exp(-eta * delta)) * (x_u - x_z + w_m / eta**2)
    ### END SOLUTION


def stability_constraint(x_u, x_z, w_m, tail, gait):
    """(a, b) of (15) for the gait's eta, delta and C."""
    ### BEGIN SOLUTION
    a = stability_weights(gait.eta, gait.delta, gait.C)
    return a, robust_rhs(x_u, x_z, w_m, tail, gait.eta, gait.delta)
    ### END SOLUTION


def min_norm(a, b):
    """argmin ||u||^2 s.t. a u = b: u = a b / (a a)."""
    ### BEGIN SOLUTION
    a = np.asarray(a, dtype=float)
    return a * b / float(a @ a)
    ### END SOLUTION


#: ``{exercise: {step: solution}}``, in the order of the exercises.
SOLUTIONS = {
    "restricted_zmp": {"linear_restriction": linear_restriction,
                       "restricted_bounds": restricted_bounds, "empty_time": empty_time},
    "tune_r": {"gamma_max": gamma_max, "r_interval": r_interval, "choose_r": choose_r},
    "stability_constraint": {"stability_weights": stability_weights,
                             "robust_rhs": robust_rhs,
                             "stability_constraint": stability_constraint,
                             "min_norm": min_norm},
}

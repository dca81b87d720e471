"""Exercises of the notebooks: checkers that say right or wrong and why.

In a notebook::

    from ismpc_edu.course.exercises import check_robust_rhs

    def robust_rhs(x_u, x_z, w_m, tail, eta, delta):
        ...  # the student's code
    check_robust_rhs(robust_rhs)     # a green or red box with the reason

Solutions live in the repository's ``course/solutions/`` (outside the package) (not imported here).
"""

from ismpc_edu.course.exercises.checks import (
    ALL_CHECKS,
    CheckResult,
    check_divergent_component,
    check_doubling_time,
    check_eta,
    check_gamma_prop2,
    check_implied_mass,
    check_lean,
    check_nominal_drift,
    check_push_force,
    check_r_min,
    check_ramp_disturbance,
    check_restriction_shrink,
    check_robust_rhs,
    check_stability_rhs,
    check_tolerable_delta_max,
)
from ismpc_edu.course.exercises.scoreboard import Scoreboard
from ismpc_edu.course.exercises.theorem_exercise import check_r_min_by_bisection

__all__ = [
    "ALL_CHECKS", "CheckResult", "check_divergent_component", "check_doubling_time", "check_eta",
    "check_gamma_prop2", "check_implied_mass", "check_lean", "check_nominal_drift",
    "check_push_force", "check_r_min",
    "check_ramp_disturbance", "check_restriction_shrink", "check_robust_rhs",
    "check_stability_rhs", "check_tolerable_delta_max", "check_r_min_by_bisection", "Scoreboard",
]

"""Exercise 5.2 (notebook 05): find r_min empirically, by bisection against an adversary.

The student writes ``find_r_min(gait, delta_max, proposition) -> float``: the smallest
slope r of the linear restriction (19) that the greedy adversary of
:mod:`ismpc_edu.studies.adversaries` cannot break (no violation of the region (21) in a run of
:func:`ismpc_edu.studies.adversarial_study.run_adversary`), and :func:`check_r_min_by_bisection`
compares it
with the exact condition (A12) of ``docs/theorem_derivation.md`` -- and with the printed
(22)/(23), which it should *not* match. A reference solution for teachers is
:func:`solution_r_min_by_bisection` (not exported by :mod:`ismpc_edu.course.exercises`).
"""

from __future__ import annotations

import traceback
from collections.abc import Callable

from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.params import GaitParams
from ismpc_edu.course.exercises.checks import CheckResult

NAME = "r_min by bisection against the adversary"

#: The case the checker runs: T_c = 0.2 s, T_p = 1 s, delta = 0.05 s (MPC every delta),
#: Delta^max = 0.05 m/s^2, constant mid-range (Prop. 2).
CASE = {"control_horizon": 0.2, "preview_horizon": 1.0, "delta": 0.05,
        "delta_max": 0.05, "proposition": 2}
RTOL = 2e-3


def exercise_gait() -> GaitParams:
    from ismpc_edu.studies.adversarial_study import theorem_gait

    return theorem_gait(CASE["control_horizon"], CASE["preview_horizon"], CASE["delta"])


def check_r_min_by_bisection(student: Callable[[GaitParams, float, int], float]
                             ) -> CheckResult:
    """Run ``student(gait, delta_max, proposition)`` on :data:`CASE` and judge it."""
    if not callable(student):
        return CheckResult(False, f"expected a function, got {type(student).__name__}", NAME)
    g = exercise_gait()
    dm, prop = CASE["delta_max"], CASE["proposition"]
    exact = restriction_slope_bounds(g, dm, prop, form="exact").r_min
    printed = restriction_slope_bounds(g, dm, prop, form="paper").r_min
    try:
        got = student(g, dm, prop)
    except NotImplementedError:
        return CheckResult(False, "not done yet: replace `raise NotImplementedError` with "
                           "your code and run the cell again", NAME)
    except Exception as exc:  # noqa: BLE001 - report any error of the student's code
        tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return CheckResult(False, f"your function raised {tb}", NAME)
    if got is None:
        return CheckResult(False, "your function returned None: did you forget `return`?",
                           NAME)
    got = float(got)
    details = {"expected": exact, "printed": printed, "got": got}
    if abs(got / exact - 1) <= RTOL:
        return CheckResult(True, f"r_min = {got:.5f} m/s by bisection, {exact:.5f} from the "
                           f"exact condition (A12); the printed (22)/(23) gives "
                           f"{printed:.5f}, which the adversary breaks", NAME, details)
    if abs(got / printed - 1) <= 0.02:
        why = ("that is the printed bound (22)/(23): the adversary breaks it. Judge a run by "
               "its margin (`run.violations > 0`), not by the formula")
    elif got < printed:
        why = ("too small: check the direction of your bisection (a broken run means r is "
               "too small: raise the lower end)")
    elif got > 1.5 * exact:
        why = ("too large: did the bisection run? Start from an interval that contains "
               "r_min (e.g. [0, 2 r_exact]) and halve it ~12 times")
    else:
        why = (f"expected {exact:.5f} m/s within {RTOL:.1%}, got {got:.5f}: run each trial "
               "for at least 4 s (the adversary needs a change of support) and halve the "
               "interval more often")
    return CheckResult(False, why, NAME, details)


def solution_r_min_by_bisection(gait: GaitParams, delta_max: float, proposition: int
                                ) -> float:
    """Reference solution: bisection on ``[0, 2 r_exact]``, 14 halvings, 4 s runs against
    the greedy adversary."""
    from ismpc_edu.core.footsteps import FootstepPlan
    from ismpc_edu.studies.adversarial_study import make_adversary, run_adversary

    plan = FootstepPlan.generate(gait)
    lo = 0.0
    hi = 2 * restriction_slope_bounds(gait, delta_max, proposition, form="exact").r_min
    for _ in range(14):
        r = 0.5 * (lo + hi)
        adv = make_adversary("greedy", plan, delta_max, gait.delta, proposition)
        if run_adversary(gait, r, adv, 4.0, plan=plan).violations > 0:
            lo = r
        else:
            hi = r
    return hi

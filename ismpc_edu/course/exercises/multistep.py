"""Multi-step exercises: build a piece of the method in steps, each checked and scored.

Three exercises, each a short chain of functions the student writes, with hints to reveal
and checks that compare with the package on several cases to a stated relative tolerance:

``restricted_zmp``
    the linear restriction (19), the restricted ZMP bounds (18), and when the restricted
    box empties (Eqs. 17, 20); checked against :class:`ismpc_edu.core.qp.HorizonBuilder`.
``tune_r``
    gamma^max of Prop. 1, the interval of Eq. (22) and (20), then a slope r chosen for a
    given Delta^max and verified against worst-case and random class members (11)-(12)
    in closed loop (:func:`ismpc_edu.studies.lip_runs.infeasibility_sweep`).
``stability_constraint``
    the weights and right-hand side of the robust stability constraint (15), then the QP
    solved with the student's constraint, compared with the package's QP.

In a notebook::

    from ismpc_edu.course.exercises.multistep import check_step, hints
    hints("restricted_zmp", "bounds")            # reveal the hints one by one
    check_step("restricted_zmp", "bounds", restricted_bounds)   # green/red box + points

The solutions are in ``course/solutions/multistep.py`` (not imported here);
:mod:`ismpc_edu.course.exercises.grading` builds an nbgrader assignment from these definitions.
"""

from __future__ import annotations

import html
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import gamma_max, restriction_slope_bounds
from ismpc_edu.core.params import GaitParams, preset
from ismpc_edu.course.exercises.checks import CheckResult, _check_function


@dataclass(frozen=True)
class Step:
    """One step of an exercise.

    Attributes
    ----------
    key : str
        Name of the step (and of the function the student writes).
    title : str
        One line.
    prompt : str
        Markdown: what to write, with the arguments and their units.
    signature : str
        The ``def`` line of the function to write.
    points : float
        Points for a right answer (all or nothing).
    hints : tuple of str
        Revealed one at a time.
    check : callable
        ``check(student_function) -> CheckResult``.
    """

    key: str
    title: str
    prompt: str
    signature: str
    points: float
    hints: tuple[str, ...]
    check: Callable[[Any], CheckResult]


@dataclass(frozen=True)
class Exercise:
    """A multi-step exercise: an introduction, the paper's equations, the steps."""

    key: str
    title: str
    equations: str
    intro: str
    steps: tuple[Step, ...]

    @property
    def points(self) -> float:
        return float(sum(s.points for s in self.steps))

    def step(self, key: str) -> Step:
        for s in self.steps:
            if s.key == key:
                return s
        raise ParameterError(f"step must be one of {[s.key for s in self.steps]} of "
                             f"exercise {self.key!r}, got {key!r}")


@dataclass
class StepResult(CheckResult):
    """A :class:`CheckResult` with the points earned out of ``max_points``."""

    points: float = 0.0
    max_points: float = 0.0

    def _repr_html_(self) -> str:
        return (super()._repr_html_()[:-len("</div>")]
                + f"<br><i>{self.points:g} / {self.max_points:g} points</i></div>")


# ---------------------------------------------------------------- exercise 1: Eq. (18)
_PAPER = preset("paper")


def _builder_case(r: float, t: float, gait: GaitParams = _PAPER):
    """Nominal bounds (5) at the prediction samples of t, R at those samples, and the
    package's restricted bounds (18) there (lateral axis)."""
    from ismpc_edu.core.footsteps import FootstepPlan
    from ismpc_edu.core.qp import HorizonBuilder
    from ismpc_edu.core.restriction import LinearRestriction

    plan = FootstepPlan.generate(gait)
    nominal = HorizonBuilder(gait, plan, None).at(t)
    restricted = HorizonBuilder(gait, plan, LinearRestriction(r))
    h = restricted.at(t)
    return (nominal.lower[:, 1].copy(), nominal.upper[:, 1].copy(), restricted.R.copy(),
            h.lower[:, 1].copy(), h.upper[:, 1].copy())


def check_linear_restriction(student: Any) -> CheckResult:
    """Step 1.1: ``R(t) = r t`` on ``t >= 0`` (Eq. 19), vectorised over t (s), in m."""
    t = np.linspace(0.0, 1.0, 21)
    return _check_function(
        "linear restriction R(t), Eq. (19)", student, lambda r, tt: r * np.maximum(tt, 0.0),
        [(0.071, t), (0.02, 0.05 * np.arange(1, 21)), (0.0, t)],
        mistakes=[("r is a slope in m/s: R must grow with t (yours falls as t grows)",
                   lambda r, tt: np.where(tt > 0, r / np.maximum(tt, 1e-300), 0.0)),
                  ("R is in metres: yours is 1000 times too large", lambda r, tt: 1e3 * r * tt)],
        rtol=1e-9, atol=1e-12, unit=" m",
        ok_message="R(t) = r t: 0.071 m after 1 s with the paper's r, more than d/2 = 0.025 m")


def check_restricted_bounds(student: Any) -> CheckResult:
    """Step 1.2: the restricted bounds (18) from the nominal ones (5) and R at the same
    samples: ``(lower + R, upper - R)``, all in m. One case is the package's own horizon
    (paper gait, r = 0.02 m/s, t_k = 1.3 s, lateral axis)."""
    lo, hi, R, want_lo, want_hi = _builder_case(0.02, 1.3)

    def ref(lo_, hi_, R_):
        return np.stack([np.asarray(lo_) + R_, np.asarray(hi_) - R_])

    def wrapped(lo_, hi_, R_):
        got = student(lo_, hi_, R_)
        return np.stack([np.asarray(got[0], dtype=float), np.asarray(got[1], dtype=float)])

    simple = (np.array([-0.025, -0.02, 0.1]), np.array([0.025, 0.03, 0.15]),
              np.array([0.0, 0.005, 0.01]))
    res = _check_function(
        "restricted ZMP bounds, Eq. (18)", wrapped if callable(student) else student, ref,
        [simple, (lo, hi, R)],
        mistakes=[("the restriction *shrinks* the box: add R to the lower bound and subtract "
                   "it from the upper one (you widened it)",
                   lambda a, b, c: np.stack([np.asarray(a) - c, np.asarray(b) + c])),
                  ("each side moves in by R (not R/2): the box loses 2 R in width",
                   lambda a, b, c: np.stack([np.asarray(a) + c / 2, np.asarray(b) - c / 2]))],
        rtol=1e-9, atol=1e-12, unit=" m")
    if res.ok:
        got = wrapped(lo, hi, R)
        agree = np.allclose(got, np.stack([want_lo, want_hi]), rtol=1e-9, atol=1e-12)
        res = CheckResult(agree, "matches the package's restricted horizon (HorizonBuilder "
                                 "with LinearRestriction(0.02) at t = 1.3 s)" if agree else
                          "right on the simple case but not on the package's horizon",
                          res.exercise)
    return res


def check_empty_time(student: Any) -> CheckResult:
    """Step 1.3: the time ``d / (2 r)`` (s) after which the restricted box is empty
    (R > d/2, Eq. 17 violated); arguments ``(r, d)`` in m/s and m."""
    return _check_function(
        "when the restricted box empties, Eq. (17)", student, lambda r, d: d / (2 * r),
        [(0.071, 0.05), (0.025, 0.05), (0.1, 0.08)],
        mistakes=[("both sides move in by R, so the width shrinks by 2R: yours empties the "
                   "box when only one side has crossed it (twice too late)",
                   lambda r, d: d / r),
                  ("check the units: yours is in m²/s, a time is in s", lambda r, d: r * d / 2)],
        rtol=1e-6, unit=" s",
        ok_message="t = d / (2 r): 0.35 s with the paper's r = 0.071 and d = 0.05 m, shorter "
                   "than T_c = 1 s (why every robust QP of Sim. 1 is infeasible)")


# ---------------------------------------------------------------- exercise 2: tune r
#: The setting of exercise 2's last step: the paper's gait with T_c = 0.2 s and the MPC
#: re-solved every delta (where Props. 1-2 can be met), Delta^max = 0.05 m/s^2.
TUNE_GAIT = _PAPER.replace(control_horizon=0.2, control_dt=0.05)
TUNE_DELTA_MAX = 0.05


def check_gamma_max(student: Any) -> CheckResult:
    """Step 2.1: gamma^max of Prop. 1, ``Delta^max e^{eta delta} / eta^2`` (m);
    arguments ``(delta_max, eta, delta)`` in m/s^2, 1/s, s."""
    def ref(dm, eta, d):
        g = _PAPER.replace(com_height=9.81 / eta**2, delta=d, control_dt=d,
                           control_horizon=10 * d, preview_horizon=20 * d)
        return gamma_max(g, dm, 1)

    return _check_function(
        "gamma^max of Prop. 1", student, ref, [(0.08, 5.4523, 0.05), (0.02, 6.14, 0.05),
                                                (0.5, 3.0, 0.1)],
        mistakes=[("that is Prop. 2's bound (constant mid-range): Prop. 1's mid-range varies, "
                   "its factor is not the one of Prop. 2",
                   lambda dm, e, d: dm * (math.exp(e * d) - 1) / e**2),
                  ("gamma is a length: check the units (yours is in m/s, not m)",
                   lambda dm, e, d: dm * math.exp(e * d) / e)],
        rtol=1e-6, unit=" m")


def check_r_interval(student: Any) -> CheckResult:
    """Step 2.2: ``(r_min, r_max)`` of Eq. (22) (printed form) and Eq. (20) in m/s;
    arguments ``(gait, delta_max, v_max)``."""
    cases = [(_PAPER, 0.08, 0.5), (TUNE_GAIT, TUNE_DELTA_MAX, 0.4), (preset("nao_dart"), 0.02, 0.3)]

    def ref(g, dm, v):
        b = restriction_slope_bounds(g, dm, 1, v)
        return np.array([b.r_min, b.r_max])

    def wrapped(g, dm, v):
        a, b = student(g, dm, v)
        return np.array([float(a), float(b)])

    return _check_function(
        "interval of r, Eqs. (22) and (20)", wrapped if callable(student) else student, ref,
        cases,
        mistakes=[("r_max: each side of the box loses R(T_c) = r T_c, the box twice that "
                   "(yours is twice too large)", lambda g, dm, v: np.array(
                       [restriction_slope_bounds(g, dm, 1, v).r_min,
                        g.zmp_box / g.control_horizon])),
                  ("r_min uses Prop. 2's gamma: Eq. (22) is Prop. 1's",
                   lambda g, dm, v: np.array([restriction_slope_bounds(g, dm, 2, v).r_min,
                                              g.zmp_box / (2 * g.control_horizon)]))],
        rtol=1e-6, unit=" m/s")


def check_choose_r(student: Any, seeds: tuple[int, ...] = (0, 1),
                   duration: float = 6.0) -> CheckResult:
    """Step 2.3: a slope r (m/s) for :data:`TUNE_GAIT` and :data:`TUNE_DELTA_MAX`, verified
    in closed loop: for worst-case and random class members (Prop. 1's setting: varying
    mid-range, known to the controller), no QP may *lose* feasibility once feasible
    (recursive feasibility, what Prop. 1 promises), and Eq. (17) must hold (r <= r_max)."""
    name = "choose r and verify it against the adversary"
    if not callable(student):
        return CheckResult(False, "expected a function choose_r(gait, delta_max)", name)
    try:
        r = float(student(TUNE_GAIT, TUNE_DELTA_MAX))
    except NotImplementedError:
        return CheckResult(False, "not done yet: replace `raise NotImplementedError` with "
                                  "your code and run the cell again", name)
    except Exception as exc:  # noqa: BLE001 - report any error of the student's code
        return CheckResult(False, f"your function raised {type(exc).__name__}: {exc}", name)
    from ismpc_edu.studies.lip_runs import infeasibility_sweep

    printed = restriction_slope_bounds(TUNE_GAIT, TUNE_DELTA_MAX, 1)
    exact = restriction_slope_bounds(TUNE_GAIT, TUNE_DELTA_MAX, 1, form="exact")
    if not (math.isfinite(r) and r >= 0):
        return CheckResult(False, f"r must be a slope >= 0 in m/s, got {r!r}", name)
    if r > printed.r_max * (1 + 1e-9):
        return CheckResult(False, f"r = {r:.4g} m/s > r_max = d/(2 T_c) = {printed.r_max:.4g}"
                                  " m/s: Eq. (17) fails, the restricted box empties inside the"
                                  " horizon", name, {"r": r})
    sweep = infeasibility_sweep(TUNE_GAIT, delta_max=(TUNE_DELTA_MAX,), r_values=(r,),
                                kinds=("worst", "random"), seeds=seeds, duration=duration)
    lost = int(sweep.breaks.sum())
    infeasible = int(sweep.infeasible.sum())
    runs = int(sweep.breaks.size)
    details = {"r": r, "r_min_printed": printed.r_min, "r_min_exact": exact.r_min,
               "r_max": printed.r_max, "lost_feasibility": lost, "infeasible_qps": infeasible,
               "runs": runs}
    bounds = (f"r_min = {printed.r_min:.4f} (Eq. 22 as printed), {exact.r_min:.4f} (exact "
              f"for this QP), r_max = {printed.r_max:.4f} m/s")
    if lost == 0:
        extra = (f"; {infeasible} QP(s) infeasible at the start: the smaller region does not "
                 "hold the initial state (Prop. 1 assumes an initially feasible one)"
                 if infeasible else "")
        return CheckResult(True, f"r = {r:.4f} m/s: no QP lost feasibility in {runs} "
                                 f"closed loops against worst-case and random members{extra}."
                                 f" {bounds}", name, details)
    # the diagnosis names the direction and where to read on, never the bound itself
    hint = (" Your r is too small for this QP: the printed (22) treats the current ZMP as "
            "free, in the QP it is a state (notebook 05 measures the difference)."
            if r < exact.r_min else
            " Your r is large enough for the class, but the smaller region (21) must still "
            "hold the initial state.")
    return CheckResult(False, f"r = {r:.4f} m/s: feasibility was lost {lost} time(s) in "
                              f"{runs} closed loops ({infeasible} infeasible QPs).{hint} "
                              f"r_max = {printed.r_max:.4f} m/s (20).", name,
                       {"r": r, "lost_feasibility": lost, "infeasible_qps": infeasible,
                        "runs": runs})


# ------------------------------------------------------- exercise 3: Eq. (15) and the QP
_QP_CASES = [(0.03, 0.01, 0.3, 0.02, _PAPER), (-0.015, 0.0, -0.2, -0.01, _PAPER),
             (0.004, -0.002, 0.0, 0.0, preset("nao_dart"))]


def check_stability_weights(student: Any) -> CheckResult:
    """Step 3.1: the weights of the ZMP velocities in the left side of (15),
    ``e^{-i eta delta}``, i = 0..C-1 (dimensionless); arguments ``(eta, delta, C)``."""
    return _check_function(
        "weights of the stability constraint (15)", student,
        lambda eta, d, C: np.exp(-eta * d * np.arange(C)),
        [(5.4523, 0.05, 20), (6.14, 0.05, 4), (3.0, 0.1, 10)],
        mistakes=[("i runs from 0 to C-1 (the first velocity has weight 1)",
                   lambda eta, d, C: np.exp(-eta * d * np.arange(1, C + 1))),
                  ("the exponent is negative: later velocities count less",
                   lambda eta, d, C: np.exp(eta * d * np.arange(C)))],
        rtol=1e-9)


def _qp_case(xu: float, xz: float, wm: float, tail: float, gait: GaitParams):
    """The package's QP data and solution for one axis at a stated state."""
    from ismpc_edu.core.qp import HorizonMatrices, stability_rhs
    from ismpc_edu.core.solvers import make_backend
    from ismpc_edu.core.solvers.base import QPProblem

    m = HorizonMatrices.build(gait)
    b = float(stability_rhs(m, xu, xz, wm, tail))
    half = gait.zmp_box / 2
    lo = np.full(gait.C, -half) - xz
    hi = np.full(gait.C, half) - xz
    backend = make_backend("daqp", gait.C, m.weights, m.integrator)
    sol = backend.solve(QPProblem(m.weights, b, m.integrator, lo, hi))
    return m, b, lo, hi, backend, sol


def check_assembled_qp(student: Any) -> CheckResult:
    """Step 3.3: ``stability_constraint(x_u, x_z, w_m, tail, gait)`` returns ``(a, b)`` of
    (15); the QP ``min ||u||^2, a u = b, ZMP in the box`` is solved with it by the package's
    DAQP backend and must give the package's ZMP velocities (m/s, relative tolerance 1e-6,
    absolute 1e-6 m/s). The state is in m, ``w_m`` in m/s^2, ``tail`` in m/s."""
    from ismpc_edu.core.solvers.base import QPProblem

    name = "your (15) in the package's QP"
    if not callable(student):
        return CheckResult(False, "expected a function stability_constraint(...)", name)
    for case in _QP_CASES:
        m, b, lo, hi, backend, want = _qp_case(*case)
        try:
            a_s, b_s = student(*case)
        except NotImplementedError:
            return CheckResult(False, "not done yet: replace `raise NotImplementedError` with "
                                      "your code and run the cell again", name)
        except Exception as exc:  # noqa: BLE001 - report any error of the student's code
            return CheckResult(False, f"your function raised {type(exc).__name__}: {exc}",
                               name, {"case": case[:4]})
        a_s = np.asarray(a_s, dtype=float).ravel()
        if a_s.shape != m.weights.shape:
            return CheckResult(False, f"a must have C = {m.C} entries, got {a_s.size}", name)
        if not np.allclose(a_s, m.weights, rtol=1e-9):
            return CheckResult(False, "the weights a differ from e^{-i eta delta} (step 3.1)",
                               name, {"case": case[:4]})
        got = backend.solve(QPProblem(a_s, float(b_s), m.integrator, lo, hi))
        if not want.ok:  # pragma: no cover - the cases are feasible for the package
            continue
        if not got.ok or got.x is None:
            return CheckResult(False, f"with your b = {float(b_s):.6g} m/s the QP is "
                                      f"infeasible ({got.status}); the package's b is "
                                      f"{b:.6g} m/s", name, {"case": case[:4]})
        if not np.allclose(got.x, want.x, rtol=1e-6, atol=1e-6):
            return CheckResult(False, f"the QP solution differs: your b = {float(b_s):.6g}, "
                                      f"the package's b = {b:.6g} m/s (largest difference in "
                                      f"the ZMP velocities "
                                      f"{float(np.max(np.abs(got.x - want.x))):.3g} m/s)",
                               name, {"case": case[:4]})
    return CheckResult(True, f"your constraint gives the package's QP solution in "
                             f"{len(_QP_CASES)} states (paper and NAO gaits)", name)


def check_min_norm(student: Any) -> CheckResult:
    """Step 3.4: without the ZMP box, ``min ||u||^2`` s.t. ``a u = b`` has a closed form
    (m/s); arguments ``(a, b)``. The reference is the minimum-norm least-squares solution
    computed numerically (not the formula the student is asked for); one case is also
    compared with the package's QP solved with a box too wide to be active."""
    def ref(a, b):
        row = np.atleast_2d(np.asarray(a, dtype=float))
        return np.linalg.lstsq(row, np.array([float(b)]), rcond=None)[0]

    a0 = np.exp(-5.4523 * 0.05 * np.arange(20))
    res = _check_function(
        "minimum-norm solution of the stability constraint", student, ref,
        [(a0, 0.4), (np.array([1.0, 0.5, 0.25]), -0.3)],
        mistakes=[("a u = b fails for your u by the factor |a|: check the normalisation",
                   lambda a, b: np.asarray(a) * b / float(np.linalg.norm(a))),
                  ("the minimum-norm u is not constant: Lagrange's condition says which "
                   "direction it has",
                   lambda a, b: np.full(len(a), b / float(np.sum(a))))],
        rtol=1e-6, atol=1e-12, unit=" m/s")
    if not res.ok:
        return res
    from ismpc_edu.core.solvers import make_backend
    from ismpc_edu.core.solvers.base import QPProblem

    G = 0.05 * np.tril(np.ones((20, 20)))
    wide = np.full(20, 1e3)
    sol = make_backend("daqp", 20, a0, G).solve(QPProblem(a0, 0.4, G, -wide, wide))
    ok = bool(sol.ok and np.allclose(np.asarray(student(a0, 0.4), dtype=float), sol.x,
                                     rtol=1e-5, atol=1e-7))
    return CheckResult(ok, "the package's QP gives the same when the ZMP box "
                           "is not active" if ok else "differs from the package's QP with an "
                                                      "inactive box", res.exercise)


def _robust_rhs_check(student: Any) -> CheckResult:
    from ismpc_edu.course.exercises.checks import check_robust_rhs

    return check_robust_rhs(student)


# --------------------------------------------------------------------------- catalogue
EXERCISES: dict[str, Exercise] = {e.key: e for e in (
    Exercise(
        "restricted_zmp", "Build the restricted ZMP constraint", "Eqs. (17)-(20)",
        "The robust controller keeps the ZMP away from the edges of its box by a margin "
        "R(t) that grows along the horizon, so that a disturbance the controller did not "
        "foresee still finds room. You build R(t), the restricted bounds, and find when "
        "the box disappears.",
        (
            Step("linear_restriction", "the linear restriction (19)",
                 "Write `linear_restriction(r, t)`: $R(t) = r\\,t$ for $t \\ge 0$ "
                 "(`t` in s, may be a numpy array; `r` in m/s; result in m).",
                 "def linear_restriction(r, t):", 1.0,
                 ("Eq. (19): R grows linearly with the time into the horizon.",
                  "Use numpy so that an array `t` gives an array (`np.asarray`); (19) is "
                  "for t >= 0."),
                 check_linear_restriction),
            Step("restricted_bounds", "the restricted bounds (18)",
                 "Write `restricted_bounds(lower, upper, R)`: the bounds of (18) from the "
                 "nominal ones of (5) and R at the same prediction samples (arrays in m). "
                 "Return `(new_lower, new_upper)`.",
                 "def restricted_bounds(lower, upper, R):", 2.0,
                 ("Eq. (18) moves *both* bounds towards the middle of the box.",
                  "The lower bound goes up by R, the upper one comes down by R.",
                  "They are numpy arrays: the arithmetic works element by element; return the pair "
                  "(lower, upper)."),
                 check_restricted_bounds),
            Step("empty_time", "when the box empties (17)",
                 "Write `empty_time(r, d)`: the time (s) after which the restricted box of "
                 "width `d` (m) is empty under $R = r t$ (`r` in m/s).",
                 "def empty_time(r, d):", 2.0,
                 ("The restricted width is d - 2 R(t).",
                  "Solve r t = d / 2 for t."),
                 check_empty_time),
        )),
    Exercise(
        "tune_r", "Tune r for a disturbance, and verify it against the adversary",
        "Props. 1-2, Eqs. (20), (22)",
        "Proposition 1 says: if r lies between a lower bound that grows with the "
        "disturbance range Delta^max and the upper bound (20), the QP stays feasible for "
        "every member of the class (11)-(12). You compute the bounds, choose r, and the "
        "check runs the closed loop against worst-case and random class members.",
        (
            Step("gamma_max", "gamma^max of Prop. 1",
                 "Write `gamma_max(delta_max, eta, delta)`: the bound on gamma in the proof of "
                 "Prop. 1 (m), with `delta_max` in m/s², `eta` in 1/s, `delta` in s.",
                 "def gamma_max(delta_max, eta, delta):", 2.0,
                 ("It is the numerator term of (22) that carries Delta^max.",
                  "w changes by at most Delta^max per sample; over one sampling interval "
                  "the unstable mode amplifies that by e^{eta delta}, and w is an "
                  "acceleration: two factors 1/eta turn it into metres."),
                 check_gamma_max),
            Step("r_interval", "the interval of r: (22) and (20)",
                 "Write `r_interval(gait, delta_max, v_max)` returning `(r_min, r_max)` in "
                 "m/s: r_min from Eq. (22) as printed, with "
                 "$\\mu^{max} = e^{-\\eta T_p}(1 - e^{-\\eta\\delta}) v_{max}/\\eta$, and "
                 "r_max from (20). Use `gait.eta`, `gait.delta`, `gait.control_horizon`, "
                 "`gait.preview_horizon`, `gait.zmp_box`.",
                 "def r_interval(gait, delta_max, v_max):", 2.0,
                 ("(22): r_min = (gamma^max + mu^max) / (delta (1 - e^{-eta T_c})).",
                  "(20): r T_c <= d / 2.",
                  "You may call your `gamma_max` from step 1."),
                 check_r_interval),
            Step("choose_r", "choose r and verify it in closed loop",
                 "Write `choose_r(gait, delta_max)` returning the slope r (m/s) you would "
                 "use. The check calls it with the paper's gait, $T_c = 0.2$ s, the MPC "
                 "re-solved every $\\delta$, and $\\Delta^{max} = 0.05$ m/s², then runs "
                 "worst-case and random class members in closed loop: no QP may lose "
                 "feasibility once it was feasible. (Notebook 05 shows why the printed "
                 "bound may not be enough.)",
                 "def choose_r(gait, delta_max):", 3.0,
                 ("Start from your r_interval: a slope inside it satisfies (22) and (20).",
                  "The printed (22) treats the current ZMP as free; in this QP it is a state, "
                  "and the bound for the QP as posed is larger. Notebook 05 computes both "
                  "forms; `help(ismpc_edu.core.feasibility.restriction_slope_bounds)` says how.",
                  "A larger r shrinks the region (21): the first QP may then be infeasible "
                  "for the initial state, which Prop. 1 excludes by assumption."),
                 check_choose_r),
        )),
    Exercise(
        "stability_constraint", "Build the robust stability constraint and solve the QP",
        "Eqs. (7), (15)",
        "The stability constraint is one linear equality on the C ZMP velocities of the "
        "control horizon. You build its left side and right side, hand them to the "
        "package's QP solver and compare with the controller's own QP.",
        (
            Step("stability_weights", "the left side of (15)",
                 "Write `stability_weights(eta, delta, C)`: the C weights of the ZMP "
                 "velocities in (15) (a numpy array, dimensionless).",
                 "def stability_weights(eta, delta, C):", 1.0,
                 ("(15): sum_{i=0}^{C-1} e^{-i eta delta} xdot_z^{k+i} = ...",
                  "`np.arange(C)` gives i = 0..C-1, and numpy's `exp` works on the whole array."),
                 check_stability_weights),
            Step("robust_rhs", "the right side of (15)",
                 "Write `robust_rhs(x_u, x_z, w_m, tail, eta, delta)` (m/s): positions in "
                 "m, `w_m` in m/s², `tail` in m/s.",
                 "def robust_rhs(x_u, x_z, w_m, tail, eta, delta):", 2.0,
                 ("(15) is (7) with x_u replaced by x_u + w_m / eta^2.",
                  "Start from the right side of (7) (exercise 2.1 of notebook 02) and make "
                  "that one replacement inside its parenthesis."),
                 _robust_rhs_check),
            Step("stability_constraint", "your (15) in the package's QP",
                 "Write `stability_constraint(x_u, x_z, w_m, tail, gait)` returning "
                 "`(a, b)` from your two functions (use `gait.eta`, `gait.delta`, "
                 "`gait.C`). The check solves the QP with the package's DAQP backend "
                 "with your constraint and the ZMP box, and compares with the package.",
                 "def stability_constraint(x_u, x_z, w_m, tail, gait):", 2.0,
                 ("Call `stability_weights(gait.eta, gait.delta, gait.C)` and "
                  "`robust_rhs(...)`.",),
                 check_assembled_qp),
            Step("min_norm", "the QP without the box",
                 "Write `min_norm(a, b)`: the minimiser of $\\|u\\|^2$ subject to "
                 "$a^T u = b$ only (m/s).",
                 "def min_norm(a, b):", 2.0,
                 ("Lagrange: 2 u = lambda a, so u is parallel to a.",
                  "Put u = c a into a^T u = b and solve for c."),
                 check_min_norm),
        )),
)}


def exercise(key: str) -> Exercise:
    """The exercise named ``key`` (see :data:`EXERCISES`)."""
    if key not in EXERCISES:
        raise ParameterError(f"exercise must be one of {sorted(EXERCISES)}, got {key!r}")
    return EXERCISES[key]


def check_step(exercise_key: str, step_key: str, student: Any) -> StepResult:
    """Check one step; the result carries the points earned (all or nothing)."""
    st = exercise(exercise_key).step(step_key)
    res = st.check(student)
    return StepResult(res.ok, res.message, f"{exercise_key} · {st.title}", res.details,
                      points=st.points if res.ok else 0.0, max_points=st.points)


@dataclass(frozen=True)
class Hints:
    """Hints of a step as collapsed HTML blocks: each opens on a click, without a kernel
    (also in nbviewer and in the static site)."""

    exercise: str
    step: str
    hints: tuple[str, ...]

    def _repr_html_(self) -> str:
        return hints_html(self.hints)

    def __repr__(self) -> str:
        return "\n".join(f"Hint {i}: {h}" for i, h in enumerate(self.hints, 1))


def hints_html(hints: tuple[str, ...]) -> str:
    """``<details>`` blocks, one per hint (JupyterLab renders them in Markdown too)."""
    def body(h: str) -> str:  # `code` as in Markdown (not rendered inside HTML blocks)
        return re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(h))

    return "".join(f"<details><summary><b>Hint {i}</b></summary>{body(h)}</details>"
                   for i, h in enumerate(hints, 1))


def hints(exercise_key: str, step_key: str) -> Hints:
    """The hints of a step, to reveal one at a time."""
    st = exercise(exercise_key).step(step_key)
    return Hints(exercise_key, step_key, st.hints)

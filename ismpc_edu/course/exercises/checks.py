"""Exercise checkers: run the student's function on test cases, say right or wrong and why.

Every ``check_*`` takes the student's function (or number), compares it with the
library's own computation on a few cases, recognises the usual mistakes (a sign, a
missing factor, the printed typo of the paper) and returns a :class:`CheckResult`, which
notebooks display as a green or red box. A function that still raises
``NotImplementedError`` gets a friendly "not done yet"; any other exception is reported
with its message. Nothing here imports the solutions (``course/solutions/``).
"""

from __future__ import annotations

import html
import math
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ismpc_edu.core.feasibility import gamma_max, mu_max, restriction_slope_bounds
from ismpc_edu.core.params import GaitParams, preset
from ismpc_edu.core.qp import HorizonMatrices, stability_rhs


@dataclass
class CheckResult:
    """Outcome of a check.

    Attributes
    ----------
    ok : bool
        The answer is right.
    message : str
        Why (what was expected, which mistake it looks like).
    exercise : str
        Name of the exercise.
    details : dict
        The failing case, the expected and the obtained values.
    """

    ok: bool
    message: str
    exercise: str = ""
    details: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.ok

    def _repr_html_(self) -> str:
        colour, mark = ("#1a7f37", "✔ right") if self.ok else ("#cf222e", "✘ not yet")
        bg = "#dafbe1" if self.ok else "#ffebe9"
        return (f"<div style='border-left:6px solid {colour};background:{bg};padding:8px;"
                f"font-size:16px'><b>{html.escape(self.exercise)}: {mark}</b><br>"
                f"{html.escape(self.message)}</div>")

    def __repr__(self) -> str:
        return f"[{'RIGHT' if self.ok else 'WRONG'}] {self.exercise}: {self.message}"


Mistake = tuple[str, Callable[..., Any]]


def _call(fn: Callable[..., Any], args: Sequence[Any]) -> Any:
    return fn(*args)


def _close(a: Any, b: Any, rtol: float, atol: float) -> bool:
    try:
        a_arr = np.asarray(a, dtype=float)
        b_arr = np.asarray(b, dtype=float)
    except (TypeError, ValueError):
        return False
    if a_arr.shape != b_arr.shape and a_arr.size != b_arr.size:
        return False
    return bool(np.allclose(a_arr.reshape(b_arr.shape), b_arr, rtol=rtol, atol=atol))


def _check_function(name: str, student: Any, reference: Callable[..., Any],
                    cases: Sequence[Sequence[Any]], mistakes: Sequence[Mistake] = (),
                    rtol: float = 1e-6, atol: float = 1e-12, unit: str = "",
                    ok_message: str = "") -> CheckResult:
    """Compare ``student(*case)`` with ``reference(*case)`` on every case."""
    if not callable(student):
        return CheckResult(False, f"expected a function, got {type(student).__name__}", name)
    for case in cases:
        expected = reference(*case)
        try:
            got = _call(student, case)
        except NotImplementedError:
            return CheckResult(False, "not done yet: replace `raise NotImplementedError` "
                               "with your code and run the cell again", name)
        except Exception as exc:  # noqa: BLE001 - report any error of the student's code
            tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
            return CheckResult(False, f"your function raised {tb} for arguments {case!r}",
                               name, {"case": case})
        if got is None:
            return CheckResult(False, "your function returned None: did you forget `return`?",
                               name, {"case": case})
        if _close(got, expected, rtol, atol):
            continue
        for why, wrong in mistakes:
            try:
                if _close(got, wrong(*case), rtol, atol):
                    return CheckResult(False, why, name, {"case": case, "expected": expected,
                                                          "got": got})
            except Exception:  # noqa: BLE001, S112 - a mistake model may not apply
                continue
        return CheckResult(
            False, f"for arguments {tuple(case)!r} expected {_fmt(expected)}{unit} (relative "
                   f"tolerance {rtol:g}), got {_fmt(got)}{unit}", name,
            {"case": case, "expected": expected, "got": got, "rtol": rtol})
    return CheckResult(True, ok_message or f"matches the library on {len(cases)} cases", name)


def _check_value(name: str, student: Any, expected: float, mistakes: Sequence[tuple[str, float]],
                 rtol: float = 0.01, unit: str = "", ok_message: str = "") -> CheckResult:
    """Compare a number with ``expected`` to a relative tolerance ``rtol`` (default 1 %:
    the data of the exercises have two or three significant digits, so a rounded answer
    such as 4.5 kg for 4.507 kg is right)."""
    if student is None or student is Ellipsis:
        return CheckResult(False, "not done yet: put your number in place of `...`", name)
    try:
        v = float(student)
    except (TypeError, ValueError):
        return CheckResult(False, f"expected a number, got {student!r}", name)
    if math.isclose(v, expected, rel_tol=rtol, abs_tol=1e-12):
        return CheckResult(True, ok_message or f"{_fmt(expected)}{unit}", name)
    for why, wrong in mistakes:
        if math.isclose(v, wrong, rel_tol=rtol, abs_tol=1e-12):
            return CheckResult(False, why, name, {"expected": expected, "got": v})
    return CheckResult(False, f"expected about {_fmt(expected)}{unit} (within "
                              f"{rtol * 100:g} %), got {_fmt(v)}{unit}",
                       name, {"expected": expected, "got": v, "rtol": rtol})


def _fmt(x: Any) -> str:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return repr(x)
    if a.ndim == 0:
        return f"{float(a):.6g}"
    return np.array2string(a, precision=5)


# ------------------------------------------------------------------------- notebook 00
def check_eta(student: Callable[[float, float], float]) -> CheckResult:
    """Exercise 0.1: the LIP's natural frequency ``eta = sqrt(g / z_c)`` of Eq. (1), in 1/s;
    arguments ``(com_height, gravity)`` in m and m/s^2."""
    return _check_function(
        "eta of the LIP, Eq. (1)", student, lambda z, g: math.sqrt(g / z),
        [(0.33, 9.81), (0.26, 9.81), (1.0, 9.81), (0.8, 1.62)],
        mistakes=[("upside down: yours has units of s, eta is a frequency (1/s)",
                   lambda z, g: math.sqrt(z / g)),
                  ("yours is eta squared (1/s^2): eta itself is in 1/s", lambda z, g: g / z)],
        rtol=1e-6, unit=" 1/s",
        ok_message="eta = sqrt(g / z_c): 5.45 1/s for the paper's NAO (z_c = 0.33 m), "
                   "6.14 1/s for ours (0.26 m)")


# ------------------------------------------------------------------------- notebook 01
_LIP_CASES = [(0.02, 0.1, 5.4523), (-0.01, 0.3, 3.0), (0.0, -0.2, 7.0),
              (np.array([0.0, 0.05]), np.array([0.1, -0.1]), 5.0)]


def check_divergent_component(student: Callable[[Any, Any, float], Any]) -> CheckResult:
    """Exercise 1.1: ``x_u = x_c + xdot_c / eta``, Eq. (2)."""
    return _check_function(
        "divergent component, Eq. (2)", student, lambda x, v, e: x + v / e, _LIP_CASES,
        mistakes=[
            ("that is x_s = x_c - xdot_c/eta, the *convergent* component (3); x_u adds the "
             "velocity term", lambda x, v, e: x - v / e),
            ("the velocity must be divided by eta (x_u is a position in metres: xdot_c/eta "
             "has units (m/s)/(1/s) = m)", lambda x, v, e: x + v * e),
            ("you returned the velocity term only: x_u is a position of the CoM plus that "
             "term", lambda x, v, e: v / e),
        ], unit=" m", ok_message="x_u = x_c + xdot_c/eta: the CoM 'plus where its velocity "
                                 "takes it'")


def check_doubling_time(student: Callable[[float], float]) -> CheckResult:
    """Exercise 1.2: with the ZMP still, ``x_u - x_z`` grows as ``e^{eta t}``: it doubles
    after ``ln 2 / eta``."""
    return _check_function(
        "doubling time of x_u - x_z", student, lambda e: math.log(2) / e,
        [(5.4523,), (3.0,), (9.9,)],
        mistakes=[
            ("1/eta is the time constant (growth by e = 2.718), not the doubling time",
             lambda e: 1 / e),
            ("units: eta is in 1/s, yours is in 1/s too, not in s",
             lambda e: math.log(2) * e),
        ], unit=" s", ok_message="t = ln 2 / eta (0.127 s for the paper's NAO: the CoM runs "
                                 "away fast)")


# ------------------------------------------------------------------------- notebook 02
def _gain(eta: float, delta: float) -> float:
    return eta / (1 - math.exp(-eta * delta))


_RHS_CASES = [(0.03, 0.01, 0.2, 5.4523, 0.05), (-0.02, 0.0, -0.1, 5.4523, 0.05),
              (0.1, 0.12, 0.0, 3.0, 0.1)]


def check_stability_rhs(student: Callable[..., float]) -> CheckResult:
    """Exercise 2.1: the right-hand side of the stability constraint (7),
    ``- tail + eta / (1 - e^{-eta delta}) (x_u - x_z)``; arguments
    ``(x_u, x_z, tail, eta, delta)``."""
    def ref(xu, xz, tail, eta, delta):
        m = _mats(eta, delta)
        return float(stability_rhs(m, xu, xz, 0.0, tail))

    return _check_function(
        "right-hand side of Eq. (7)", student, ref, _RHS_CASES,
        mistakes=[
            ("the tail enters with a minus sign: it is moved to the right-hand side of (7)",
             lambda xu, xz, tail, eta, delta: tail + _gain(eta, delta) * (xu - xz)),
            ("the factor is eta / (1 - e^{-eta delta}), with a minus in the exponent",
             lambda xu, xz, tail, eta, delta: -tail + eta / (1 - math.exp(eta * delta))
             * (xu - xz)),
            ("it is x_u - x_z (the divergent component minus the current ZMP), not x_z - x_u",
             lambda xu, xz, tail, eta, delta: -tail + _gain(eta, delta) * (xz - xu)),
            ("the anticipative tail is missing",
             lambda xu, xz, tail, eta, delta: _gain(eta, delta) * (xu - xz)),
        ], unit=" m/s")


def _mats(eta: float, delta: float) -> HorizonMatrices:
    g = 9.81
    gait = preset("paper").replace(com_height=g / eta**2, delta=delta, control_dt=delta,
                                   control_horizon=delta * 10, preview_horizon=delta * 20)
    return HorizonMatrices.build(gait)


# ------------------------------------------------------------------------- notebook 03
_RRHS_CASES = [(0.03, 0.01, 0.71, 0.2, 5.4523, 0.05), (-0.02, 0.0, -0.3, -0.1, 5.4523, 0.05),
               (0.1, 0.12, 0.2, 0.0, 3.0, 0.1)]


def check_robust_rhs(student: Callable[..., float]) -> CheckResult:
    """Exercise 3.1: the right-hand side of the robust stability constraint (15),
    ``- tail + eta / (1 - e^{-eta delta}) (x_u - x_z + w_m / eta^2)``; arguments
    ``(x_u, x_z, w_m, tail, eta, delta)``."""
    def ref(xu, xz, wm, tail, eta, delta):
        return float(stability_rhs(_mats(eta, delta), xu, xz, wm, tail))

    return _check_function(
        "right-hand side of Eq. (15)", student, ref, _RRHS_CASES,
        mistakes=[
            ("w_m is an acceleration: it enters as w_m / eta^2 (metres), not w_m / eta",
             lambda xu, xz, wm, tail, eta, delta: -tail + _gain(eta, delta)
             * (xu - xz + wm / eta)),
            ("sign of w_m: Eq. (14) moves + w_m/eta^2 next to x_u (the push shifts where x_u "
             "may be by - w_m/eta^2)",
             lambda xu, xz, wm, tail, eta, delta: -tail + _gain(eta, delta)
             * (xu - xz - wm / eta**2)),
            ("this is the nominal constraint (7): the mid-range disturbance w_m is missing",
             lambda xu, xz, wm, tail, eta, delta: -tail + _gain(eta, delta) * (xu - xz)),
            ("w_m / eta^2 must be inside the parenthesis, multiplied by eta/(1 - e^{-eta delta})",
             lambda xu, xz, wm, tail, eta, delta: -tail + _gain(eta, delta) * (xu - xz)
             + wm / eta**2),
            ("the tail enters with a minus sign",
             lambda xu, xz, wm, tail, eta, delta: tail + _gain(eta, delta)
             * (xu - xz + wm / eta**2)),
        ], unit=" m/s")


def check_lean(student: Any, w: float = 0.71, com_height: float = 0.33,
               gravity: float = 9.81) -> CheckResult:
    """Exercise 3.2: steady lateral offset ``x_c - x_z`` of the CoM from the ZMP under a
    constant known push ``w`` (m), from (9) with ``xddot_c = 0``: ``-w / eta^2``."""
    eta2 = gravity / com_height
    exp = -w / eta2
    return _check_value(
        f"lean under w = {w:g} m/s^2", student, exp,
        mistakes=[("sign: the CoM leans *against* the push", -exp),
                  ("yours has units of m/s: a lean is a length (m)", -w / math.sqrt(eta2)),
                  ("answer in metres, not millimetres", exp * 1e3)],
        unit=" m", ok_message=f"x_c - x_z = -w/eta^2 = {exp * 1e3:.1f} mm: leaning against "
                              "the disturbance")


def check_nominal_drift(student: Any) -> CheckResult:
    """Exercise 3.3: ``nominal_drift_time(w, eta, d)``, the time (s) from the onset of a
    constant push ``w`` (m/s^2) to nominal IS-MPC's first infeasible QP, from Eq. (10)
    (the ZMP of the unpushed walk kept, the deviation of ``x_u`` against the box width
    ``d`` in m); on success, the prediction is compared with the LIP closed loop."""
    from ismpc_edu.studies.lip_runs import nominal_drift, nominal_drift_time

    g = preset("paper")
    res = _check_function(
        "time to nominal's first infeasible QP, from Eq. (10)", student,
        nominal_drift_time,
        [(0.71, g.eta, g.zmp_box), (0.2, g.eta, g.zmp_box), (1.0, 6.14, 0.08)],
        mistakes=[("the ZMP can follow x_u across the whole box, not half of it",
                   lambda w, e, d: math.log(1 + e**2 * d / 2 / w) / e),
                  ("at the onset the deviation of x_u is zero: check your solution of (10) "
                   "at t = 0",
                   lambda w, e, d: math.log(e**2 * d / w) / e),
                  ("check the units: w / eta is a velocity, the deviation of x_u is a length",
                   lambda w, e, d: math.log(1 + e * d / w) / e)],
        rtol=1e-6, unit=" s")
    if not res.ok:
        return res
    drift = nominal_drift(g, pushes=(0.2, 0.71))
    said = "; ".join(f"w = {p.w:g}: predicted {p.predicted_s:.2f} s, LIP {p.measured_s:.2f} s"
                     for p in drift.points if p.measured_s is not None)
    return CheckResult(True, f"right. Against the LIP closed loop (paper gait, push from "
                             f"{drift.onset:g} s): {said}.", res.exercise,
                       {"points": [p.__dict__ for p in drift.points]})


# ------------------------------------------------------------------------- notebook 04
def _shrink(r: float, eta: float, tc: float) -> float:
    return r / eta * (1 - math.exp(-eta * tc) * (1 + eta * tc))


def check_restriction_shrink(student: Callable[[float, float, float], float]) -> CheckResult:
    """Exercise 4.1: how much a linear restriction ``R = r t`` shrinks each side of the
    feasibility region: ``eta int_0^{T_c} e^{-eta tau} r tau dtau`` (closed form)."""
    def ref(r, eta, tc):
        from ismpc_edu.core.restriction import LinearRestriction

        return LinearRestriction(r).weighted_integral(eta, tc, n=20001)

    return _check_function(
        "shrinkage of the region (21) by R = r t", student, ref,
        [(0.071, 5.4523, 1.0), (0.02, 5.4523, 0.2), (0.05, 3.0, 1.5)],
        mistakes=[
            ("this is Eq. (21) as printed, without the factor eta in front of the integral: "
             "R is in metres and so is the region, so eta must be there (it comes from the "
             "eta of Eq. (8))", lambda r, eta, tc: _shrink(r, eta, tc) / eta),
            ("check the integral of tau e^{-eta tau} over [0, T_c]: integrate by parts",
             lambda r, eta, tc: r * tc * (1 - math.exp(-eta * tc))),
            ("that is R(T_c) = r T_c, the restriction at the end of the horizon; the region "
             "shrinks by its exponentially weighted average", lambda r, eta, tc: r * tc),
        ], rtol=1e-4, unit=" m",
        ok_message="(r/eta)(1 - e^{-eta T_c}(1 + eta T_c)): 12.7 mm per side for r = 0.071")


def check_r_min(student: Callable[[GaitParams, float, float], float]) -> CheckResult:
    """Exercise 4.2: the lower bound of Eq. (22),
    ``(Delta e^{eta delta} / eta^2 + mu^max) / (delta (1 - e^{-eta T_c}))``;
    arguments ``(gait, delta_max, v_max)``."""
    g0 = preset("paper")
    cases = [(g0, 0.08, 0.5), (g0.replace(control_horizon=0.2), 0.05, 0.5),
             (preset("nao_dart"), 0.02, 0.4)]

    def ref(g, dm, v):
        return restriction_slope_bounds(g, dm, 1, v).r_min

    def prop2(g, dm, v):
        return restriction_slope_bounds(g, dm, 2, v).r_min

    def no_mu(g, dm, v):
        return gamma_max(g, dm, 1) / (g.delta * (1 - math.exp(-g.eta * g.control_horizon)))

    def no_exp(g, dm, v):
        return (dm / g.eta**2 + mu_max(g, v)) / (g.delta * (1 - math.exp(-g.eta
                                                                         * g.control_horizon)))

    return _check_function(
        "lower bound on r, Eq. (22)", student, ref, cases,
        mistakes=[
            ("that is Eq. (23) (Prop. 2, constant mid-range): Eq. (22) has e^{eta delta}, "
             "not e^{eta delta} - 1", prop2),
            ("mu^max (the tail mismatch) is missing: tiny here, but part of (22)", no_mu),
            ("the factor e^{eta delta} of gamma^max is missing", no_exp),
        ], rtol=1e-6, unit=" m/s", ok_message=_r_min_message(g0))


def _r_min_message(g: GaitParams) -> str:
    """Exercise 4.2's success message: the paper's r is (22)'s r_min, and it breaks (20)."""
    b = restriction_slope_bounds(g, 0.08, 1, 0.5)
    return (f"r_min = {b.r_min:.4f} m/s for Delta^max = 0.08: the r the paper uses (0.071) "
            f"— above r_max = d / (2 T_c) = {b.r_max:.4f} m/s of Eq. (20), so with T_c = "
            f"{g.control_horizon:g} s Prop. 1's interval is empty and the restricted box "
            "empties inside the horizon (notebook 04)")


# ------------------------------------------------------------------------- notebook 05
def check_tolerable_delta_max(student: Callable[[GaitParams, int], float]) -> CheckResult:
    """Exercise 5.1: the largest Delta^max for which (22)/(23) can hold (remark after
    Prop. 2: equate both sides with ``r = d / (2 T_c)``); arguments
    ``(gait, proposition)``; use v_max of the generated plan."""
    g0 = preset("paper")
    cases = [(g0, 1), (g0, 2), (g0.replace(control_horizon=0.2), 1)]

    def ref(g, p):
        return restriction_slope_bounds(g, 1.0, p).delta_max_tolerable

    def swapped(g, p):
        return restriction_slope_bounds(g, 1.0, 3 - p).delta_max_tolerable

    return _check_function(
        "tolerable Delta^max", student, ref, cases,
        mistakes=[("you used the other proposition's gamma bound (Prop. 1: e^{eta delta}, "
                   "Prop. 2: e^{eta delta} - 1)", swapped)],
        rtol=1e-5, unit=" m/s^2", ok_message="0.028 (Prop. 1) and 0.118 m/s^2 (Prop. 2) "
                                             "with the paper's T_c = 1 s")


# ------------------------------------------------------------------------- notebook 06
def check_implied_mass(student: Any) -> CheckResult:
    """Exercise 6.1: the mass implied by '3.2 N corresponds to w = 0.71 m/s^2'."""
    return _check_value(
        "mass implied by 3.2 N <-> 0.71 m/s^2", student, 3.2 / 0.71,
        mistakes=[("upside down: F = m w (yours is w / F)", 0.71 / 3.2),
                  ("F = m w: solve it for m (yours is F w)", 3.2 * 0.71)],
        unit=" kg", ok_message="4.51 kg, lighter than the 5.1954 kg of the NAO H25 model: "
                               "with the real mass, 3.2 N gives 0.616 m/s^2")


def check_gamma_prop2(student: Callable[[float, float, float], float]) -> CheckResult:
    """Exercise 6.2: the bound on gamma of Prop. 2,
    ``(1/eta) int_{t_k}^{t_{k+1}} e^{eta (t_{k+1} - tau)} Delta dtau``; arguments
    ``(delta_max, eta, delta)``."""
    def ref(dm, eta, d):
        return dm * (math.exp(eta * d) - 1) / eta**2

    return _check_function(
        "gamma bound of Prop. 2", student, ref,
        [(0.28, 5.4523, 0.05), (0.1, 3.0, 0.1), (1.0, 6.14, 0.05)],
        mistakes=[
            ("that is the bound printed in the proof of Prop. 2, with an extra e^{eta delta}: "
             "integrate the exponential over one delta again",
             lambda dm, eta, d: dm * math.exp(eta * d) * (math.exp(eta * d) - 1) / eta**2),
            ("that is the bound of Prop. 1 (mid-range changing)",
             lambda dm, eta, d: dm * math.exp(eta * d) / eta**2),
        ], unit=" m", ok_message="Delta (e^{eta delta} - 1)/eta^2, as in Eq. (23): the proof's "
                                 "printed bound has a typo")


# ------------------------------------------------------------------------- notebooks 07-08
def check_push_force(student: Callable[[float, float], float]) -> CheckResult:
    """Exercise 7.1: the force that gives the LIP disturbance ``w`` on a robot of mass ``m``
    (Eq. 9 is per unit mass): ``F = m w``; arguments ``(mass, w)``."""
    return _check_function(
        "push force for a disturbance w", student, lambda m, w: m * w,
        [(5.1954, 0.71), (4.5, 0.71), (60.0, 0.3)],
        mistakes=[("F = m w (Newton): yours divides instead", lambda m, w: w / m),
                  ("F = m w (Newton): yours divides instead (m / w)", lambda m, w: m / w)],
        unit=" N", ok_message="F = m w: 3.69 N on the 5.1954 kg NAO (the paper's 3.2 N "
                              "assumes 4.5 kg)")


def check_ramp_disturbance(student: Callable[[float, float], float]) -> CheckResult:
    """Exercise 8.1: the sagittal disturbance of a ramp of slope ``theta`` (degrees,
    positive uphill): ``w = -g sin(theta)``; arguments ``(slope_deg, gravity)``."""
    return _check_function(
        "ramp disturbance", student, lambda s, g: -g * math.sin(math.radians(s)),
        [(1.6, 9.81), (-1.6, 9.81), (5.0, 9.81), (0.3, 1.62)],
        mistakes=[
            ("sign: walking uphill decelerates the CoM",
             lambda s, g: g * math.sin(math.radians(s))),
            ("the angle is in degrees: convert with math.radians before the sine",
             lambda s, g: -g * math.sin(s)),
            ("not tan: the gravity component along the slope is another function of the "
             "angle (close for small slopes, but not equal)",
             lambda s, g: -g * math.tan(math.radians(s))),
        ], rtol=1e-6, unit=" m/s^2",
        ok_message="w = -g sin(theta): +-0.274 m/s^2 for +-1.6 deg (the paper rounds to 0.28)")


ALL_CHECKS: dict[str, Callable[..., CheckResult]] = {
    "eta": check_eta,
    "divergent_component": check_divergent_component,
    "doubling_time": check_doubling_time,
    "stability_rhs": check_stability_rhs,
    "robust_rhs": check_robust_rhs,
    "lean": check_lean,
    "nominal_drift": check_nominal_drift,
    "restriction_shrink": check_restriction_shrink,
    "r_min": check_r_min,
    "tolerable_delta_max": check_tolerable_delta_max,
    "implied_mass": check_implied_mass,
    "gamma_prop2": check_gamma_prop2,
    "push_force": check_push_force,
    "ramp_disturbance": check_ramp_disturbance,
}

"""Exercise checkers accept the solutions and reject wrong answers with a helpful message."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ismpc_edu.course.exercises import ALL_CHECKS, CheckResult, checks
from ismpc_edu.course.exercises.solutions_source import load_solutions

sol = load_solutions("single_step")

SOLUTIONS = {
    "eta": sol.eta,
    "divergent_component": sol.divergent_component,
    "doubling_time": sol.doubling_time,
    "stability_rhs": sol.stability_rhs,
    "robust_rhs": sol.robust_rhs,
    "lean": sol.lean(),
    "nominal_drift": sol.nominal_drift,
    "restriction_shrink": sol.restriction_shrink,
    "r_min": sol.r_min,
    "tolerable_delta_max": sol.tolerable_delta_max,
    "implied_mass": sol.IMPLIED_MASS,
    "gamma_prop2": sol.gamma_prop2,
    "push_force": sol.push_force,
    "ramp_disturbance": sol.ramp_disturbance,
}


def test_every_checker_has_a_solution():
    assert set(SOLUTIONS) == set(ALL_CHECKS)


@pytest.mark.parametrize("name", sorted(ALL_CHECKS))
def test_solution_is_accepted(name):
    res = ALL_CHECKS[name](SOLUTIONS[name])
    assert isinstance(res, CheckResult)
    assert res.ok, res.message
    assert "right" in res._repr_html_()


def _stub(*_args):
    raise NotImplementedError


@pytest.mark.parametrize("name", sorted(k for k in ALL_CHECKS
                                        if callable(SOLUTIONS[k])))
def test_unfinished_function_says_not_done(name):
    res = ALL_CHECKS[name](_stub)
    assert not res.ok and "not done yet" in res.message


@pytest.mark.parametrize("name", ["lean", "implied_mass"])
def test_unfinished_number_says_not_done(name):
    res = ALL_CHECKS[name](...)
    assert not res.ok and "not done yet" in res.message


def _gain(eta, delta):
    return eta / (1 - math.exp(-eta * delta))


WRONG = [
    ("divergent_component", lambda x, v, e: x - v / e, "convergent"),
    ("divergent_component", lambda x, v, e: x + v * e, "divided by eta"),
    ("doubling_time", lambda e: 1 / e, "time constant"),
    ("stability_rhs", lambda xu, xz, tail, eta, d: tail + _gain(eta, d) * (xu - xz),
     "minus sign"),
    ("stability_rhs", lambda xu, xz, tail, eta, d: _gain(eta, d) * (xu - xz), "tail"),
    ("robust_rhs", lambda xu, xz, wm, tail, eta, d: -tail + _gain(eta, d) * (xu - xz + wm / eta),
     "w_m / eta^2"),
    ("robust_rhs", lambda xu, xz, wm, tail, eta, d: -tail + _gain(eta, d) * (xu - xz),
     "nominal constraint (7)"),
    ("robust_rhs", lambda xu, xz, wm, tail, eta, d: -tail + _gain(eta, d) * (xu - xz - wm / eta**2),
     "sign of w_m"),
    ("restriction_shrink", lambda r, eta, tc: sol.restriction_shrink(r, eta, tc) / eta,
     "Eq. (21) as printed"),
    ("r_min", lambda g, dm, v: checks.restriction_slope_bounds(g, dm, 2, v).r_min, "Eq. (23)"),
    ("gamma_prop2", lambda dm, eta, d: dm * math.exp(eta * d) * (math.exp(eta * d) - 1) / eta**2,
     "printed in the proof"),
    ("push_force", lambda m, w: w / m, "F = m w"),
    ("nominal_drift", lambda w, e, d: math.log(1 + e**2 * d / 2 / w) / e, "half"),
    ("nominal_drift", lambda w, e, d: math.log(e**2 * d / w) / e, "t = 0"),
    ("nominal_drift", lambda w, e, d: math.log(1 + e * d / w) / e, "units"),
    ("ramp_disturbance", lambda s, g: g * math.sin(math.radians(s)), "sign"),
    ("ramp_disturbance", lambda s, g: -g * math.sin(s), "degrees"),
    ("ramp_disturbance", lambda s, g: -g * math.tan(math.radians(s)), "tan"),
]


@pytest.mark.parametrize("name,wrong,hint", WRONG, ids=[f"{w[0]}-{w[2]}" for w in WRONG])
def test_known_mistake_is_rejected_with_its_reason(name, wrong, hint):
    res = ALL_CHECKS[name](wrong)
    assert not res.ok
    assert hint in res.message, res.message


def test_wrong_numbers_are_diagnosed():
    lean = sol.lean()
    assert "sign" in checks.check_lean(-lean).message
    assert "millimetres" in checks.check_lean(lean * 1e3).message
    assert "upside down" in checks.check_implied_mass(0.71 / 3.2).message
    assert not checks.check_lean(0.5).ok


def test_unknown_mistake_reports_the_failing_case():
    res = checks.check_divergent_component(lambda x, v, e: x + 2 * v / e)
    assert not res.ok and "expected" in res.message and "got" in res.message


def test_errors_and_missing_return_are_reported():
    def raises(x, v, e):
        return {}["nope"]

    def no_return(x, v, e):
        x + v / e  # noqa: B018 - the mistake under test

    assert "KeyError" in checks.check_divergent_component(raises).message
    assert "return" in checks.check_divergent_component(no_return).message
    assert "expected a function" in checks.check_divergent_component(3.0).message


def test_divergent_component_checker_uses_arrays():
    seen = []

    def spy(x, v, e):
        seen.append(isinstance(x, np.ndarray))
        return x + v / e

    assert checks.check_divergent_component(spy).ok
    assert any(seen), "the checker should also try numpy arrays"


def test_solutions_are_not_in_the_checkers():
    import inspect

    assert "solutions" not in inspect.getsource(checks).split('"""', 2)[2].replace(
        "ismpc_edu.course.exercises.solutions", "")


def test_implied_mass_accepts_a_rounded_answer_and_states_the_tolerance():
    """3.2 N / 0.71 m/s^2 = 4.507 kg: the data have 2-3 significant digits, so 4.5 kg is
    right (within 1 %), 4.4 kg is not, and the message says the tolerance and the unit."""
    assert checks.check_implied_mass(4.5).ok
    assert checks.check_implied_mass(4.51).ok
    res = checks.check_implied_mass(4.4)
    assert not res.ok
    assert "1 %" in res.message and "kg" in res.message


def test_nominal_drift_prediction_against_the_lip():
    """Eq. (10)'s first-order time to nominal's first infeasible QP is within 20 % of the
    LIP closed loop for pushes well above the threshold, and the threshold lies between
    0.05 (nominal walks on, every QP feasible) and 0.06 m/s^2."""
    from ismpc_edu.studies.lip_runs import nominal_drift

    drift = nominal_drift()
    assert drift.threshold == (0.05, 0.06)
    by_w = {p.w: p for p in drift.points}
    for w in (0.1, 0.2, 0.4, 0.71, 1.0):
        assert by_w[w].measured_s is not None and abs(by_w[w].error) < 0.2, by_w[w]
        assert by_w[w].fell
    # stronger pushes fail sooner, in the prediction and on the LIP
    strong = [by_w[w] for w in (0.1, 0.2, 0.4, 0.71, 1.0)]
    assert all(a.measured_s > b.measured_s for a, b in zip(strong[:-1], strong[1:], strict=True))
    assert all(a.predicted_s > b.predicted_s for a, b in zip(strong[:-1], strong[1:], strict=True))
    # near the threshold the first-order model misses: the controller absorbs the push
    assert by_w[0.06].measured_s > 2 * by_w[0.06].predicted_s
    res = checks.check_nominal_drift(sol.nominal_drift)
    assert res.ok and "LIP" in res.message


def test_diagnoses_do_not_state_the_answer():
    """A known mistake is named by what is wrong with it (units, sign, a factor), not by
    the formula that is right: no diagnosis writes out a solution's expression."""
    import ast
    import inspect

    answers = ("sqrt(g / z_c)", "ln(2) / eta", "x_u = x_c + xdot_c/eta", "= -w/eta^2",
               "m = F / w", "F = m w, so", "g sin(theta), not", "(1 - e^{-eta T}(1 + eta T))",
               "(e^{eta delta} - 1)/eta", "solve e^(eta t) = 2")
    tree = ast.parse(inspect.getsource(checks))
    messages = [ast.literal_eval(t.elts[0]) for node in ast.walk(tree)
                if isinstance(node, ast.keyword) and node.arg == "mistakes"
                for t in node.value.elts if isinstance(t, ast.Tuple)]
    assert len(messages) > 30
    for m in messages:
        for a in answers:
            assert a not in m, f"{a!r} in the diagnosis {m!r}"

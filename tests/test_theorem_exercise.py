"""Exercise 5.2: the checker accepts a real bisection and names the usual mistakes."""

from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.course.exercises import check_r_min_by_bisection
from ismpc_edu.course.exercises.theorem_exercise import CASE, solution_r_min_by_bisection


def _bounds(g, dm, p):
    return (restriction_slope_bounds(g, dm, p, form="exact").r_min,
            restriction_slope_bounds(g, dm, p, form="paper").r_min)


def test_reference_bisection_is_right():
    res = check_r_min_by_bisection(solution_r_min_by_bisection)
    assert res.ok, res.message
    assert res.details["got"] > 1.2 * res.details["printed"]


def test_mistakes_are_named():
    printed = check_r_min_by_bisection(lambda g, dm, p: _bounds(g, dm, p)[1])
    assert not printed.ok and "printed bound" in printed.message
    tiny = check_r_min_by_bisection(lambda g, dm, p: 0.0005)
    assert not tiny.ok and "direction" in tiny.message
    big = check_r_min_by_bisection(lambda g, dm, p: 2 * _bounds(g, dm, p)[0])
    assert not big.ok and "too large" in big.message
    near = check_r_min_by_bisection(lambda g, dm, p: 1.05 * _bounds(g, dm, p)[0])
    assert not near.ok and "within" in near.message


def test_unfinished_and_broken_answers():
    def stub(g, dm, p):
        raise NotImplementedError

    assert "not done yet" in check_r_min_by_bisection(stub).message
    assert "raised ZeroDivisionError" in check_r_min_by_bisection(lambda g, dm, p: 1 / 0).message
    assert "None" in check_r_min_by_bisection(lambda g, dm, p: None).message
    assert not check_r_min_by_bisection(3.0).ok
    assert CASE["proposition"] == 2

"""The feasibility region is exact: the QP is feasible iff x_u lies inside (21).

Checked against an independent solver (cvxpy + Clarabel) on a QP built in this file from
the paper's equations (15), (18), (19): not from the implementation's gain, weights, tail
or bounds."""

import math

import cvxpy as cp
import numpy as np
import pytest

from ismpc_edu.core.feasibility import feasibility_region, feasibility_region_paper
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.params import preset
from ismpc_edu.core.qp import HorizonBuilder
from ismpc_edu.core.restriction import LinearRestriction, NoRestriction


def qp_feasible(g, plan, r, t, x_u, z0, w_m, axis):
    """Is the QP at t_k = t feasible? Built here from the paper, not from ``qp.py``:
    decision variables u_i = xdot_z^{k+i}, i = 0..C-1; robust stability constraint (15)
    with the anticipative tail from the plan's ZMP box centres up to T_p; restricted ZMP
    constraint (18) with R(t) = r t (19) at the prediction samples t_k + i delta,
    i = 1..C (the current ZMP z0 is a state, footnote 3); solved by cvxpy + Clarabel."""
    eta, delta = math.sqrt(g.gravity / g.com_height), g.delta
    C = int(round(g.control_horizon / delta))
    P = int(round(g.preview_horizon / delta))
    i = np.arange(P)
    e = np.exp(-i * eta * delta)
    centres = plan.zmp_centre(t + delta * np.arange(P + 1))[:, axis]
    tail = np.sum(e[C:] * np.diff(centres[C:]) / delta)  # sum_{i=C}^{P-1} e^{-i eta delta} v_i
    rhs = -tail + eta / (1 - math.exp(-eta * delta)) * (x_u - z0 + w_m / eta**2)
    samples = t + delta * np.arange(1, C + 1)
    lo, hi = plan.zmp_bounds(samples)  # Eq. (5) from the footstep plan
    R = r * (samples - t)
    u = cp.Variable(C)
    z = z0 + delta * cp.cumsum(u)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(u)),
                      [e[:C] @ u == rhs, z >= lo[:, axis] + R, z <= hi[:, axis] - R])
    prob.solve(solver=cp.CLARABEL)
    return prob.status == cp.OPTIMAL


@pytest.mark.parametrize("r", [0.0, 0.02])
@pytest.mark.parametrize("t", [0.4, 1.73, 2.95])
def test_region_limits_are_the_qp_feasibility_limits(r, t):
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    builder = HorizonBuilder(g, plan, LinearRestriction(r) if r else NoRestriction())
    hz = builder.at(t)
    z0 = plan.zmp_centre(t)
    w_m = np.array([0.1, -0.3])
    reg = feasibility_region(builder, hz, z0, w_m)
    for axis in (0, 1):
        lo, hi = reg.lower[axis], reg.upper[axis]
        assert lo < hi
        eps = 1e-4
        args = (z0[axis], w_m[axis], axis)
        assert qp_feasible(g, plan, r, t, lo + eps, *args)
        assert qp_feasible(g, plan, r, t, hi - eps, *args)
        assert not qp_feasible(g, plan, r, t, lo - eps, *args)
        assert not qp_feasible(g, plan, r, t, hi + eps, *args)


def test_robust_region_shrinks_by_restriction_and_shifts_by_midrange():
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    t = 1.73
    z0 = plan.zmp_centre(t)
    nominal = feasibility_region(HorizonBuilder(g, plan), HorizonBuilder(g, plan).at(t), z0)
    b = HorizonBuilder(g, plan, LinearRestriction(0.02))
    robust = feasibility_region(b, b.at(t), z0, w_m=np.array([0.0, 0.71]))
    # the mid-range shifts the region by -w_m/eta^2 (Eq. 21)
    shrink = (nominal.upper - nominal.lower) - (robust.upper - robust.lower)
    assert np.all(shrink > 0)
    centre_shift = 0.5 * (robust.upper + robust.lower) - 0.5 * (nominal.upper + nominal.lower)
    assert centre_shift[1] == pytest.approx(-0.71 / g.eta**2, abs=1e-9)
    assert centre_shift[0] == pytest.approx(0.0, abs=1e-9)


def test_paper_integral_form_agrees_when_zmp_starts_at_the_bound():
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    r = LinearRestriction(0.02)
    t = 2.95
    b = HorizonBuilder(g, plan, r)
    hz = b.at(t)
    lo0, hi0 = plan.zmp_bounds(t)
    exact_hi = feasibility_region(b, hz, hi0).upper
    exact_lo = feasibility_region(b, hz, lo0).lower
    paper = feasibility_region_paper(g, plan, r, t, n=20001)
    # same quantity up to the sampling of the restricted bounds between grid points
    np.testing.assert_allclose(paper.upper, exact_hi, atol=2e-4)
    np.testing.assert_allclose(paper.lower, exact_lo, atol=2e-4)


def test_region_at_convenience_matches_controller_limits():
    from ismpc_edu.core.feasibility import feasibility_region_at
    from ismpc_edu.core.ismpc import ISMPC

    g = preset("paper")
    plan = FootstepPlan.generate(g)
    ctrl = ISMPC(g, plan, None)
    z = plan.zmp_centre(2.2)
    state = np.array([z, [0.0, 0.0], z])
    out = ctrl.step(2.2, state)
    reg = feasibility_region_at(g, plan, 2.2, z)
    np.testing.assert_allclose(reg.lower, out.x_u_lower, atol=1e-12)
    np.testing.assert_allclose(reg.upper, out.x_u_upper, atol=1e-12)
    np.testing.assert_array_equal(reg.contains(out.x_u), out.feasible)


def test_rho_as_written_in_the_docs():
    """rho = (1 - e^{-eta delta}) / (eta delta) with the paper's values, as the docstring
    of ismpc_edu.core.feasibility and docs/theorem_derivation.md write it (four digits)."""
    import inspect
    import math
    from pathlib import Path

    from ismpc_edu.core import feasibility
    from ismpc_edu.core.params import preset

    g = preset("paper")
    rho = (1 - math.exp(-g.eta * g.delta)) / (g.eta * g.delta)
    doc = inspect.getsource(feasibility)
    derivation = (Path(__file__).resolve().parents[1] / "docs"
                  / "theorem_derivation.md").read_text()
    assert f"({rho:.4f} with the paper's values)" in doc
    assert f"({(1 - rho) * 100:.2f} % of that" in doc
    assert f"({rho:.4f} with the paper's values)" in derivation
    assert f"({1 - rho:.4f})" in derivation
    for wrong in ("0.874 ", "0.126)", "12.6 %"):
        assert wrong not in doc and wrong not in derivation, wrong

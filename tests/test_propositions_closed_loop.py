"""Props. 1-2 in closed loop: property-based tests over members of the class (11)-(12).

Setting where the propositions apply as stated: the MPC is re-solved every delta, the
bound on r is satisfiable (T_c = 0.2 s), the state starts feasible (2 s initial double
support) and the controller knows the mid-range (oracle)."""

import warnings

from hypothesis import given, settings
from hypothesis import strategies as st

from ismpc_edu.core.disturbances import RandomClassDisturbance, check_membership
from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import RobustParams, preset
from ismpc_edu.sim.simulate import LoopOptions, simulate_lip

GAIT = preset("paper").replace(control_horizon=0.2, control_dt=0.05,
                               initial_double_support=2.0)


def run(delta_max, proposition, form, seed, worst, duration=6.0):
    b = restriction_slope_bounds(GAIT, delta_max, proposition, form=form)
    dist = RandomClassDisturbance(delta_max=delta_max, delta=GAIT.delta, duration=duration,
                                  seed=seed, step_fraction=1.0 if proposition == 1 else 0.0,
                                  worst_case=worst, midrange_bound=0.3)
    ctrl = ISMPC(GAIT, FootstepPlan.generate(GAIT),
                 RobustParams(delta_max=delta_max, r=b.r_min, proposition=proposition))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = simulate_lip(GAIT, ctrl, dist, LoopOptions(duration=duration,
                                                         midrange_source="oracle"))
    return b, dist, res


@settings(max_examples=25, deadline=None)
@given(delta_max=st.floats(0.01, 0.28), seed=st.integers(0, 10_000), worst=st.booleans())
def test_prop2_exact_bound_gives_no_infeasible_qp(delta_max, seed, worst):
    b, dist, res = run(delta_max, 2, "exact", seed, worst)
    assert b.satisfiable
    for axis in (0, 1):
        assert check_membership(res.t, res.w[:, axis], delta_max, GAIT.delta,
                                w_m=res.w_m[:, axis]).member
    assert res.feasible.all(), res.events[:3]
    assert res.summary()["internally_stable"]


@settings(max_examples=15, deadline=None)
@given(delta_max=st.floats(0.01, 0.06), seed=st.integers(0, 10_000), worst=st.booleans())
def test_prop1_exact_bound_gives_no_infeasible_qp(delta_max, seed, worst):
    b, _, res = run(delta_max, 1, "exact", seed, worst)
    assert b.satisfiable
    assert res.feasible.all(), res.events[:3]


def test_printed_bound_is_not_sufficient_worst_case():
    """Counterexample: r from Eq. (23) as printed, a worst-case class member."""
    counts = [int((~run(0.28, 2, "paper", seed, True)[2].feasible.all(axis=1)).sum())
              for seed in range(4)]
    assert sum(counts) > 0
    # and the same disturbances with the exact bound: none
    exact = [int((~run(0.28, 2, "exact", seed, True)[2].feasible.all(axis=1)).sum())
             for seed in range(4)]
    assert exact == [0, 0, 0, 0]

"""The adversaries of ismpc_edu.studies.adversaries stay inside the class (11)-(12)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ismpc_edu.core.disturbances import check_membership
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.studies.adversarial_study import run_adversary, theorem_gait
from ismpc_edu.studies.adversaries import FootstepBangBang, GreedyAdversary, make_adversary

GAIT = theorem_gait(0.2, 2.0, 0.05)
PLAN = FootstepPlan.generate(GAIT)


@settings(max_examples=8, deadline=None)
@given(kind=st.sampled_from(["greedy", "receding", "footstep"]), seed=st.integers(0, 1000),
       delta_max=st.floats(0.01, 0.5), proposition=st.sampled_from([1, 2]))
def test_every_adversary_is_a_member_of_the_class(kind, seed, delta_max, proposition):
    kw = {"lookahead": 2} if kind == "receding" else {}
    adv = make_adversary(kind, PLAN, delta_max, GAIT.delta, proposition, seed=seed, **kw)
    run = run_adversary(GAIT, 0.1, adv, 2.5, plan=PLAN)
    for axis in (0, 1):
        rep = check_membership(run.t, run.w[:, axis], delta_max, GAIT.delta,
                               w_m=run.w_m[:, axis])
        assert rep.member, rep
        # bang-bang: the deviation is at +-Delta^max once the adversary is on
        on = run.t >= adv.start
        assert np.allclose(np.abs(run.w[on, axis] - run.w_m[on, axis]), delta_max)
        if proposition == 2:
            assert np.all(run.w_m[:, axis] == 0.0)
    # replay after the run: value/midrange give what the loop applied
    for k in (0, 20, len(run.t) - 1):
        assert np.allclose(adv.value(run.t[k]), run.w[k])
        assert np.allclose(adv.midrange(run.t[k]), run.w_m[k])


def test_greedy_attacks_the_nearest_edge():
    """Against a restriction far above the bound the greedy adversary still drives the
    margin down (it is minimising it), more than a fixed-sign disturbance does."""
    adv = GreedyAdversary(delta_max=0.05, delta=GAIT.delta, proposition=2)
    greedy = run_adversary(GAIT, 0.05, adv, 4.0, plan=PLAN)
    fixed = run_adversary(GAIT, 0.05, FootstepBangBang(delta_max=0.05, delta=GAIT.delta,
                                                       proposition=2, plan=PLAN, lag=0),
                          4.0, plan=PLAN)
    on = greedy.t >= 1.0
    assert greedy.margin[on].min() < fixed.margin[on].min()


def test_footstep_bang_bang_flips_at_each_change_of_support():
    adv = FootstepBangBang(delta_max=0.1, delta=GAIT.delta, proposition=1, plan=PLAN, lag=0,
                           seed=3, start=0.0)
    ds_starts = [ph.t_start for ph in PLAN.phases if ph.kind == "ds"][1:4]
    for t in ds_starts:
        before = adv.value(t - GAIT.delta) - adv.midrange(t - GAIT.delta)
        after = adv.value(t) - adv.midrange(t)
        assert np.all(np.sign(before) == -np.sign(after))
    t = GAIT.delta * np.arange(200)
    w = np.array([adv.value(x) for x in t])
    wm = np.array([adv.midrange(x) for x in t])
    assert check_membership(t, w[:, 1], 0.1, GAIT.delta, w_m=wm[:, 1]).member
    # the mid-range walks with the sign (Prop. 1): it moves by Delta^max every interval
    assert np.allclose(np.abs(np.diff(wm[:, 1])), 0.1)


def test_adversary_parameters_are_checked():
    with pytest.raises(ParameterError, match="plan"):
        FootstepBangBang(delta_max=0.1, delta=0.05)
    with pytest.raises(ParameterError, match="proposition"):
        GreedyAdversary(proposition=3)
    with pytest.raises(ParameterError, match="adversary must be one of"):
        make_adversary("random", PLAN, 0.1, 0.05, 1)
    with pytest.raises(ParameterError, match="lookahead"):
        make_adversary("receding", PLAN, 0.1, 0.05, 1, lookahead=0)

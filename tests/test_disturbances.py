import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ismpc_edu.core.disturbances import RandomClassDisturbance, check_membership
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import preset
from ismpc_edu.sim.scenario_disturbances import ConstantPush, RampTerrain
from ismpc_edu.sim.scenarios import make_scenario

DT = 0.01


def sample(dist, duration, com=None):
    t = DT * np.arange(int(round(duration / DT)))
    w = np.array([dist.value(tt, com) for tt in t])
    wm = np.array([dist.midrange(tt, com) for tt in t])
    return t, w, wm


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), dmax=st.floats(0.01, 1.0),
       frac=st.floats(0.0, 1.0), worst=st.booleans())
def test_random_generator_members_satisfy_11_12(seed, dmax, frac, worst):
    d = RandomClassDisturbance(delta_max=dmax, delta=0.05, duration=3.0, seed=seed,
                               step_fraction=frac, worst_case=worst)
    t, w, wm = sample(d, 3.0)
    for axis in (0, 1):
        rep = check_membership(t, w[:, axis], dmax, 0.05, w_m=wm[:, axis])
        assert rep.member, rep
        assert rep.max_deviation <= dmax + 1e-12


def test_membership_detects_violations():
    t = DT * np.arange(300)
    w = np.where(t >= 1.0, 0.71, 0.0)  # a step of 0.71 in one interval
    rep = check_membership(t, w, 0.08, 0.05)
    assert not rep.member
    assert rep.first_violation_time == pytest.approx(1.0)
    assert rep.max_midrange_jump == pytest.approx(0.71)
    # a ramp-up of 0.08 per interval is allowed
    ramp = np.floor(t / 0.05 + 1e-9) * 0.08
    assert check_membership(t, ramp, 0.08, 0.05).member
    assert not check_membership(t, ramp * 1.1, 0.08, 0.05).member


def test_worst_case_uses_the_full_range():
    d = RandomClassDisturbance(delta_max=0.1, duration=2.0, worst_case=True, seed=3)
    t, w, wm = sample(d, 2.0)
    assert np.allclose(np.abs(w - wm), 0.1)


def test_push_and_ramps():
    p = ConstantPush(0.71, start=2.5, axis=1)
    assert p.value(2.49)[1] == 0.0 and p.value(2.5)[1] == pytest.approx(0.71)
    terrain = RampTerrain.random(max_slope_deg=1.6, seed=1)
    xs = np.linspace(-1, 5, 500)
    w = np.array([terrain.value(0.0, np.array([x, 0.0]))[0] for x in xs])
    assert np.max(np.abs(w)) <= 9.81 * math.sin(math.radians(1.6)) + 1e-12
    assert np.max(np.abs(w)) > 0.1  # not all flat
    uphill = RampTerrain(edges=np.array([-1.0, 1.0]), slopes_deg=np.array([1.6]))
    w_up = uphill.value(0, np.array([0.0, 0]))[0]
    # uphill decelerates: w = -g sin(theta), Sect. IV; the paper's 0.28 is 0.274 rounded up
    assert w_up == pytest.approx(-0.274, abs=1e-3)
    assert RampTerrain(edges=np.array([-1.0, 1.0]), slopes_deg=np.array([-1.6])).value(
        0, np.array([0.0, 0]))[0] == pytest.approx(-w_up, rel=1e-12)
    assert uphill.value(0, np.array([2.0, 0]))[0] == pytest.approx(w_up)  # last ramp extends
    # the ramps scenario's Delta^max covers the steepest ramp of its terrain
    sc = make_scenario("ramps", preset("paper"))
    assert sc.robust.delta_max >= abs(w_up) and sc.robust.proposition == 2
    with pytest.raises(ParameterError, match="edges"):
        RampTerrain(edges=np.array([0.0, 1.0, 2.0]), slopes_deg=np.array([1.0]))

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ismpc_edu.disturbances import ConstantPush
from ismpc_edu.footsteps import FootstepPlan
from ismpc_edu.ismpc import ISMPC
from ismpc_edu.observer import DisturbanceObserver
from ismpc_edu.params import RobustParams, preset
from ismpc_edu.simulate import LoopOptions, simulate_lip


@settings(max_examples=10, deadline=None)
@given(w=st.floats(-1.5, 1.5))
def test_observer_converges_to_constant_disturbance(w):
    """Open loop LIP with a fixed ZMP and constant w: w_hat -> w."""
    g = preset("paper")
    obs = DisturbanceObserver(g.eta, g.control_dt)
    from ismpc_edu.lip import DiscreteLIP

    plant = DiscreteLIP.build(g.eta, g.control_dt)
    s = np.zeros((3, 2))
    for _ in range(60):  # 0.6 s, the CoM runs away but the estimate must settle
        obs.update(s[0], s[1], s[2])
        s = plant.step(s, np.zeros(2), np.array([w, -w]))
    est = obs.update(s[0], s[1], s[2])
    assert est == pytest.approx([w, -w], abs=0.02 * abs(w) + 1e-3)


def test_observer_in_closed_loop_push_estimates_071():
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    ctrl = ISMPC(g, plan, RobustParams(delta_max=0.08, restriction="linear", r=0.02))
    res = simulate_lip(g, ctrl, ConstantPush(0.71, 2.5, 1),
                       LoopOptions(duration=5.0, midrange_source="observer"))
    late = res.t > 3.5
    assert np.mean(res.w_hat[late, 1]) == pytest.approx(0.71, abs=0.02)
    assert np.max(np.abs(res.w_hat[res.t < 2.4, 1])) < 0.02

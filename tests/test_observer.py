import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.observer import DisturbanceObserver
from ismpc_edu.core.params import RobustParams, preset
from ismpc_edu.sim.scenario_disturbances import ConstantPush
from ismpc_edu.sim.simulate import LoopOptions, simulate_lip


@settings(max_examples=10, deadline=None)
@given(w=st.floats(-1.5, 1.5))
def test_observer_converges_to_constant_disturbance(w):
    """Open loop LIP with a fixed ZMP and constant w: w_hat -> w."""
    g = preset("paper")
    obs = DisturbanceObserver(g.eta, g.control_dt)
    from ismpc_edu.core.lip import DiscreteLIP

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


def _lip_with_input(eta, dt, n, w, accel):
    """Exact LIP c'' = eta^2 (c - z) + a + w with the ZMP held at 0 (one axis)."""
    import scipy.linalg as sla

    m = np.zeros((3, 3))
    m[:2, :2] = [[0.0, 1.0], [eta**2, 0.0]]
    m[1, 2] = 1.0
    e = sla.expm(m * dt)
    x = np.zeros(2)
    out = []
    for k in range(n):
        x = e[:2, :2] @ x + e[:2, 2] * (w[k] + accel[k])
        out.append(x.copy())
    return np.array(out)


def test_state_observer_known_acceleration_leaves_w_with_the_external_part():
    """A swing-like known acceleration (0.7 m/s^2 at 2 Hz) on top of a constant w = -0.27:
    fed as the observer's known input, w_hat settles on w; left out, w_hat swings with it."""
    from ismpc_edu.sim.state_observer import StateObserver

    g = preset("nao_dart")
    n = 150
    t = g.control_dt * np.arange(n)
    w = np.full(n, -0.27)
    a = 0.7 * np.sin(2 * np.pi * 2.0 * t)
    xs = _lip_with_input(g.eta, g.control_dt, n, w, a)
    errs = {}
    for known in (True, False):
        obs = StateObserver(g.eta, g.control_dt)
        obs.reset((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
        est = []
        for k in range(n):
            acc = (a[k], 0.0) if known else None
            est.append(obs.update((xs[k, 0], 0.0), (xs[k, 1], 0.0), (0.0, 0.0),
                                  acceleration=acc)[3, 0])
        errs[known] = np.abs(np.array(est[60:]) - w[60:])
    assert errs[True].max() < 0.02
    assert errs[False].max() > 0.2


def test_state_observer_default_lag_is_the_documented_one():
    """StateObserverParams' docstring: to a step of w the default estimate reaches 63 % in
    0.09 s and 90 % in 0.17 s at 100 Hz (nao_dart); 3.0 in 0.03 / 0.05 s."""
    from ismpc_edu.sim.state_observer import StateObserver, StateObserverParams

    g = preset("nao_dart")
    n = 60
    xs = _lip_with_input(g.eta, g.control_dt, n, np.ones(n), np.zeros(n))
    t = g.control_dt * np.arange(1, n + 1)
    for params, t63, t90 in ((StateObserverParams(), 0.09, 0.17),
                             (StateObserverParams(disturbance_rate=3.0), 0.03, 0.05)):
        obs = StateObserver(g.eta, g.control_dt, params)
        obs.reset((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
        wh = np.array([obs.update((x[0], 0.0), (x[1], 0.0), (0.0, 0.0))[3, 0] for x in xs])
        assert t[np.argmax(wh >= 0.63)] == pytest.approx(t63, abs=1e-9)
        assert t[np.argmax(wh >= 0.9)] == pytest.approx(t90, abs=1e-9)

import numpy as np
import pytest

from ismpc_edu.core.disturbances import Disturbance
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import RobustParams, preset
from ismpc_edu.sim.scenario_disturbances import ConstantPush
from ismpc_edu.sim.simulate import LoopOptions, run_scenario, simulate_lip


def closed_loop(solver, robust, duration, disturbance, source="observer"):
    g = preset("paper")
    ctrl = ISMPC(g, FootstepPlan.generate(g), robust, solver=solver)
    return simulate_lip(g, ctrl, disturbance, LoopOptions(duration=duration,
                                                          midrange_source=source))


@pytest.mark.parametrize("robust,duration", [(None, 3.0),
                                             (RobustParams(delta_max=0.08, r=0.02), 10.0),
                                             (RobustParams(delta_max=0.08), 3.0)])
def test_daqp_and_cvxpy_agree_over_closed_loops(robust, duration):
    """Same closed loop with both backends: inputs agree to 1e-5 (state drift included).
    The nominal run diverges after the push (the loop stops), the robust ones go on."""
    dist = ConstantPush(0.71, start=1.5, axis=1)
    a = closed_loop("daqp", robust, duration, dist)
    b = closed_loop("cvxpy", robust, duration, dist)
    ua = np.diff(a.zmp, axis=0) / 0.01
    ub = np.diff(b.zmp, axis=0) / 0.01
    assert a.t.size == b.t.size >= 100
    assert np.max(np.abs(ua - ub)) <= 1e-5
    assert len(a.events) == len(b.events)


def test_nominal_undisturbed_walk_is_feasible_and_in_the_box():
    r = run_scenario("none", "nominal", duration=8.0)
    s = r.summary()
    assert s["feasible"] and s["infeasible_steps"] == 0
    assert s["max_zmp_violation"] < 1e-9  # thanks to the next-tick bound
    assert s["internally_stable"] and not s["zmp_left_foot"]
    assert s["steps_completed"] == 14


def test_nominal_fails_under_the_push_and_reports_it():
    r = run_scenario("push", "nominal", duration=10.0)
    s = r.summary()
    assert not s["feasible"]
    assert 2.5 < s["first_infeasible_time"] < 3.5
    assert not s["internally_stable"]
    assert s["zmp_left_foot"]
    ev = r.events[0]
    assert ev.axis == "y" and "region" in ev.reason
    assert not (ev.x_u_lower <= ev.x_u <= ev.x_u_upper)


def test_robust_with_papers_r_is_infeasible_but_internally_stable():
    r = run_scenario("push", "robust", duration=10.0)
    s = r.summary()
    assert r.extra["r"] == pytest.approx(0.071, abs=5e-4)
    assert s["infeasible_steps"] == 1000  # r > d / (2 T_c): the restricted box is empty
    assert "restricted box empty" in r.events[0].reason
    assert s["internally_stable"] and not s["zmp_left_foot"]
    # leaning against the disturbance: the CoM shifts opposite to the push (+y)
    assert s["mean_lateral_com_offset"] < -0.015


def test_robust_with_admissible_r_leans_and_stays_feasible_longer():
    rp = RobustParams(delta_max=0.08, r=0.025)
    r = run_scenario("push", "robust", robust=rp, duration=10.0)
    s = r.summary()
    assert s["internally_stable"] and not s["zmp_left_foot"]
    assert s["mean_lateral_com_offset"] < -0.015
    # feasible: every QP before the push (with the paper's r = 0.071, none from t = 0),
    # and infeasible on under 5 % of the ticks after it (the paper's r: all 1000)
    paper = run_scenario("push", "robust", duration=10.0).summary()
    assert paper["first_infeasible_time"] == 0.0 and paper["infeasible_steps"] == 1000
    assert s["first_infeasible_time"] >= r.extra["push_start"] == 2.5
    assert 0 < s["infeasible_steps"] < 0.05 * paper["infeasible_steps"]


def test_infeasible_qp_never_passes_garbage():
    """A state far outside the region: the event is recorded and the input is finite and
    within the fallback's relaxed bounds."""
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    ctrl = ISMPC(g, plan, None)
    c = plan.zmp_centre(2.0)
    state = np.array([c, [0.0, 3.0], c])  # huge lateral velocity
    out = ctrl.step(2.0, state)
    assert not out.feasible[1]
    ev = [e for e in ctrl.events if e.axis == "y"]
    assert len(ev) == 1 and ev[0].t == 2.0
    assert np.all(np.isfinite(out.zmp_velocity))
    z = c[1] + out.solution[:, 1].cumsum() * g.delta
    hz = out.horizon
    cap = (g.sole_width - g.zmp_box) / 2
    assert np.all(z <= hz.upper[:, 1] + cap + 1e-6)
    assert "capped" in ev[0].reason


def test_disturbance_none_zero():
    assert np.all(Disturbance().value(3.0) == 0)


class _LyingBackend:
    """Fault injection for the controller's guard (the solver is not under test here):
    wraps a real DAQP backend and shifts every solution it reports as optimal."""

    def __init__(self, inner, shift: float) -> None:
        self.inner, self.shift = inner, shift

    def solve_rows(self, lower, upper):
        x, flag = self.inner.solve_rows(lower, upper)
        return x + self.shift, flag

    def __getattr__(self, name):
        return getattr(self.inner, name)


def _rest_state(plan):
    """At rest between the feet at t = 0 (the start of every walk: feasible)."""
    c = plan.zmp_centre(0.0)
    return np.array([c, [0.0, 0.0], c])


def test_solution_that_violates_constraints_is_never_applied():
    """A solver that reports success but returns a point outside the constraints: the
    independent check rejects it for the posed QP and for the fallback, an event says
    why, and zero ZMP velocity is applied on that axis only."""
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    honest = ISMPC(g, plan, None)
    ctrl = ISMPC(g, plan, None)
    ctrl.backends[1] = _LyingBackend(ctrl.backends[1], 0.5)
    state = _rest_state(plan)
    ref = honest.step(0.0, state)
    out = ctrl.step(0.0, state)
    assert ref.feasible.all() and ref.zmp_velocity[1] != 0.0
    assert out.feasible[0] and not out.feasible[1]
    assert out.zmp_velocity[0] == ref.zmp_velocity[0]
    assert out.zmp_velocity[1] == 0.0 and np.all(out.solution[:, 1] == 0.0)
    (ev,) = ctrl.events
    assert ev.axis == "y" and ev.t == 0.0
    assert "solver failed on a feasible QP" in ev.reason
    assert "violates the relaxed bounds" in ev.reason


def test_failed_fallback_solver_is_reported():
    """A solver that fails outright (exit flag -1) on every QP: both axes record the
    failure with its status and apply zero ZMP velocity."""

    class _Failing(_LyingBackend):
        def solve_rows(self, lower, upper):
            x, _flag = self.inner.solve_rows(lower, upper)
            return x, -1

    g = preset("paper")
    plan = FootstepPlan.generate(g)
    ctrl = ISMPC(g, plan, None)
    ctrl.backends = [_Failing(b, 0.0) for b in ctrl.backends]
    out = ctrl.step(0.0, _rest_state(plan))
    assert not out.feasible.any() and np.all(out.zmp_velocity == 0.0)
    assert [e.axis for e in ctrl.events] == ["x", "y"]
    assert all("fallback solver: failed" in e.reason for e in ctrl.events)


def test_loop_stops_at_a_non_finite_state():
    """A disturbance that turns NaN at t = 1.0 s: the run ends with the last finite tick
    (recorded series all finite), instead of feeding NaN to the controller."""

    class _NanAfter(Disturbance):
        def value(self, t, com=None):
            return np.array([0.0, np.nan]) if t >= 1.0 - 1e-9 else np.zeros(2)

    g = preset("paper")
    ctrl = ISMPC(g, FootstepPlan.generate(g), None)
    r = simulate_lip(g, ctrl, _NanAfter(), LoopOptions(duration=3.0, midrange_source="zero"))
    # the tick at 1.0 s is recorded (its state is finite), the step it takes is not
    assert r.t.size == 101 and r.t[-1] == pytest.approx(1.0)
    assert np.isfinite(r.com).all() and np.isfinite(r.zmp).all()


@pytest.mark.parametrize("state,w_m,name", [
    (np.full((3, 2), np.nan), (0.0, 0.0), "state"),
    (np.zeros((2, 2)), (0.0, 0.0), "state"),
    (np.zeros((3, 2)), (np.inf, 0.0), "w_m"),
    (np.zeros((3, 2)), (0.1, 0.2, 0.3), "w_m"),
])
def test_step_rejects_bad_input_naming_it(state, w_m, name):
    g = preset("paper")
    ctrl = ISMPC(g, FootstepPlan.generate(g), RobustParams(delta_max=0.08))
    with pytest.raises(ParameterError, match=name):
        ctrl.step(0.0, state, w_m)
    assert ctrl.events == []


def test_closed_loop_rejects_a_non_finite_midrange_naming_it():
    """The loop calls the controller without re-validating the state it has just checked;
    an oracle mid-range that turns infinite still raises the ParameterError of step()."""

    class _InfMidrange(Disturbance):
        def midrange(self, t, com=None):
            return np.array([np.inf, 0.0]) if t >= 0.5 - 1e-9 else np.zeros(2)

    g = preset("paper")
    ctrl = ISMPC(g, FootstepPlan.generate(g), RobustParams(delta_max=0.08))
    with pytest.raises(ParameterError, match="w_m"):
        simulate_lip(g, ctrl, _InfMidrange(),
                     LoopOptions(duration=1.0, midrange_source="oracle"))


def _loop_both_ways(gait, plan, robust, disturbance, duration, midrange="oracle"):
    """The same LIP closed loop driven once by the readable ``ISMPC.step`` and once by
    ``FastStep``, each with its own controller: the solutions, flags and events."""
    from ismpc_edu.sim.fast_step import FastStep

    runs = []
    for fast in (False, True):
        ctrl = ISMPC(gait, plan, robust)
        stepper = FastStep(ctrl)
        state = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
        state[[0, 2]] = plan.zmp_centre(0.0)
        sols, flags = [], []
        for k in range(int(round(duration / gait.control_dt))):
            t = k * gait.control_dt
            w = np.asarray(disturbance.value(t, state[0]), dtype=float)
            w_m = np.asarray(disturbance.midrange(t, state[0]), dtype=float)
            if midrange == "zero":
                w_m = np.zeros(2)
            if fast:
                out = stepper.step_lists(t, *state.tolist(), w_m.tolist())
                sol, feas, tick = out.solution, out.feasible, out.tick_bound
                lo, hi, rel = out.x_u_lower, out.x_u_upper, out.relaxation
            else:
                o = ctrl.step(t, state, w_m)
                sol, feas, tick = o.solution.T, o.feasible.tolist(), o.tick_bound.tolist()
                lo, hi, rel = o.x_u_lower.tolist(), o.x_u_upper.tolist(), o.relaxation.tolist()
            sols.append(np.array(sol, copy=True))
            flags.append((list(feas), list(tick), list(lo), list(hi), list(rel)))
            state = ctrl.model.step(state, np.asarray(sol)[:, 0], w)
        runs.append((np.array(sols), flags, [(e.t, e.axis, e.reason, e.relaxation)
                                              for e in ctrl.events]))
    return runs


@pytest.mark.parametrize("case", ["walk", "push_fallback", "push_feasible", "ramps"])
def test_readable_step_and_fast_step_are_equal_to_the_last_bit(case):
    """``ISMPC.step`` (the QP of Eqs. (15), (18) written as the paper states it) and the
    latency-tuned ``FastStep`` give the same numbers: max abs difference 0.0, the same
    feasibility, tick bounds and events, on feasible, fallback and soft-constraint ticks."""
    from ismpc_edu.sim.scenario_disturbances import RampTerrain

    g = preset("paper")
    plan = FootstepPlan.generate(g)
    cases = {
        "walk": (None, ConstantPush(acceleration=0.0, start=0.0, axis=1)),
        "push_fallback": (RobustParams(delta_max=0.08),
                          ConstantPush(acceleration=1.2, start=1.0, axis=1)),
        "push_feasible": (RobustParams(delta_max=0.08, r=0.02),
                          ConstantPush(acceleration=0.3, start=1.0, axis=1)),
        "ramps": (RobustParams(delta_max=0.28, r=0.035), RampTerrain.random(seed=0)),
    }
    robust, dist = cases[case]
    (sa, fa, ea), (sb, fb, eb) = _loop_both_ways(g, plan, robust, dist, 4.0)
    assert float(np.max(np.abs(sa - sb))) == 0.0
    assert fa == fb and ea == eb
    if case == "push_fallback":
        assert len(ea) > 100  # the fallback path was exercised
    if case == "walk":
        assert not ea and any(any(f[1]) for f in fa)  # feasible, tick bounds imposed


def test_a_shared_horizon_store_must_match_the_restriction():
    """A controller may reuse another's horizon store only for the same gait, plan and
    restriction samples; with it, the loop is the same as with its own store."""
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    shared = ISMPC(g, plan, RobustParams(delta_max=0.08, r=0.02)).builder
    with pytest.raises(ParameterError, match="builder"):
        ISMPC(g, plan, RobustParams(delta_max=0.08, r=0.03), builder=shared)
    with pytest.raises(ParameterError, match="builder"):
        ISMPC(g, FootstepPlan.generate(g), RobustParams(delta_max=0.08, r=0.02),
              builder=shared)
    push = ConstantPush(acceleration=0.8, start=1.0, axis=1)
    opts = LoopOptions(duration=2.0, midrange_source="oracle")
    own = simulate_lip(g, ISMPC(g, plan, RobustParams(delta_max=0.05, r=0.02)), push, opts)
    reused = simulate_lip(g, ISMPC(g, plan, RobustParams(delta_max=0.05, r=0.02),
                                   builder=shared), push, opts)
    np.testing.assert_array_equal(own.zmp, reused.zmp)
    np.testing.assert_array_equal(own.region_lower, reused.region_lower)

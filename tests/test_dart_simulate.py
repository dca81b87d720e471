"""IS-MPC closed on the full-body NAO: push and ramps, nominal vs robust.

Short horizons (5 s: the push starts at 2.5 s) keep CI fast; the code path is the one of
the 10 s runs reported in robots/README.md.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.params import preset
from ismpc_edu.dart.closed_loop import DartClosedLoop
from ismpc_edu.dart.options import DartOptions
from ismpc_edu.dart.scene import terrain_from_disturbance, walk_plan_from_footsteps
from ismpc_edu.dart.simulate_dart import run_dart_scenario
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.sim.scenarios import DART_DEFAULTS, make_scenario

pytestmark = pytest.mark.dart


@pytest.fixture(scope="module")
def push_runs():
    return {c: run_dart_scenario("push", c, duration=5.0) for c in ("robust", "nominal")}


def test_walk_plan_from_core_plan():
    gait = preset("nao_dart")
    plan = FootstepPlan.generate(gait)
    wp = walk_plan_from_footsteps(plan)
    assert len(wp.steps) == len(plan.supports) - 1
    ss = [p for p in plan.phases if p.kind == "ss"][: len(wp.steps)]
    np.testing.assert_allclose(wp.times, [(p.t_start, p.t_end) for p in ss])
    s1 = plan.supports[1]
    assert wp.steps[0].side == s1.side
    assert wp.steps[0].position == pytest.approx((s1.x - 0.02, s1.y, 0.0))


def test_terrain_follows_the_core_ramps():
    sc = make_scenario("ramps", preset("nao_dart"), options=DART_DEFAULTS)
    ramps = terrain_from_disturbance(sc.disturbance)
    d = sc.disturbance
    x = np.linspace(0.0, 2.0, 41)
    # the DART profile's slope is the core's slope, hence its w = -g sin(theta)
    np.testing.assert_allclose(np.degrees(ramps.slope(x + 1e-9)),
                               [d.slope_at(v + 1e-9) for v in x], atol=1e-9)
    assert terrain_from_disturbance(make_scenario("push", preset("nao_dart")).disturbance) is None
    # the DART course meets both signs with |theta| >= 1.5 deg within the first 0.5 m
    s = np.array(ramps.slopes_deg)[:3]
    assert np.all(np.abs(s) >= 1.5) and s.min() < 0 < s.max()


def test_mpc_state_is_the_robot_state(push_runs):
    """Closed loop (feedback="estimate"): at every tick IS-MPC is fed the observer's CoM
    and CoM velocity from the noisy measurements, and its own commanded ZMP."""
    res = push_runs["robust"]
    st, est = res.extra["mpc_state"], res.extra["estimate"]
    assert res.extra["feedback"] == "estimate" and res.extra["wholebody"] == "admittance"
    np.testing.assert_array_equal(st[:, :2], est[:, :2])
    assert np.max(np.abs(st[:, 0] - res.com)) < 1e-3             # CoM, m
    assert np.median(np.abs(st[:, 1] - res.com_velocity)) < 3e-3  # CoM velocity, m/s
    # the ZMP state is the one IS-MPC commanded for this tick at the last one
    np.testing.assert_allclose(st[1:, 2], res.extra["next_state"][:-1, 2], atol=1e-12)
    assert not np.allclose(st[1:, 2], est[1:, 2], atol=1e-4)  # not the observer's ZMP


def test_a_push_unknown_to_the_model_moves_the_mpc_state():
    """A 5 N user push (never given to the controller) moves nominal IS-MPC's state; with
    the open-loop roll-out and the stiff layer it does not (the check can fail)."""
    def lateral(options, push):
        loop = DartClosedLoop("none", "nominal", duration=2.0, options=options)
        while not loop.done:
            if push and abs(loop.t - 1.2) < 1e-9:
                loop.apply_push((0.0, 5.0, 0.0), 0.8, point="com")
            loop.step()
        return loop.result().extra["mpc_state"][:, 0, 1]

    closed = DartOptions()
    moved = np.abs(lateral(closed, True) - lateral(closed, False))
    assert moved[:120].max() < 1e-9 and moved[150:].max() > 5e-3
    open_loop = DartOptions(feedback="model", wholebody="stiff")
    assert np.max(np.abs(lateral(open_loop, True) - lateral(open_loop, False))) < 1e-9


def test_robust_push_walks_on_leaning_against_the_push(push_runs):
    res = push_runs["robust"]
    assert isinstance(res, SimulationResult) and res.plant == "dart"
    s = res.summary()
    assert not s["fell"] and s["fall_time"] is None
    assert s["steps_completed"] >= 7
    assert s["distance_m"] > 0.25
    # w_m is the observer's estimate (the paper's choice), fed with measurements only
    assert res.extra["midrange_source"] == "observer"
    np.testing.assert_array_equal(res.w_m, res.w_hat)
    late = res.t > 3.5
    assert np.mean(res.w_hat[late, 1]) == pytest.approx(0.71, abs=0.12)
    assert np.mean(res.w[late, 1]) == pytest.approx(0.71, abs=1e-9)
    # leaning against it: the CoM is shifted to the right (-y) of the ZMP box centre
    assert s["mean_lateral_com_offset"] < -0.008
    assert res.extra["push_force_n"] == pytest.approx(5.1954 * 0.71, abs=0.01)
    q = res.extra["q"]
    assert q.shape == (res.t.size, 18) and np.all(np.isfinite(q))


def test_nominal_push_falls(push_runs):
    s = push_runs["nominal"].summary()
    assert s["fell"] and 2.5 < s["fall_time"] < 5.0
    assert push_runs["nominal"].other_events[0]["type"] == "fall"
    assert s["steps_completed"] < push_runs["robust"].summary()["steps_completed"]


def test_push_point_and_phase_are_scenario_knobs():
    from ismpc_edu.sim.scenarios import ScenarioOptions

    o = ScenarioOptions(push_point="pelvis", push_phase=0.3)
    assert o.onset(preset("nao_dart")) == pytest.approx(2.65)  # lift-off at 2.5 + 0.15 s
    with pytest.raises(ParameterError, match="push_point must be one of"):
        ScenarioOptions(push_point="head")
    with pytest.raises(ParameterError, match="push_phase"):
        ScenarioOptions(push_phase=1.5)
    res = run_dart_scenario("push", "robust", duration=2.8, scenario_options=o)
    assert res.extra["push_point"] == "pelvis"
    f = res.extra["force"][:, 1]
    assert f[res.t < 2.65 - 1e-9].max() == 0.0 and f[res.t >= 2.65 - 1e-9].min() > 3.6


class _Spy:
    """A terrain that records who reads it (module of the caller)."""

    def __init__(self, terrain):
        self._t = terrain
        self.callers: set[str] = set()

    def __getattr__(self, name):
        attr = getattr(self._t, name)
        if callable(attr) and name in ("height", "slope", "sole_placement"):
            def wrapped(*a, **k):
                self.callers.add(inspect.stack()[1].frame.f_globals["__name__"])
                return attr(*a, **k)
            return wrapped
        return attr


def test_walker_does_not_read_the_terrain(monkeypatch):
    """On the ramps the walker plans flat and only the fall referee reads the terrain."""
    import ismpc_edu.dart.closed_loop as sd  # the loop builds its terrain

    spies = []

    orig_tfd = sd.terrain_from_disturbance

    def spying(dist):
        t = orig_tfd(dist)
        if t is None:
            return None
        spy = _Spy(t)
        spies.append(spy)
        return spy

    monkeypatch.setattr(sd, "terrain_from_disturbance", spying)
    loop = DartClosedLoop("ramps", "robust", duration=2.5)
    spies[0].callers.clear()  # building the world reads it (the world is the terrain)
    while not loop.done:
        loop.step()
    assert spies[0].callers <= {"ismpc_edu.dart.measure"}  # FallDetector only
    steps = loop.walk_plan.steps
    assert all(s.position[2] == 0.0 and s.pitch == 0.0 for s in steps)
    # and the feet did meet the ramps: a touch-down off the support plane
    assert any(abs(td["position"][2]) > 5e-4 for td in loop.walker.touchdowns)


def _held_pitch_errors(blind=None):
    """Open loop on the ramps (seed 0, 7 s): per touch-down whose sole lies on one ramp
    (heel and toe on the same slope), the frame pitch at the end of that support minus
    the slope under the sole (deg), and the run's result."""
    loop = DartClosedLoop("ramps", "nominal", duration=7.0, seed=0,
                          options=DartOptions(feedback="model", wholebody="stiff",
                                              blind=blind))
    res = loop.run()
    tds, t, pitch = res.extra["touchdowns"], res.t, res.extra["frame_pitch"]
    errors = []
    for a, b in zip(tds[:-1], tds[1:], strict=True):
        x = a["position"][0]
        heel, toe = loop.terrain.slope(x - 0.05), loop.terrain.slope(x + 0.09)
        k = int(np.searchsorted(t, b["t"])) - 1
        if heel == toe and abs(heel) > 0.0 and 0 <= k < len(t):
            errors.append(np.degrees(pitch[k] - heel))
    return np.array(errors), res


def test_ramps_slope_is_a_gravity_term_in_the_support_frame():
    """The LIP lives in the support sole's frame: its w is -g sin(frame pitch), and the
    frame pitch is the slope under the support sole (foot orientation by contact)."""
    errors, res = _held_pitch_errors()
    pitch = res.extra["frame_pitch"]
    np.testing.assert_allclose(res.w[:, 0], -9.81 * np.sin(pitch), atol=1e-12)
    assert np.max(np.degrees(pitch)) > 1.0 and np.min(np.degrees(pitch)) < -1.0
    # measured: 2 soles on one ramp, 0.05 and 0.11 deg off its slope; with
    # BlindOptions(settle=False) 0.21 and 2.42 deg off, and the pitch never below 0
    assert len(errors) >= 2 and np.max(np.abs(errors)) < 0.3
    assert np.all(np.abs(res.w_m) == 0.0)  # the ramps' w_m is 0 (unknown slope)


def test_bad_options_are_parameter_errors():
    with pytest.raises(ParameterError, match="feedback must be one of"):
        DartOptions(feedback="oracle")
    with pytest.raises(ParameterError, match="blend_gains"):
        DartOptions(blend_gains=(0.1, 2.0, 0.1))
    with pytest.raises(ParameterError, match="wholebody"):
        DartOptions(wholebody="soft")

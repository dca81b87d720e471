"""The IS-MPC controller driving the full-body NAO: push and ramps, nominal vs robust.

Short horizons (5 s: the push starts at 2.5 s) keep CI fast; the code path is the one of
the 10 s runs reported in robots/README.md.
"""

from __future__ import annotations

import io
import json
from contextlib import redirect_stdout

import numpy as np
import pytest

from ismpc_edu.dart.simulate_dart import (
    DartOptions,
    run_dart_scenario,
    terrain_from_disturbance,
    walk_plan_from_footsteps,
)
from ismpc_edu.footsteps import FootstepPlan
from ismpc_edu.params import preset
from ismpc_edu.result import SimulationResult
from ismpc_edu.scenarios import make_scenario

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
    sc = make_scenario("ramps", preset("nao_dart"))
    ramps = terrain_from_disturbance(sc.disturbance)
    d = sc.disturbance
    x = np.linspace(0.0, 2.0, 41)
    # the DART profile's slope is the core's slope, hence its w = -g sin(theta)
    np.testing.assert_allclose(np.degrees(ramps.slope(x + 1e-9)),
                               [d.slope_at(v + 1e-9) for v in x], atol=1e-9)
    assert terrain_from_disturbance(make_scenario("push", preset("nao_dart")).disturbance) is None


def test_robust_push_walks_on_leaning_against_the_push(push_runs):
    res = push_runs["robust"]
    assert isinstance(res, SimulationResult) and res.plant == "dart"
    s = res.summary()
    assert not s["fell"] and s["fall_time"] is None
    assert s["steps_completed"] >= 7
    assert s["distance_m"] > 0.25
    # the observer, fed with measured CoM and ZMP only, finds the 0.71 m/s^2 push
    late = res.t > 3.5
    assert np.mean(res.w_hat[late, 1]) == pytest.approx(0.71, abs=0.12)
    # leaning against it: the CoM is shifted to the right (-y) of the ZMP box centre
    assert s["mean_lateral_com_offset"] < -0.010
    assert res.extra["push_force_n"] == pytest.approx(5.1954 * 0.71, abs=0.01)
    q = res.extra["q"]
    assert q.shape == (res.t.size, 18) and np.all(np.isfinite(q))
    names = res.extra["joint_names"]
    hyp_l, hyp_r = q[:, names.index("LHipYawPitch")], q[:, names.index("RHipYawPitch")]
    # the two hip yaw-pitch joints (one motor on the real NAO) stay together near zero
    assert np.max(np.abs(hyp_l - hyp_r)) < 3e-3 and np.max(np.abs(hyp_l)) < 3e-3
    # the measured CoM tracks the model CoM of IS-MPC
    assert np.max(np.abs(res.com[1:] - res.extra["com_ref"][1:])) < 1e-3


def test_nominal_push_becomes_infeasible_and_falls(push_runs):
    s = push_runs["nominal"].summary()
    assert s["first_infeasible_time"] is not None and s["first_infeasible_time"] > 2.5
    assert s["fell"] and 2.5 < s["fall_time"] < 5.0
    assert push_runs["nominal"].other_events[0]["type"] == "fall"
    assert s["steps_completed"] < push_runs["robust"].summary()["steps_completed"]


def test_nominal_push_with_an_undisturbed_model_does_not_fall():
    """With Eq. (4) (no w_m in the model), nominal IS-MPC never sees the push: the robot
    absorbs it by moving its real ZMP w / eta^2 = 1.9 cm off the planned one."""
    res = run_dart_scenario("push", "nominal", duration=4.0,
                            options=DartOptions(model_disturbance="controller"))
    s = res.summary()
    assert not s["fell"] and s["infeasible_steps"] == 0
    late = res.t > 3.0
    shift = np.mean(res.zmp[late, 1] - res.extra["zmp_ref"][late, 1])
    assert shift == pytest.approx(0.71 / preset("nao_dart").eta ** 2, abs=0.002)  # 18.97 mm


@pytest.mark.parametrize("controller", ["nominal", "robust"])
def test_ramps_walk(controller):
    res = run_dart_scenario("ramps", controller, duration=5.0)
    s = res.summary()
    assert not s["fell"]
    assert s["steps_completed"] >= 7
    assert np.all(np.abs(res.w_m) == 0.0)  # the ramps' w_m is 0


def test_cli_dart_json():
    from ismpc_edu.cli import main

    buf = io.StringIO()
    with redirect_stdout(buf):
        rc = main(["simulate", "--plant", "dart", "--scenario", "none", "--controller",
                   "robust", "--duration", "2", "--json"])
    assert rc == 0
    data = json.loads(buf.getvalue())
    for key in ("fell", "fall_time", "steps_completed", "distance_m", "wall_s", "sim_time_s"):
        assert key in data
    assert data["fell"] is False and data["sim_time_s"] == pytest.approx(2.0)
    assert data["steps_completed"] == 2

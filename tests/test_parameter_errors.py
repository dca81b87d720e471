"""Bad input to the DART, MeshCat, recording, solver and browser helpers raises
:class:`~ismpc_edu.core.exceptions.ParameterError` naming the parameter and the value given.

Each case is the public call a user would make, with one bad argument; nothing here
simulates (DART world/walker construction only, a few ms).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from ismpc_edu.bench.browser_session import jupyter_server
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.solvers.base import QPProblem
from ismpc_edu.dart.kinematic import KinematicController
from ismpc_edu.dart.model import load_nao
from ismpc_edu.dart.plan import Footstep, WalkPlan
from ismpc_edu.dart.swing import SwingTrajectory
from ismpc_edu.dart.walker import DartWalker
from ismpc_edu.dart.world import PhysicsOptions, RampTerrain, make_collision_detector
from ismpc_edu.sim.reference_qp import CvxpyBackend
from ismpc_edu.viz import meshcat_overlays as ov
from ismpc_edu.viz.meshcat_scene import MeshcatScene
from ismpc_edu.viz.recording import RecordedRun, recorded_scene
from ismpc_edu.widgets.dart_dashboard import DartComparison

L0 = Footstep("L", (0.0, 0.05, 0.0))
R0 = Footstep("R", (0.0, -0.05, 0.0))


def _plan() -> WalkPlan:
    return WalkPlan.straight(2, 0.05)


def _run(times=(0.0, 0.1), **kw) -> RecordedRun:
    n = len(times)
    return RecordedRun(times=np.array(times), node_names=["a"],
                       transforms=np.tile(np.eye(4), (n, 1, 1, 1)),
                       node_objects={"a": ov.sphere_object(0.01, (1, 0, 0, 1))}, **kw)


def _soft_solve(weight: float) -> None:
    n = 3
    G = 0.1 * np.tril(np.ones((n, n)))
    backend = CvxpyBackend(n, np.ones(n), G)
    backend.solve_soft(QPProblem(np.ones(n), 0.0, G, -np.ones(n), np.ones(n)), weight)


def _jupyter(tmp_path: Path) -> None:
    with jupyter_server(tmp_path / "root", app="notebook"):
        pass  # pragma: no cover


def _scene_two_robots() -> None:
    scene = MeshcatScene("memory")
    box = ov.sphere_object(0.01, (1, 0, 0, 1))
    scene.add_robot_objects("nominal", {"a": box})
    scene.add_robot_objects("robust", {"a": box})
    scene.set_node_transforms(None, [np.eye(4)])


# (case id, call, parameter name, value as it appears in the message)
CASES: list[tuple[str, Callable[[Path], object], str, str]] = [
    ("time_step", lambda _: PhysicsOptions(time_step=0.05), "time_step", "0.05"),
    ("time_step_zero", lambda _: PhysicsOptions(time_step=0.0), "time_step", "0.0"),
    ("collision_detector", lambda _: PhysicsOptions(collision_detector="physx"),
     "collision_detector", "'physx'"),
    ("make_collision_detector", lambda _: make_collision_detector("physx"),
     "collision_detector", "'physx'"),
    ("ramp_lengths_count", lambda _: RampTerrain(slopes_deg=(1.0, 2.0), lengths=(0.4,)),
     "lengths", "(0.4,)"),
    ("ramp_slope", lambda _: RampTerrain(slopes_deg=(1.0, 35.0), lengths=(0.4, 0.4)),
     "slopes_deg[1]", "35.0"),
    ("ramp_length", lambda _: RampTerrain(slopes_deg=(1.0,), lengths=(-0.2,)),
     "lengths[0]", "-0.2"),
    ("footstep_side", lambda _: Footstep("X", (0.0, 0.0, 0.0)), "side", "'X'"),
    ("footstep_position", lambda _: Footstep("L", (0.0, 0.0)), "position", "(0.0, 0.0)"),
    ("plan_start_sides", lambda _: WalkPlan(R0, R0, ()), "left_start", "'R'"),
    ("plan_swing_count", lambda _: WalkPlan(L0, R0, (L0,), swing_times=((1.0, 1.3), (2.0, 2.3))),
     "swing_times", "2 pairs"),
    ("plan_swing_order", lambda _: WalkPlan(L0, R0, (L0, R0),
                                             swing_times=((1.0, 1.3), (1.2, 1.5))),
     "swing_times", "(1.2, 1.5)"),
    ("plan_t_ss", lambda _: WalkPlan(L0, R0, (L0,), t_ss=0.0), "t_ss", "(1.0, 1.0)"),
    ("swing_t1", lambda _: SwingTrajectory(L0.pose, L0.pose, t0=1.0, t1=0.5), "t1", "0.5"),
    ("swing_height", lambda _: SwingTrajectory(L0.pose, L0.pose, 0.0, 0.3, height=-0.01),
     "height", "-0.01"),
    ("walker_push_point", lambda _: DartWalker(_plan(), push_point="head"),
     "push_point", "'head'"),
    ("walker_mode", lambda _: DartWalker(_plan(), mode="foh"), "mode", "'foh'"),
    ("kinematic_mode", lambda _: KinematicController(load_nao(), mode="foh"), "mode", "'foh'"),
    ("scene_backend", lambda _: MeshcatScene("browser"), "backend", "'browser'"),
    ("scene_robot_name", lambda _: _scene_two_robots(), "name", "None"),
    ("trail_history", lambda _: ov.trail_poses(np.zeros((4, 5)), 3), "history", "(4, 5)"),
    ("trail_history_empty", lambda _: ov.trail_poses(np.zeros((0, 3)), 3), "history", "(0, 3)"),
    ("run_transforms", lambda _: RecordedRun(np.array([0.0, 0.1]), ["a"],
                                             np.tile(np.eye(4), (3, 1, 1, 1)), {}),
     "transforms", "(3, 1, 4, 4)"),
    ("run_times", lambda _: _run(times=(0.0, 0.2, 0.1)), "times", "0.2"),
    ("run_overlay", lambda _: _run(com=np.zeros((2, 2))), "com", "(2, 2)"),
    ("scene_runs", lambda _: recorded_scene([]), "runs", "0"),
    ("scene_offsets", lambda _: recorded_scene([_run()], offsets=[(0, 0, 0), (0, 1, 0)]),
     "offsets", "2"),
    ("cvxpy_weight", lambda _: _soft_solve(10.0), "weight", "10.0"),
    ("jupyter_app", _jupyter, "app", "'notebook'"),
    ("dashboard_scenario", lambda _: DartComparison(scenario="stairs", show_3d=False),
     "scenario", "'stairs'"),
]


@pytest.mark.parametrize(("call", "name", "value"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input_raises_parameter_error(call, name, value, tmp_path):
    with pytest.raises(ParameterError) as info:
        call(tmp_path)
    message = str(info.value)
    assert message.startswith(name) or f" {name}" in message or f"({name}" in message, message
    assert value in message.split(" got ", 1)[-1], message


def test_jupyter_server_bad_app_creates_nothing(tmp_path):
    """The app is checked before the server's state folder is made beside ``root``."""
    with pytest.raises(ParameterError):
        _jupyter(tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_valid_input_still_accepted():
    """The converted checks reject only what they name: the edge values pass."""
    assert PhysicsOptions(time_step=0.01).time_step == 0.01
    assert RampTerrain(slopes_deg=(29.9, -29.9), lengths=(0.1, 0.1)).height(10.0) == \
        pytest.approx(0.0, abs=1e-12)
    assert SwingTrajectory(L0.pose, L0.pose, 0.0, 0.3, height=0.0).height == 0.0
    assert len(ov.trail_poses(np.zeros((2, 2)), 3)) == 3
    assert recorded_scene([_run()]).robots

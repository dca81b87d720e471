"""The steppable DART closed loop (ismpc_edu.dart.closed_loop) and the headless package."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.dart.closed_loop import PUSH_POINTS, DartClosedLoop
from ismpc_edu.dart.simulate_dart import run_dart_scenario

pytestmark = pytest.mark.dart

DART_DIR = Path(__file__).resolve().parents[1] / "ismpc_edu" / "dart"


def _imported_modules(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names.append("." * node.level + (node.module or ""))
    return names


def test_dart_package_imports_no_view():
    """Static check: no module of ismpc_edu/dart imports ismpc_edu.viz or widgets,
    at the top or inside a function."""
    offenders = []
    for path in sorted(DART_DIR.glob("*.py")):
        for mod in _imported_modules(path):
            stripped = mod.lstrip(".")
            if (stripped.startswith(("viz", "widgets")) and mod.startswith("..")) or \
                    stripped.startswith(("ismpc_edu.viz", "ismpc_edu.widgets")):
                offenders.append((path.name, mod))
    assert offenders == []
    assert len(list(DART_DIR.glob("*.py"))) >= 10  # the check did look at the package


def test_step_by_step_equals_the_run_and_callback_sees_every_tick():
    seen = []
    res = run_dart_scenario("push", "robust", duration=3.0,
                            callback=lambda loop, tick: seen.append(tick.k))
    loop = DartClosedLoop("push", "robust", duration=3.0)
    ticks = []
    while not loop.done:
        ticks.append(loop.step())
    assert seen == list(range(300)) and [t.k for t in ticks] == seen
    mine = loop.result()
    np.testing.assert_array_equal(mine.com, res.com)
    np.testing.assert_array_equal(mine.zmp, res.zmp)
    assert ticks[-1].t == pytest.approx(2.99)
    with pytest.raises(ParameterError, match="done"):
        loop.step()


def test_user_push_is_applied_and_seen_only_by_the_sensors():
    """A 1 s, 4 N lateral push at the whole-body CoM from 1.5 s on a walk whose scenario
    push is zero: the applied force is recorded, the true w is F / m, the observer finds
    it and robust IS-MPC uses it as w_m."""
    import dataclasses

    from ismpc_edu.sim.scenarios import DART_DEFAULTS

    quiet = dataclasses.replace(DART_DEFAULTS, push_acceleration=0.0)
    loop = DartClosedLoop("push", "robust", duration=3.0, scenario_options=quiet)
    while loop.t < 1.5 - 1e-9:
        loop.step()
    loop.apply_push((0.0, 4.0, 0.0), 1.0, point="com")
    ticks = []
    while not loop.done:
        ticks.append(loop.step())
    on = [t for t in ticks if t.t < 2.5 - 1e-9]
    off = [t for t in ticks if t.t >= 2.5 - 1e-9]
    assert all(t.force[1] == 4.0 and t.pushes[0][1] == "com" for t in on)
    assert all(np.all(t.force == 0.0) for t in off)
    assert on[0].w[1] == pytest.approx(4.0 / loop.mass)
    res = loop.result()
    assert not res.extra["fell"]
    late = (res.t > 2.0) & (res.t < 2.5)
    assert np.mean(res.w_hat[late, 1]) == pytest.approx(4.0 / loop.mass, rel=0.3)
    np.testing.assert_array_equal(res.w_m, res.w_hat)


def test_bad_push_is_a_parameter_error():
    loop = DartClosedLoop("none", "nominal", duration=0.5)
    with pytest.raises(ParameterError, match="point must be one of"):
        loop.apply_push((0, 1, 0), 0.1, point="head")
    with pytest.raises(ParameterError, match="force_xyz_newton"):
        loop.apply_push((0, 1), 0.1)
    with pytest.raises(ParameterError, match="duration_s"):
        loop.apply_push((0, 1, 0), -1.0)
    assert PUSH_POINTS == ("com", "torso_com", "pelvis")

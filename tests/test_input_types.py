"""Values of the wrong type are refused where they are given, naming the parameter:
``GaitParams(com_height='0.3')`` at construction (not a TypeError later), a string force
and a push after the end of the loop in ``DartClosedLoop.apply_push``."""

from __future__ import annotations

import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import GaitParams, RobustParams, preset


@pytest.mark.parametrize("cls, field, value", [
    (GaitParams, "com_height", "0.3"),
    (GaitParams, "delta", b"0.05"),
    (RobustParams, "delta_max", "0.08"),
    (RobustParams, "time_constant", "1"),
])
def test_a_number_given_as_a_string_is_refused_at_construction(cls, field, value):
    with pytest.raises(ParameterError, match=rf"{field} must be a number, got {value!r}"):
        cls(**{field: value})


def test_set_values_from_the_command_line_are_still_parsed():
    from ismpc_edu.sim.overrides import apply_overrides

    gait, _ = apply_overrides(preset("paper"), RobustParams(), {"com_height": "0.3"})
    assert gait.com_height == 0.3


@pytest.mark.dart
def test_apply_push_refuses_a_string_force_and_a_finished_loop():
    from ismpc_edu.dart.closed_loop import DartClosedLoop

    loop = DartClosedLoop("none", "nominal", duration=0.05)
    with pytest.raises(ParameterError, match=r"force_xyz_newton must be 3 finite numbers.*"
                                             r"got '10'"):
        loop.apply_push("10", 0.1)
    with pytest.raises(ParameterError, match="force_xyz_newton"):
        loop.apply_push(("0", "4", "0"), 0.1)
    while not loop.done:
        loop.step()
    with pytest.raises(ParameterError, match="apply_push: the loop is done"):
        loop.apply_push((0.0, 1.0, 0.0), 0.1)


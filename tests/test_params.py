import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.sim.overrides import apply_overrides


@pytest.mark.parametrize(
    "field,value,fragment",
    [
        ("com_height", -0.1, "com_height must be in [0.05, 3] m"),
        ("zmp_box", 0.0, "zmp_box must be in (0, 0.5] m"),
        ("delta", 2.0, "delta must be in [0.001, 0.5] s"),
        ("control_horizon", 1.01, "control_horizon must be an integer multiple of delta"),
        ("control_dt", 0.03, "control_dt must divide delta"),
    ],
)
def test_bad_gait_parameter_names_field_and_range(field, value, fragment):
    with pytest.raises(ParameterError) as err:
        GaitParams(**{field: value})
    assert fragment in str(err.value)
    assert repr(value) in str(err.value) or str(value) in str(err.value)


def test_bad_robust_parameter():
    with pytest.raises(ParameterError, match=r"delta_max must be in \[0, 20\]"):
        RobustParams(delta_max=-1)
    with pytest.raises(ParameterError, match="restriction must be one of"):
        RobustParams(restriction="quadratic")


def test_paper_preset_values():
    g = preset("paper")
    assert (g.com_height, g.zmp_box, g.single_support, g.double_support) == (0.33, 0.05, 0.3, 0.2)
    assert (g.delta, g.control_horizon, g.preview_horizon, g.control_dt) == (0.05, 1.0, 2.0, 0.01)
    assert (g.C, g.P, g.ticks_per_sample) == (20, 40, 5)


def test_overrides_apply_and_validate():
    g, r = apply_overrides(preset("paper"), RobustParams(), ["zmp_box=0.07", "r=0.02"])
    assert g.zmp_box == 0.07 and r.r == 0.02
    with pytest.raises(ParameterError, match="unknown parameter 'nonsense'"):
        apply_overrides(preset("paper"), RobustParams(), ["nonsense=1"])
    with pytest.raises(ParameterError, match="com_height"):
        apply_overrides(preset("paper"), RobustParams(), ["com_height=100"])

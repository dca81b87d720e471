"""Sweep specs: the issue's TOML gives 24 validated runs; a bad spec names field and range."""

from __future__ import annotations

import pytest

from ismpc_edu.cli.main import main
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.sweep import SweepSpec

ISSUE_TOML = """
plant = "lip"                        # or "dart"
scenario = "random"
preset = "paper"                     # optional
controller = ["nominal", "robust"]   # a list at top level is an axis too
[axes]
delta_max = [0.02, 0.05, 0.08]
r = [0.02, 0.05]
seed = [0, 1]
"""


def _spec_file(tmp_path, text):
    p = tmp_path / "spec.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_issue_example_is_the_product_of_its_axes(tmp_path):
    spec = SweepSpec.from_toml(_spec_file(tmp_path, ISSUE_TOML))
    runs = spec.runs()
    assert spec.n_runs == len(runs) == 24
    assert sorted(spec.axis_names) == ["controller", "delta_max", "r", "seed"]
    assert len({r.params_hash for r in runs}) == 24
    combos = {(r.controller, r.robust.delta_max, r.robust.r, r.seed) for r in runs}
    assert len(combos) == 24
    assert {r.controller for r in runs} == {"nominal", "robust"}
    assert {r.gait.com_height for r in runs} == {0.33}  # the paper preset
    # the scenario's own robust parameters are the base (as for `simulate --set`)
    assert {r.robust.proposition for r in runs} == {1}
    # the same spec gives the same hashes; a fixed parameter changes every hash
    again = SweepSpec.from_toml(_spec_file(tmp_path, ISSUE_TOML)).runs()
    assert [r.params_hash for r in again] == [r.params_hash for r in runs]
    other = SweepSpec.from_toml(_spec_file(tmp_path, ISSUE_TOML.replace(
        'preset = "paper"', 'preset = "paper"\nstep_length = 0.05'))).runs()
    assert not {r.params_hash for r in other} & {r.params_hash for r in runs}


def test_ranges_scenario_options_and_fixed_values():
    spec = SweepSpec(scenario="push", axes={
        "push_acceleration": {"start": 0.0, "stop": 1.0, "num": 3},
        "push_start": {"start": 1, "stop": 2, "step": 0.5},
        "step_length": 0.05})
    runs = spec.runs()
    assert spec.n_runs == 9
    assert sorted({r.options.push_acceleration for r in runs}) == [0.0, 0.5, 1.0]
    assert sorted({r.options.push_start for r in runs}) == [1.0, 1.5, 2.0]
    assert {r.gait.step_length for r in runs} == {0.05}
    assert spec.axis_names == ["push_acceleration", "push_start"]
    # the last axis varies fastest
    assert [r.options.push_start for r in runs[:3]] == [1.0, 1.5, 2.0]


@pytest.mark.parametrize("doc, message", [
    ({"axes": {"delta_max": [0.02, 50.0]}},
     r"^axis delta_max=50\.0: delta_max must be in \[0, 20\] m/s\^2, got 50"),
    ({"axes": {"push_acceleration": [1.0, 12.0]}}, r"push_acceleration must be in \[0, 10\]"),
    ({"axes": {"r": [-0.1]}}, r"r must be in \[0, 10\] m/s"),
    ({"axes": {"com_height": [0.01]}}, r"com_height must be in \[0.05, 3\] m"),
    ({"duration": [1.0, 900.0]}, r"duration must be in \[0.01, 600\] s, got 900"),
    ({"seed": [-1]}, r"seed must be in \[0, 4.29497e\+09\]"),
    ({"controller": ["robust", "bogus"]}, r"controller must be one of \('nominal', 'robust'\)"),
    ({"plant": "mujoco"}, r"plant must be one of \('lip', 'dart'\)"),
    ({"axes": {"delta_mx": [0.1]}}, r"unknown sweep axis 'delta_mx'; known: .*delta_max"),
    ({"axes": {"delta_max": {"start": 0, "stop": 1}}}, r"axis delta_max: a range is"),
    ({"axes": {"delta_max": []}}, r"axis delta_max is empty"),
    # a combination: each value is valid alone, not together (T_p >= T_c)
    ({"axes": {"control_horizon": [1.0, 2.5]}},
     r"run with control_horizon=2\.5: preview_horizon \(T_p\) = 2 s must be >= "
     r"control_horizon \(T_c\) = 2\.5 s"),
    # the paper's symbols of --set are axis names too
    ({"axes": {"Delta_max": [0.1, 30.0]}}, r"Delta_max=30\.0.*delta_max must be in \[0, 20\]"),
])
def test_spec_errors_name_the_field_and_range(doc, message):
    with pytest.raises(ParameterError, match=message):
        SweepSpec.from_dict(doc).runs()


def test_cli_reports_spec_error(tmp_path, capsys):
    p = _spec_file(tmp_path, ISSUE_TOML.replace("delta_max = [0.02, 0.05, 0.08]",
                                                "delta_max = [0.02, 25.0]"))
    out = tmp_path / "maps.parquet"
    assert main(["sweep", str(p), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "delta_max must be in [0, 20] m/s^2, got 25.0" in err
    assert not out.exists()

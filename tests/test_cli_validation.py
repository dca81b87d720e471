"""Every bad input of issue 13 is a clear error (exit code 2) naming what the user gave,
before any work; aliases, help texts and the --save confirmation."""

import dataclasses
import json

import pytest

from ismpc_edu.cli.args import subparsers
from ismpc_edu.cli.main import build_parser, main
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.sim.overrides import ALIASES, PARAMETER_HELP, apply_overrides


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("args,fragments", [
    (["simulate", "--seed", "-1"], ["--seed", "[0, 4294967295]", "'-1'"]),
    (["simulate", "--seed", "2.5"], ["--seed", "integer"]),
    (["simulate", "--duration", "nan"], ["--duration", "[0.01, 600] s"]),
    (["simulate", "--duration", "inf"], ["--duration", "[0.01, 600] s"]),
    (["bounds", "--delta-max", "-0.1"], ["--delta-max", "[0, 20] m/s^2"]),
    (["bench", "--duration", "abc"], ["--duration", "must be a number"]),
    (["simulate", "--set", "n_steps=abc"], ["n_steps must be an integer", "'abc'"]),
    (["simulate", "--set", "n_steps=2.5"], ["n_steps must be an integer", "'2.5'"]),
    (["simulate", "--set", "robust_stability=maybe"], ["robust_stability must be a boolean"]),
    (["simulate", "--set", "delta=0.003"], ["control_dt = 0.01 s must be <= delta = 0.003 s"]),
    (["simulate", "--set", "control_horizon=5"],
     ["preview_horizon (T_p) = 2 s must be >= control_horizon (T_c) = 5 s"]),
    (["simulate", "--set", "zmp_box=0.5"],
     ["zmp_box (d) = 0.5 m must be <= sole_length = 0.14 m"]),
    (["simulate", "--set", "T_c=5"], ["control_horizon (T_c) = 5 s"]),
    (["simulate", "--set", "Delta_max=-1"], ["Delta_max=-1 (Delta_max is delta_max)",
                                             "delta_max must be in [0, 20] m/s^2"]),
    (["bounds", "--set", "d=0"], ["d=0 (d is zmp_box)", "zmp_box must be in (0, 0.5] m"]),
    (["simulate", "--set", "nonsense=1"], ["unknown parameter 'nonsense'", "T_c"]),
    (["simulate", "--set", "eta=3"], ["eta = sqrt(g / z_c) is derived"]),
    (["simulate", "--set", "=3"], ["--set", "NAME=VALUE"]),
    (["simulate", "--set", "r="], ["r must be a number or none", "''"]),
    (["simulate", "--set", "w_m=0.3"], ["w_m", "observer, oracle, zero"]),
    (["simulate", "--set", "push_start=-1"], ["push_start must be in [0, 600]"]),
    (["bounds", "--set", "push_start=1"], ["push_start applies only to"]),
    (["simulate", "--save", "run.txt"], ["--save", "must end in .json or .csv or .npz"]),
    (["simulate", "--save", "/no/such/dir/run.npz"], ["--save", "does not exist"]),
    (["simulate", "--html", "x.html"], ["--html needs --plant dart"]),
    (["simulate", "--plant", "dart", "--set", "z_c=0.3"], ["com_height 0.3 m is not reachable",
                                                          "--set z_c=0.3 sets com_height"]),
    (["simulate", "--plant", "dart", "--set", "control_dt=0.005"],
     ["control_dt = 0.005 s must be a multiple of the DART physics time step 0.002 s"]),
    (["simulate", "--plant", "dart", "--set", "com_height=0.165"],
     ["com_height (walking height) 0.165 m with the feet 0.1 m apart (step_width) is not "
      "reachable"]),
    (["simulate", "--plant", "dart", "--set", "step_width=0.5"],
     ["with the feet 0.5 m apart (step_width) is not reachable"]),
    (["sweep", "spec.toml", "--out", "x.txt"], ["--out", "must end in .parquet"]),
    (["sweep", "spec.toml", "--out", "x.parquet", "--workers", "0"],
     ["--workers", "[1, 1024]"]),
    (["bench", "--sweep-repeats", "-2"], ["--sweep-repeats", "[1, 100]"]),
])
def test_bad_input_is_an_error_naming_it(capsys, args, fragments):
    code, out, err = run(capsys, *args, "--duration", "0.05") if args[0] == "simulate" \
        and "--duration" not in args else run(capsys, *args)
    assert code == 2, (out, err)
    assert "Traceback" not in err and out == ""
    for f in fragments:
        assert f in err, (f, err)


def test_nominal_controller_warns_about_robust_settings(capsys):
    code, out, err = run(capsys, "simulate", "--controller", "nominal", "--duration", "0.05",
                         "--set", "r=0.05", "--set", "max_slope_deg=1", "--json")
    assert code == 0 and json.loads(out)["sim_time_s"] == pytest.approx(0.05, abs=0.011)
    assert "--set r=0.05 has no effect with --controller nominal" in err
    assert "--set max_slope_deg=1 has no effect with --scenario push" in err
    code, out, err = run(capsys, "simulate", "--controller", "robust", "--duration", "0.05",
                         "--set", "r=0.05", "--json")
    assert code == 0 and err == ""


def test_aliases_are_the_papers_symbols():
    g, r = apply_overrides(preset("paper"), RobustParams(),
                           ["T_c=0.5", "T_p=1.5", "z_c=0.3", "d=0.06", "Delta_max=0.1"])
    assert (g.control_horizon, g.preview_horizon, g.com_height, g.zmp_box) == (0.5, 1.5, 0.3,
                                                                             0.06)
    assert r.delta_max == 0.1
    _, r = apply_overrides(preset("paper"), RobustParams(), ["Δmax=0.2"])
    assert r.delta_max == 0.2
    with pytest.raises(ParameterError, match="T_c and control_horizon both set"):
        apply_overrides(preset("paper"), RobustParams(), ["T_c=0.5", "control_horizon=0.5"])
    # every alias points at a real field
    fields = set(PARAMETER_HELP)
    assert set(ALIASES.values()) <= fields


def test_bool_int_and_string_fields_reject_wrong_types_in_constructors():
    with pytest.raises(ParameterError, match="robust_stability must be a boolean"):
        RobustParams(robust_stability="maybe")
    with pytest.raises(ParameterError, match="proposition must be 1 or 2"):
        RobustParams(proposition=True)
    with pytest.raises(ParameterError, match="com_height must be a number"):
        GaitParams(com_height=True)
    with pytest.raises(ParameterError, match="n_steps must be an integer"):
        GaitParams(n_steps=2.5)


def test_set_values_reach_the_run(capsys):
    code, out, _ = run(capsys, "simulate", "--duration", "0.05", "--set", "T_c=0.5",
                       "--set", "Delta_max=0.08", "--json")
    data = json.loads(out)
    # r_min of Eq. (22) grows when T_c shrinks: 0.0757 at T_c = 0.5 s, 0.0706 at 1 s
    assert code == 0 and data["r"] == pytest.approx(0.0757, abs=5e-4)


def test_help_lists_defaults_units_aliases_and_no_rst(capsys):
    parser = build_parser()
    for name, p in subparsers(parser).items():
        text = p.format_help()
        assert "``" not in text and ":func:" not in text, name
        for action in p._actions:
            assert action.help, (name, action.option_strings)
    sim = subparsers(parser)["simulate"].format_help()
    assert "--duration DURATION   simulated time (s) (default: 10.0)" in sim
    assert "(default: 0)" in sim  # --seed
    assert "control_horizon [T_c] = 1.0 s" in sim and "com_height [z_c, zbar_c] = 0.33 m" in sim
    assert "delta_max [Delta_max" in sim and "push 0.08, ramps 0.28" in sim
    fields = [f.name for cls in (GaitParams, RobustParams) for f in dataclasses.fields(cls)]
    assert set(PARAMETER_HELP) == set(fields)  # a new field needs its unit and meaning
    for field in fields:
        assert f"  {field}" in sim
    assert "``" not in parser.format_help()
    code, out, _ = run(capsys, "simulate", "--help")
    assert code == 0 and "w_m" in out


@pytest.mark.parametrize("ext", ["npz", "json"])
def test_save_confirms_what_it_wrote(capsys, tmp_path, ext):
    path = tmp_path / f"run.{ext}"
    code, out, err = run(capsys, "simulate", "--duration", "0.5", "--save", str(path))
    assert code == 0 and path.exists()
    assert f"wrote {path}: 50 samples (t = 0 .. 0.49 s)" in out
    assert ("infeasibility events" in out) == (ext == "json")
    code, out, err = run(capsys, "simulate", "--duration", "0.5", "--save", str(path), "--json")
    assert code == 0 and json.loads(out) and f"wrote {path}" in err


def test_library_entry_points_validate_before_running():
    from ismpc_edu.dart.options import DartOptions
    from ismpc_edu.dart.simulate_dart import run_dart_scenario
    from ismpc_edu.sim.scenarios import make_scenario
    from ismpc_edu.sim.simulate import run_scenario

    with pytest.raises(ParameterError, match=r"seed must be an integer in \[0, 4294967295\]"):
        run_scenario("ramps", "robust", seed=-1, duration=0.1)
    with pytest.raises(ParameterError, match="seed must be an integer"):
        make_scenario("random", preset("paper"), seed=2.5)
    with pytest.raises(ParameterError, match=r"duration must be in \[0.01, 600\] s"):
        run_dart_scenario("push", "robust", duration=-1)
    with pytest.raises(ParameterError, match=r"blend_gains must be 3 numbers in \[0, 1\]"):
        DartOptions(blend_gains=(0.1, 0.1, -1.0))


def test_bounds_takes_bound_form_and_warns_about_unused_sets(capsys):
    code, out, err = run(capsys, "bounds", "--set", "bound_form=exact", "--json")
    exact = json.loads(out)["r_min"]
    code2, out2, _ = run(capsys, "bounds", "--form", "exact", "--json")
    assert code == code2 == 0 and exact == json.loads(out2)["r_min"]
    assert exact == pytest.approx(0.0710026 * 1.144, rel=1e-3)  # README: larger by 1.144
    code, out, err = run(capsys, "bounds", "--set", "r=0.1", "--json")
    assert code == 0 and "--set r=0.1 has no effect on bounds" in err


def test_events_in_json(capsys):
    code, out, _ = run(capsys, "simulate", "--duration", "0.1", "--events", "--json")
    events = json.loads(out)["events"]
    assert code == 0 and len(events) == 20  # 10 ticks, both axes: the first 20 events
    assert {e["axis"] for e in events} == {"x", "y"}
    assert "restricted box empty" in events[0]["reason"]


def test_midrange_source_alias_reaches_both_plants(capsys):
    from ismpc_edu.cli.args import resolve_sets

    sets = resolve_sets(["w_m=zero"], preset("paper"), RobustParams(), scenario_knobs=True)
    assert sets.midrange_source == "zero" and sets.robust_items() == ["w_m=zero"]
    code, out, _ = run(capsys, "simulate", "--plant", "dart", "--set", "w_m=oracle",
                       "--duration", "0.05", "--json")
    assert code == 0 and json.loads(out)["midrange_source"] == "oracle"

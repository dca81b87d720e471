"""Every bad input of issue 13 is a clear error (exit code 2) naming what the user gave,
before any work; aliases, help texts and the --save confirmation."""

import json

import pytest

from ismpc_edu.cli import build_parser, main
from ismpc_edu.cli_args import subparsers
from ismpc_edu.exceptions import ParameterError
from ismpc_edu.params import (
    ALIASES,
    PARAMETER_HELP,
    GaitParams,
    RobustParams,
    apply_overrides,
    preset,
)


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
    (["simulate", "--set", "delta=0.003"], ["--set delta=0.003", "control_dt = 0.01 s must be "
                                            "<= delta = 0.003 s"]),
    (["simulate", "--set", "control_horizon=5"],
     ["--set control_horizon=5", "preview_horizon (T_p) = 2 s must be >= control_horizon"]),
    (["simulate", "--set", "zmp_box=0.5"],
     ["--set zmp_box=0.5", "zmp_box (d) = 0.5 m must be <= sole_length = 0.14 m"]),
    (["simulate", "--set", "T_c=5"], ["--set T_c=5 (T_c is control_horizon)"]),
    (["bounds", "--set", "d=0"], ["d is zmp_box", "zmp_box must be in (0, 0.5] m"]),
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
    for field in PARAMETER_HELP:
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

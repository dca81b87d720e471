import json
import subprocess
import sys

import pytest

from ismpc_edu.cli.main import main

LIP_KEYS = {"feasible", "infeasible_steps", "first_infeasible_time", "internally_stable",
            "max_zmp_violation", "zmp_left_foot", "steps_completed", "wall_s", "sim_time_s"}


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_bounds_json(capsys):
    code, out, _ = run(capsys, "bounds", "--preset", "paper", "--delta-max", "0.08", "--json")
    data = json.loads(out)
    assert code == 0
    assert set(data) == {"r_min", "r_max", "satisfiable", "delta_max_tolerable", "mu_max",
                         "proposition"}
    assert round(data["r_min"], 3) == 0.071 and data["r_max"] == pytest.approx(0.025)
    assert data["satisfiable"] is False and data["proposition"] == 1
    code, out, _ = run(capsys, "bounds", "--delta-max", "0.28", "--constant-midrange",
                       "--set", "control_horizon=0.3", "--json")
    data = json.loads(out)
    assert data["proposition"] == 2 and data["satisfiable"] is True
    assert data["r_max"] == pytest.approx(0.05 / 0.6)


def test_simulate_json_keys_and_values(capsys):
    code, out, _ = run(capsys, "simulate", "--plant", "lip", "--scenario", "push",
                       "--controller", "nominal", "--duration", "6", "--json")
    data = json.loads(out)
    assert code == 0 and LIP_KEYS <= set(data)
    assert data["feasible"] is False and data["internally_stable"] is False
    assert data["sim_time_s"] <= 6.0 + 1e-9


def test_bad_parameter_is_a_clear_error(capsys):
    code, _, err = run(capsys, "simulate", "--set", "delta_max=-3", "--json")
    assert code == 2 and "delta_max must be in [0, 20]" in err
    code, _, err = run(capsys, "bounds", "--set", "com_height=0", "--json")
    assert code == 2 and "com_height" in err


def test_console_script_entry_point():
    out = subprocess.run([sys.executable, "-m", "ismpc_edu.cli.main", "bounds", "--json"],
                         capture_output=True, text=True, check=True)
    assert json.loads(out.stdout)["r_max"] == pytest.approx(0.025)


@pytest.mark.parametrize("ext", ["json", "csv", "npz"])
def test_simulate_saves_plain_data(capsys, tmp_path, ext):
    import numpy as np

    path = tmp_path / f"run.{ext}"
    code, _, _ = run(capsys, "simulate", "--scenario", "push", "--controller", "robust",
                     "--duration", "3", "--save", str(path), "--json")
    assert code == 0 and path.exists()
    if ext == "json":
        data = json.loads(path.read_text())
        assert len(data["t"]) == 300 and data["events"][0]["axis"] in ("x", "y")
    elif ext == "csv":
        arr = np.genfromtxt(path, delimiter=",", names=True)
        assert arr.shape == (300,) and "zmp_y" in arr.dtype.names
    else:
        with np.load(path) as z:
            assert z["com"].shape == (300, 2)
    code, _, err = run(capsys, "simulate", "--duration", "1", "--save", str(tmp_path / "x.txt"))
    assert code == 2 and "argument --save: must end in" in err

"""`ismpc-edu simulate --plant dart` (and --html) and the side-by-side comparison."""

import json

import pytest

from ismpc_edu.cli.main import main
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.dart.compare import compare_dart
from ismpc_edu.viz.dart_recording import compare_dart_page

DART_KEYS = {"feasible", "infeasible_steps", "first_infeasible_time", "internally_stable",
             "max_zmp_violation", "zmp_left_foot", "steps_completed", "wall_s",
             "sim_time_s", "fell", "fall_time", "distance_m"}


def test_dart_push_nominal_falls_json(capsys):
    code = main(["simulate", "--plant", "dart", "--scenario", "push", "--controller",
                 "nominal", "--duration", "5", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and DART_KEYS <= set(data)
    assert data["fell"] is True and 2.5 < data["fall_time"] < 5.0
    assert data["steps_completed"] < 8
    assert data["feedback"] == "estimate" and data["midrange_source"] == "observer"


def test_dart_html_page(tmp_path, capsys):
    page = tmp_path / "run.html"
    code = main(["simulate", "--plant", "dart", "--scenario", "push", "--controller",
                 "robust", "--duration", "3", "--html", str(page), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["fell"] is False
    text = page.read_text()
    assert 2e5 < page.stat().st_size < 3e6 and "<html" in text.lower()


def test_html_needs_dart(capsys, tmp_path):
    code = main(["simulate", "--plant", "lip", "--html", str(tmp_path / "x.html")])
    assert code == 2 and "--html needs --plant dart" in capsys.readouterr().err


def test_compare_push_side_by_side(tmp_path):
    c = compare_dart_page("push", duration=4.5)
    nominal, robust = c.table()
    assert nominal["fell"] and not robust["fell"]
    assert robust["steps_completed"] > nominal["steps_completed"]
    assert robust["mean_lateral_com_offset_mm"] < -5  # leans against the push
    assert c.html.count("nominal") >= 1 and c.html.count("robust") >= 1
    # readable: an aligned text table and an HTML table; the page is saved or shown
    text = str(c.table()).splitlines()
    assert text[0].split("  ")[0] == "controller" and "fall at [s]" in text[0]
    assert text[2].startswith("nominal") and text[3].startswith("robust")
    assert "<th>mean lateral CoM offset [mm]</th>" in c.table()._repr_html_()
    assert "<table" in c._repr_html_() and c.html not in repr(c)
    path = c.save(tmp_path / "compare.html")
    assert path.read_text(encoding="utf-8") == c.html
    assert "srcdoc=" in c.show().data
    with pytest.raises(ParameterError, match="must end in .html"):
        c.save(tmp_path / "compare.txt")


def test_compare_validates_before_running():
    for kwargs, match in (({"scenario": "slope"}, "scenario must be one of"),
                          ({"duration": -1.0}, "duration must be in")):
        with pytest.raises(ParameterError, match=match):
            compare_dart(**kwargs)
    with pytest.raises(ParameterError, match="record_every must be an integer"):
        compare_dart_page("push", record_every=0)


def test_progress_callback_reports_ticks():
    from ismpc_edu.dart.simulate_dart import run_dart_scenario

    seen = []
    run_dart_scenario("none", "nominal", duration=1.0,
                      progress_callback=lambda k, n: seen.append((k, n)))
    assert seen[0] == (0, 100) and seen[-1] == (100, 100)
    assert len(seen) == 5  # every 25 ticks, then the end


def test_one_gait_preset_runs_its_r_with_the_default_loop(capsys):
    """``--preset one_gait``: r = 0.97 d / (2 T_c) (within Eq. (20)), the paper's
    Delta^max, and the default loop (IS-MPC fed the observer's estimate)."""
    from ismpc_edu.core.params import preset
    from ismpc_edu.dart.certification import R_FRACTION

    code = main(["simulate", "--plant", "dart", "--preset", "one_gait", "--scenario", "push",
                 "--controller", "robust", "--duration", "0.5", "--json"])
    data = json.loads(capsys.readouterr().out)
    g = preset("one_gait")
    assert code == 0 and data["feedback"] == "estimate"
    assert data["r"] == pytest.approx(R_FRACTION * g.zmp_box / (2 * g.control_horizon))
    assert data["r"] < g.zmp_box / (2 * g.control_horizon)
    assert data["delta_max"] == 0.08 and data["infeasible_steps"] == 0

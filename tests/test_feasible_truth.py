"""'Feasible' is not 'in the box': every result also counts the ticks with the ZMP outside
box (5) and outside the sole, and the ticks solved without the next tick's ZMP bound."""

from __future__ import annotations

import numpy as np
import pytest

from ismpc_edu.cli.main import main
from ismpc_edu.sim.result import ZMP_TOL


def _summary(capsys, *argv):
    import json

    assert main(["simulate", "--plant", "lip", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_a_feasible_run_can_leave_the_box_and_says_so(capsys):
    from ismpc_edu import preset, run_scenario
    from ismpc_edu.sim.scenarios import ScenarioOptions

    s = _summary(capsys, "--scenario", "push", "--controller", "nominal",
                 "--set", "push_acceleration=0.05")
    assert s["infeasible_steps"] == 0 and s["feasible"]
    assert s["zmp_outside_box_ticks"] > 0 and s["max_zmp_violation"] > ZMP_TOL
    assert s["tick_bound_missing_ticks"] > 0
    assert not s["zmp_left_foot"] and s["zmp_outside_sole_ticks"] == 0
    # recount from the series: the ZMP outside (5) one tick after a QP solved without the
    # next tick's bound (the QP bounds the ZMP at t_k + i delta only)
    res = run_scenario("push", "nominal", preset("paper"),
                       scenario_options=ScenarioOptions(push_acceleration=0.05))
    outside = np.flatnonzero(res.zmp_box_violation() > ZMP_TOL)
    missing = np.flatnonzero((res.feasible & (res.tick_bound == 0)).any(axis=1))
    assert outside.size == s["zmp_outside_box_ticks"]
    assert missing.size == s["tick_bound_missing_ticks"]
    assert set(outside) <= set(missing + 1) | set(missing + 2)
    assert float(res.zmp_box_violation().max()) == pytest.approx(s["max_zmp_violation"])


def test_undisturbed_walk_stays_in_the_box_at_every_tick(capsys):
    s = _summary(capsys, "--scenario", "none", "--controller", "nominal")
    assert s["zmp_outside_box_ticks"] == 0 and s["tick_bound_missing_ticks"] == 0


def test_the_fallback_leaves_the_box_but_not_the_sole(capsys):
    s = _summary(capsys, "--scenario", "ramps", "--controller", "robust")
    assert s["infeasible_steps"] == 1000  # the paper's r: every QP on the fallback
    assert s["zmp_outside_box_ticks"] > 100 and s["max_zmp_violation"] > 0.02
    assert s["zmp_outside_sole_ticks"] == 0 and not s["zmp_left_foot"]


def test_findings_quote_what_the_runs_give(capsys):
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "findings.md").read_text()
    push = _summary(capsys, "--scenario", "push", "--controller", "nominal",
                    "--set", "push_acceleration=0.05")
    ramps = _summary(capsys, "--scenario", "ramps", "--controller", "robust")
    assert f"`zmp_outside_box_ticks: {push['zmp_outside_box_ticks']}`" in text
    assert f"`max_zmp_violation: {push['max_zmp_violation']:.2g}`" in text
    assert f"`tick_bound_missing_ticks: {push['tick_bound_missing_ticks']}`" in text
    assert (f"outside (5) at {ramps['zmp_outside_box_ticks']} ticks, by up to "
            f"{ramps['max_zmp_violation'] * 1000:.0f} mm") in text

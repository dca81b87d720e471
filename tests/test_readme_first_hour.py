"""The figures of README's "Your first hour" and of the ramps claim in docs/findings.md come
from runs: each quoted ``key: value`` is in the text and is what the command prints."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ismpc_edu.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
FINDINGS = (ROOT / "docs" / "findings.md").read_text()
FIRST_HOUR = README.split("## Your first hour")[1].split("\n## ")[0]


def _run(capsys, *argv: str) -> dict:
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("argv,quoted", [
    (["bounds"], {"r_min": "0.0710026", "r_max": "0.025", "satisfiable": "False"}),
    (["simulate", "--scenario", "push", "--controller", "nominal"],
     {"internally_stable": "False", "diverged_at": "3.21", "zmp_left_foot": "True"}),
    (["simulate", "--scenario", "push", "--controller", "robust"],
     {"internally_stable": "True", "steps_completed": "18", "infeasible_steps": "1000",
      "mean_lateral_com_offset": "-0.0227936"}),
    (["simulate", "--scenario", "push", "--set", "r=0.025"],
     {"first_infeasible_time": "2.55"}),
])
def test_first_hour_figures_are_what_the_commands_print(capsys, argv, quoted):
    data = _run(capsys, *argv)
    for key, text in quoted.items():
        assert f"`{key}: {text}`" in FIRST_HOUR, key
        value = data[key]
        shown = f"{value:.6g}" if isinstance(value, float) else str(value)
        assert shown == text, (key, value)
    if "r=0.025" in argv:
        assert "only 15 of the 1000 QPs" in FIRST_HOUR and data["infeasible_steps"] == 15


def test_first_hour_save_confirmation(capsys, tmp_path):
    path = tmp_path / "run.npz"
    assert main(["simulate", "--scenario", "push", "--save", str(path)]) == 0
    out = capsys.readouterr().out
    assert f"wrote {path}: 1000 samples (t = 0 .. 9.99 s)" in out
    assert "`wrote run.npz: 1000 samples (t = 0 .. 9.99 s)`" in FIRST_HOUR


@pytest.mark.dart
def test_first_hour_dart_reports_the_fall(capsys):
    data = _run(capsys, "simulate", "--plant", "dart", "--scenario", "push",
                "--controller", "nominal")
    assert "(`fell`, `fall_time`)" in FIRST_HOUR
    assert isinstance(data["fell"], bool)
    assert (data["fall_time"] is None) == (not data["fell"])


def test_ramps_claim_with_the_papers_r(capsys):
    """README: with r = 0.035, 4 of 10 seeds diverge (5.03-8.79 s), 5 of 10 leave the
    foot; with Eq. (23)'s r all 10 stay internally stable; nominal diverges in 9."""
    rows = {name: [_run(capsys, "simulate", "--scenario", "ramps", "--seed", str(s), *extra)
                   for s in range(10)]
            for name, extra in (("r035", ["--set", "r=0.035"]), ("eq23", []),
                                ("nominal", ["--controller", "nominal"]))}
    div = sorted(r["diverged_at"] for r in rows["r035"] if r["diverged_at"] is not None)
    assert len(div) == 4 and (round(div[0], 2), round(div[-1], 2)) == (5.03, 8.79)
    assert sum(r["zmp_left_foot"] for r in rows["r035"]) == 5
    assert all(r["internally_stable"] and not r["zmp_left_foot"] for r in rows["eq23"])
    assert rows["eq23"][0]["r"] == pytest.approx(0.0593, abs=1e-4)
    nominal = sorted(r["diverged_at"] for r in rows["nominal"] if r["diverged_at"] is not None)
    assert len(nominal) == 9 and (round(nominal[0], 2), round(nominal[-1], 2)) == (3.77, 7.65)
    assert "4 of 10 runs diverge (at 5.03-8.79 s)" in FINDINGS
    assert "nominal diverges in 9 of 10 (at 3.77-7.65 s)" in FINDINGS

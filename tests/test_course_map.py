"""Notebook 00's tables: the glossary covers every symbol, with values from the presets,
and the course map lists every notebook of the course."""

from __future__ import annotations

import re
from pathlib import Path

from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.params import preset
from ismpc_edu.course.course_map import (
    GLOSSARY,
    NOTEBOOKS,
    course_map_html,
    glossary_html,
    glossary_rows,
    glossary_widget,
)

ROOT = Path(__file__).resolve().parents[1]

#: the symbols issue 11 asks notebook 00 to explain
REQUIRED = ["η", "x_u", "x_s", "w", "w_m", "Δmax", "r", "R(t)", "T_c", "T_p", "C", "P", "δ",
            "μmax", "β", "γ"]


def test_glossary_has_every_symbol_with_a_unit():
    names = [part.strip() for s in GLOSSARY for part in s.symbol.split(",")]
    for sym in REQUIRED:
        assert sym in names, f"{sym} missing from the glossary"
    assert all(s.unit for s in GLOSSARY)


def test_glossary_values_come_from_the_presets():
    rows = {r["symbol"]: r for r in glossary_rows()}
    for name in ("paper", "nao_dart"):
        g = preset(name)
        assert rows["η"][name] == f"{g.eta:.4f}"
        assert rows["C"][name] == str(g.C)
        b = restriction_slope_bounds(g, 0.08, 1)
        assert f"{b.r_min:.4f}" in rows["r"][name]
    assert rows["η"]["paper"] == "5.4523" and rows["η"]["nao_dart"] != rows["η"]["paper"]
    assert "<table" in glossary_html()


def test_course_map_lists_every_notebook_with_time_and_figure():
    files = sorted(p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.py"))
    assert [n.name for n in NOTEBOOKS] == files
    for n in NOTEBOOKS:
        assert n.minutes > 0 and n.objectives and n.main_figure and n.paper
    page = course_map_html()
    total = sum(n.minutes for n in NOTEBOOKS)
    assert f"{total // 60} h {total % 60} min" in page


def test_glossary_widget_switches_presets():
    w = glossary_widget()
    pick, table = w.children
    pick.value = ("paper",)
    assert "5.4523" in table.value and "6.1425" not in table.value
    pick.value = ("nao_dart",)
    assert "6.1425" in table.value


def test_notebooks_readme_points_to_00():
    text = (ROOT / "notebooks" / "README.md").read_text()
    assert re.search(r"`00_start_here`", text)


"""The outcome maps the notebooks read (``ismpc_edu/share/dart_outcome_maps.json``) are
what the current code gives: two cells of each are run again and must give the same
fall, fall time and number of infeasible QPs; and what notebooks 07/08 and
docs/stabilizer.md say of them holds.
"""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("dartpy")

from ismpc_edu.dart.outcome_maps import MAP_SPECS, load_maps, map_cells, run_cell  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def test_committed_maps_hold_every_cell_of_their_specs():
    maps = load_maps()
    assert set(maps) == set(MAP_SPECS)
    for name, spec in MAP_SPECS.items():
        entry = maps[name]
        assert entry["spec"]["config"] == spec.config
        assert entry["spec"]["scenario"] == spec.scenario
        assert [tuple(v) for v in (entry["spec"]["row_values"], entry["spec"]["col_values"])] \
            == [tuple(spec.row_values), tuple(spec.col_values)]
        got = sorted((c["controller"], str(c["row"]), str(c["col"])) for c in entry["cells"])
        want = sorted((c, str(r), str(k)) for c, r, k in map_cells(spec))
        assert got == want, name


def _sample():
    """Two cells per map: one per controller, at different rows and columns."""
    out = []
    for name, spec in MAP_SPECS.items():
        rows, cols = spec.row_values, spec.col_values
        out.append((name, "nominal", rows[1 % len(rows)], cols[2 % len(cols)]))
        out.append((name, "robust", rows[-1], cols[-2]))
    return out


@pytest.mark.parametrize("name, controller, row, col", _sample())
def test_committed_map_cell_matches_a_rerun(name, controller, row, col):
    entry = load_maps()[name]
    stored = next(c for c in entry["cells"] if c["controller"] == controller
                  and c["row"] == row and c["col"] == col)
    cell = run_cell(MAP_SPECS[name], controller, row, col, entry["duration"])
    assert (cell.fell, cell.fall_time, cell.infeasible) == (
        stored["fell"], stored["fall_time"], stored["infeasible"])


def _cells(name: str, controller: str, row=None) -> list[dict]:
    return [c for c in load_maps()[name]["cells"] if c["controller"] == controller
            and (row is None or c["row"] == row)]


def test_what_notebooks_07_and_08_read_out_of_the_maps():
    """The read-outs under the maps in notebooks 07 and 08, as the committed maps say."""
    # 07: on one gait the push separates the controllers at every phase and seed
    assert all(c["fell"] for c in _cells("one_gait_push", "nominal"))
    robust = _cells("one_gait_push", "robust")
    assert not any(c["fell"] for c in robust)
    assert sum(c["infeasible"] == 0 for c in robust) > len(robust) / 2  # "almost always"
    # 07: ... with the estimate and the blend at 0.1 and below; not at 0.2 and 0.5
    for row in ("estimate", 0.1, 0.05, 0.02, 0.01):
        assert not any(c["fell"] for c in _cells("one_gait_push_gain", "robust", row)), row
    for row in (0.2, 0.5):
        assert any(c["fell"] or c["infeasible"]
                   for c in _cells("one_gait_push_gain", "robust", row)), row
    assert all(c["fell"] for c in _cells("one_gait_push_gain", "nominal"))
    # 08: fed the estimate neither walks the ramps; robust walks every course only with
    # the blend at 0.02 or 0.01
    assert all(c["fell"] for c in _cells("one_gait_ramps", "nominal"))
    assert all(c["fell"] for c in _cells("one_gait_ramps", "robust"))
    for row in (0.02, 0.01):
        assert not any(c["fell"] for c in _cells("one_gait_ramps_gain", "robust", row))
    for row in ("estimate", 0.5, 0.2, 0.1, 0.05):
        assert all(c["fell"] for c in _cells("one_gait_ramps_gain", "robust", row)), row
    # 07: under the paper's preset the same outcome, every robust QP on the fallback
    assert all(c["fell"] for c in _cells("paper_push", "nominal"))
    assert all(not c["fell"] and c["infeasible"] == 1000 for c in _cells("paper_push", "robust"))
    # 07/08: no stabilizer part or observer rate turns the outcome round
    assert all(c["fell"] for c in _cells("one_gait_push_gains", "nominal"))
    fell = [c for c in _cells("one_gait_push_gains", "robust") if c["fell"]]
    assert [c["row"] for c in fell] == ["dcm_gain=1.5"]  # "all but one" (docs: dcm_gain)
    assert all(c["fell"] for c in _cells("one_gait_ramps_gains", "nominal"))
    assert all(c["fell"] for c in _cells("one_gait_ramps_gains", "robust"))


def test_docs_stabilizer_quotes_what_the_maps_show(capsys):
    """docs/stabilizer.md's block is `python -m ismpc_edu.dart.outcome_maps --describe`."""
    from ismpc_edu.dart.outcome_maps import main

    assert main(["--describe"]) == 0
    printed = capsys.readouterr().out.strip()
    doc = (ROOT / "docs" / "stabilizer.md").read_text(encoding="utf-8")
    assert f"```\n{printed}\n```" in doc


def test_the_live_push_try_of_notebook_07_holds_at_every_phase():
    """07's Try: 4 N for 0.3 s fells nominal and not robust at every phase of the map."""
    from ismpc_edu.dart.outcome_maps import smallest_falling

    least = smallest_falling(load_maps()["live_push"])
    assert all(f == 4.0 for f in least["nominal"].values())
    assert all(f is not None and f > 4.0 for f in least["robust"].values())
    assert len(set(least["robust"].values())) > 1  # "watch the phase decide"


def test_the_map_figure_draws_each_run_in_its_colour():
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.colors import to_hex

    from ismpc_edu.viz.outcome_maps import COLOURS, plot_outcome_map

    entry = load_maps()["one_gait_push_gain"]
    fig = plot_outcome_map(entry)
    drawn = {a.get_gid(): to_hex(a.get_facecolor()) for ax in fig.axes for a in ax.patches}
    assert len(drawn) == len(entry["cells"])
    for c in entry["cells"]:
        kind = "fell" if c["fell"] else "infeasible" if c["infeasible"] else "clean"
        assert drawn[f"cell:{c['controller']}:{c['row']}:{c['col']}"] == COLOURS[kind]

"""The committed DART sweep tables (``notebooks/data/*.parquet``) are what the current
code gives, and what notebooks 07 and 08 read out of them holds.

``test_notebook_caches`` checks that each table holds every run its notebook asks for
(by parameter hash); a change of the loop's code (a default of
:class:`~ismpc_edu.dart.options.DartOptions`, the stabilizer) leaves the hashes as they
were. So one robust run of each table is run again here and must give the same fall,
fall time and number of infeasible QPs.
"""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("dartpy")

from ismpc_edu.sweep.dart_maps import committed_tables, push_cases  # noqa: E402
from ismpc_edu.sweep.store import read_table  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "notebooks" / "data"


@pytest.mark.parametrize("name, make_spec", committed_tables(),
                         ids=[n for n, _ in committed_tables()])
def test_a_run_of_each_committed_dart_table_matches_the_code(name, make_spec):
    from ismpc_edu.sweep.run import run_one

    spec = make_spec()
    table = read_table(DATA / name).set_index("params_hash")
    runs = [r for r in spec.runs() if r.controller == "robust"]
    cfg = runs[len(runs) // 2]  # a robust run away from the zero-push corner
    row = run_one(cfg, ["fell", "fall_time", "infeasible_steps"])
    stored = table.loc[cfg.params_hash]
    assert row["status"] == "ok", row["error"]
    assert bool(row["fell"]) == bool(stored["fell"]), (name, cfg.values)
    assert int(row["infeasible_steps"]) == int(stored["infeasible_steps"]), (name, cfg.values)
    if row["fell"]:
        assert row["fall_time"] == pytest.approx(float(stored["fall_time"]), abs=1e-9)


def _fell(name: str):
    """{(controller, case, force): fell} of a committed push table."""
    t = push_cases(read_table(DATA / name))
    return {(r.controller, r.case, r.push_force_n): bool(r.fell) for r in t.itertuples()}


def test_what_notebook_07_reads_out_of_the_push_map():
    fell = _fell("dart_push_map.parquet")
    nominal = {k: v for k, v in fell.items() if k[0] == "nominal"}
    assert all(v == (k[2] > 0) for k, v in nominal.items())  # walks only without a push
    robust = {k: v for k, v in fell.items() if k[0] == "robust"}
    assert not any(v for k, v in robust.items() if k[1].startswith("com ") and k[2] <= 5)
    # "higher on the body the same force tips it sooner"
    for force in (5.0, 6.0):
        assert any(v for k, v in robust.items() if k[1].startswith("torso_com") and k[2] == force)


def test_what_notebook_08_reads_out_of_the_ramps_tables():
    paper = read_table(DATA / "dart_ramps_map.parquet")
    assert paper["fell"].astype(bool).all()  # both fall on every course
    cert = read_table(DATA / "dart_ramps_map_certified.parquet")
    robust, nominal = cert[cert.controller == "robust"], cert[cert.controller == "nominal"]
    assert not robust["fell"].astype(bool).any()
    assert (robust["infeasible_steps"] == 0).all()  # "with every QP feasible"
    assert nominal["fell"].astype(bool).all()


def test_what_notebook_07_reads_out_of_the_certified_push_tables():
    from ismpc_edu.sweep.dart_maps import certificate_check, pass_rates

    t = read_table(DATA / "dart_push_map_certified.parquet")
    robust = t[t.controller == "robust"]
    walked = ~robust["fell"].astype(bool)
    assert walked.sum() > len(robust) / 2  # "most of the map"
    assert (robust.loc[walked, "infeasible_steps"] == 0).all()
    assert pass_rates(t)["robust"]["max_force_walked_everywhere_n"] > 0
    assert t[t.controller == "nominal"]["fell"].astype(bool).all()  # also at 0 N
    check = certificate_check(t)
    assert check["within_band"] > 0 and check["within_band_infeasible"] == 0
    assert check["over_band_feasible"] > check["over_band"] / 2  # "most stayed feasible"
    seeds = read_table(DATA / "dart_push_seeds_certified.parquet")
    r = seeds[seeds.controller == "robust"]
    assert not r["fell"].astype(bool).any() and (r["infeasible_steps"] == 0).all()
    fell = _fell("dart_push_map_certified.parquet")
    torso = min(k[2] for k, v in fell.items() if v and k[0] == "robust" and "torso" in k[1])
    com = min(k[2] for k, v in fell.items() if v and k[0] == "robust" and k[1][:4] == "com ")
    assert torso < com  # "sooner at the torso's CoM"


def test_docs_findings_quotes_what_the_tables_show():
    """docs/findings.md's block is `python -m ismpc_edu.sweep.dart_maps`."""
    from ismpc_edu.sweep.dart_maps import describe_committed

    doc = (ROOT / "docs" / "findings.md").read_text(encoding="utf-8")
    assert "```\n" + "\n".join(describe_committed()) + "\n```" in doc

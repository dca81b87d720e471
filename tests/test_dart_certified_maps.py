"""The certified preset's evidence (issue 9): the committed pass/fail maps under
``--preset certified`` say what README.md states, and a sweep really runs the preset it
is given (gait, r, Delta and loop options)."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from ismpc_edu.cli.main import main
from ismpc_edu.core.params import preset
from ismpc_edu.dart.certification import MIDRANGE_RATE, certified_robust
from ismpc_edu.sweep import SweepSpec, read_table
from ismpc_edu.sweep.dart_maps import (
    HELD_OUT_RAMP_SEEDS,
    MAP_SEEDS,
    cache_path,
    infeasibility_onset,
    outcome_counts,
    pass_rates,
    push_map_spec,
    push_seeds_spec,
    ramps_map_spec,
)

pytestmark = pytest.mark.dart

TABLES = {
    "dart_push_map_certified": push_map_spec(preset="certified"),
    "dart_ramps_map_certified": ramps_map_spec(preset="certified",
                                               seeds=MAP_SEEDS + HELD_OUT_RAMP_SEEDS),
    "dart_push_seeds_certified": push_seeds_spec(),
}


def _table(name: str) -> pd.DataFrame:
    return pd.read_parquet(cache_path(f"{name}.parquet"))


@pytest.mark.parametrize("name", sorted(TABLES))
def test_certified_tables_are_the_specs_runs(name):
    """Each committed table holds exactly the runs of its library spec and of its TOML
    (the CLI's), all ok, all under the certified gait and r (that they are the current
    code's: tests/test_dart_tables_committed.py)."""
    table = _table(name)
    path = cache_path(f"{name}.toml")
    toml = SweepSpec.from_toml(path)
    hashes = {r.params_hash for r in TABLES[name].runs()}
    assert set(table["params_hash"]) == hashes == {r.params_hash for r in toml.runs()}
    assert (table["status"] == "ok").all()
    assert (table["preset"] == "certified").all()
    assert (table["control_horizon"] == 0.15).all() and (table["delta"] == 0.01).all()
    g = preset("certified")
    scenario = TABLES[name].runs()[0].scenario
    assert table["r"].astype(float).eq(certified_robust(scenario, g).r).all()
    # the certified loop rate-limits w_m (robust; nominal has no w_m)
    robust = table[table["controller"] == "robust"]
    assert robust["w_m_jump_max"].max() <= MIDRANGE_RATE * g.control_dt + 1e-9


def test_certified_push_seeds_as_the_readme_states():
    """The certificate's push (3.69 N), noise seeds 0-2 (in-sample) and 3-7 (held out):
    robust walks all 8 with 0 infeasible QPs and a seen band under Delta, nominal falls
    on all 8."""
    t = _table("dart_push_seeds_certified")
    c = outcome_counts(t)
    for part, n in (("in_sample", 3), ("held_out", 5)):
        assert c["robust"][part] == {"runs": n, "walked": n, "runs_with_infeasible": 0,
                                     "infeasible_qps": 0, "walked_all_feasible": n}
        assert c["nominal"][part]["walked"] == 0 and c["nominal"][part]["runs"] == n
    robust = t[t["controller"] == "robust"]
    assert (robust["seen_band_max"] < robust["delta_max"]).all()
    # the true |w - w_m| is far outside Delta while every QP stays feasible: the band the
    # certificate bounds is the one the loop injects, not the push itself
    assert (robust["w_band_max"] > 4 * robust["delta_max"]).all()


def test_a_sweep_runs_the_preset_of_each_run(tmp_path, capsys):
    """A 2-run sweep through the CLI with a preset axis: each row has its preset's gait,
    r and loop options (w_m moves at most MIDRANGE_RATE * delta per tick only under
    ``certified``), so map code that dropped the preset, its r or its loop options fails
    here."""
    spec = tmp_path / "presets.toml"
    spec.write_text(
        'plant = "dart"\nscenario = "push"\ncontroller = "robust"\nduration = 1.0\n'
        'preset = ["nao_dart", "certified"]\n'
        'metrics = ["infeasible_steps", "fell", "r", "w_m_jump_max", "seen_band_max"]\n',
        encoding="utf-8")
    out = tmp_path / "presets.parquet"
    code = main(["sweep", str(spec), "--out", str(out), "--scheduler", "serial", "--json"])
    info = json.loads(capsys.readouterr().out)
    assert code == 0 and info["statuses"] == {"ok": 2}
    rows = read_table(out).set_index("preset")
    cert, paper = rows.loc["certified"], rows.loc["nao_dart"]
    g = preset("certified")
    assert cert["control_horizon"] == g.control_horizon and cert["delta"] == g.delta
    assert paper["control_horizon"] == preset("nao_dart").control_horizon
    assert cert["applied_r"] == pytest.approx(certified_robust("push", g).r)
    assert cert["w_m_jump_max"] <= MIDRANGE_RATE * g.control_dt + 1e-9
    assert paper["w_m_jump_max"] > 2 * MIDRANGE_RATE * g.control_dt
    # the paper's r is above d / (2 T_c): every QP of its first second is infeasible
    assert cert["infeasible_steps"] == 0 and paper["infeasible_steps"] > 0


def test_certified_ramps_as_the_readme_states():
    """Course seeds 0-4 (in-sample) and 5-9 (held out): robust walks all 10 with 0
    infeasible QPs and a seen band under Delta; nominal falls on all 10."""
    t = _table("dart_ramps_map_certified")
    c = outcome_counts(t)
    for part in ("in_sample", "held_out"):
        assert c["robust"][part] == {"runs": 5, "walked": 5, "runs_with_infeasible": 0,
                                     "infeasible_qps": 0, "walked_all_feasible": 5}
        assert c["nominal"][part]["walked"] == 0
        assert c["nominal"][part]["runs_with_infeasible"] == 5
    robust = t[t["controller"] == "robust"]
    assert (robust["seen_band_max"] < robust["delta_max"]).all()
    assert (robust["steps_completed"] == 18).all()
    nominal = t[t["controller"] == "nominal"]
    assert nominal["fell"].astype(bool).all()
    # the paper's preset on the same 5 courses: both controllers fall on all
    paper = pass_rates(pd.read_parquet(cache_path("dart_ramps_map.parquet")))
    assert paper["nominal"]["walked"] == 0 and paper["robust"]["walked"] == 0


def test_certified_push_map_as_notebook_07_states():
    """81 cases per controller: robust walks most, each with 0 infeasible QPs, and falls
    only with infeasible QPs, at seen bands above Delta; every run whose seen band stayed
    under Delta was feasible (the certificate's claim); nominal falls in all 81, also at
    0 N (under the paper's preset it walked the 9 at 0 N)."""
    t = _table("dart_push_map_certified")
    rates = pass_rates(t)
    assert rates["robust"]["runs"] == 81 and rates["robust"]["walked"] > 81 / 2
    assert rates["robust"]["max_force_walked_everywhere_n"] >= 3.0
    assert rates["nominal"]["walked"] == 0
    r = t[t["controller"] == "robust"]
    walked, infeasible = ~r["fell"].astype(bool), r["infeasible_steps"] > 0
    assert (walked == ~infeasible).all()  # walked <=> every QP feasible
    inside = r["seen_band_max"] <= r["delta_max"]
    assert inside.sum() > 0 and not infeasible[inside].any()
    assert r.loc[infeasible, "seen_band_max"].min() > r["delta_max"].iloc[0]
    onset = infeasibility_onset(t)["robust"]
    first = {k: v["first_infeasible_force_n"] for k, v in onset.items()}
    assert all(first[k] is None for k in first if k.startswith("pelvis"))
    paper = pass_rates(pd.read_parquet(cache_path("dart_push_map.parquet")))
    assert paper["nominal"]["walked"] == 9  # the 0 N column


def test_a_robust_axis_overrides_the_certified_robust_parameters():
    """As ``simulate --preset certified --set ...``: the certified r and Delta unless a
    robust parameter is given; the gait stays the preset's either way."""
    g = preset("certified")
    plain = SweepSpec(plant="lip", scenario="ramps", preset="certified").runs()[0]
    assert plain.robust == certified_robust("ramps", g) and plain.gait == g
    given = SweepSpec(plant="lip", scenario="ramps", preset="certified",
                      axes={"Delta_max": [0.3]}).runs()[0]
    assert given.robust.delta_max == 0.3 and given.robust.r != plain.robust.r
    assert given.gait == g

"""Issue 9's evidence: pass/fail maps, figures, npz, correlation (the certified
configuration: tests/test_certification_dart.py)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from ismpc_edu.cli.main import main
from ismpc_edu.dart.simulate_dart import run_dart_scenario
from ismpc_edu.sweep.dart_maps import (
    PUSH_FORCES_N,
    PUSH_PHASES,
    PUSH_POINTS,
    cache_path,
    pass_rates,
    push_map_spec,
    ramps_map_spec,
)

pytestmark = pytest.mark.dart


def test_pass_fail_maps_are_committed_and_complete():
    push = pd.read_parquet(cache_path("dart_push_map.parquet"))
    ramps = pd.read_parquet(cache_path("dart_ramps_map.parquet"))
    assert (push["status"] == "ok").all() and (ramps["status"] == "ok").all()
    # every cell of force x onset x point, for both controllers
    assert set(push["params_hash"]) == {r.params_hash for r in push_map_spec().runs()}
    cells = push.groupby(["controller", "push_point", "push_phase"]).size()
    assert len(cells) == 2 * len(PUSH_POINTS) * len(PUSH_PHASES)
    forces = sorted(push["push_force_n"].astype(float).round(1).unique())
    assert forces == list(PUSH_FORCES_N)
    assert set(ramps["params_hash"]) == {r.params_hash for r in ramps_map_spec().runs()}
    assert sorted(ramps["seed"].unique()) == [0, 1, 2, 3, 4]
    rates = pass_rates(push)
    assert set(rates) == {"nominal", "robust"} and rates["robust"]["runs"] == 81
    # with no push (0 N) both controllers walk the 10 s at every onset and point
    zero = push[push["push_force_n"].astype(float) < 0.05]
    assert len(zero) == 18 and not zero["fell"].any()


def test_cli_figure_and_npz(tmp_path, capsys):
    fig, npz = tmp_path / "fig4.png", tmp_path / "run.npz"
    code = main(["simulate", "--plant", "dart", "--scenario", "ramps", "--controller",
                 "robust", "--duration", "2.5", "--figure", str(fig), "--save", str(npz),
                 "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and {"fell", "fall_time", "steps_completed", "distance_m",
                          "infeasible_steps"} <= set(out)
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and fig.stat().st_size > 30_000
    d = np.load(npz)
    for key in ("t", "com", "zmp", "w", "w_hat", "w_m", "feasible", "slope_under_com"):
        assert key in d.files
    assert d["slope_under_com"].shape == d["t"].shape
    assert np.nanmax(np.abs(d["slope_under_com"])) <= np.radians(1.6) + 1e-12
    # w is the model's: -g sin(pitch of the support frame), not read from the terrain
    np.testing.assert_allclose(d["w"][:, 0], -9.81 * np.sin(d["frame_pitch"]), atol=1e-12)


def test_cli_figure_needs_dart(capsys, tmp_path):
    code = main(["simulate", "--plant", "lip", "--figure", str(tmp_path / "f.png")])
    assert code == 2 and "--figure needs --plant dart" in capsys.readouterr().err


def _pooled_correlation(controller: str) -> float:
    w, w_hat = [], []
    for seed in range(5):
        r = run_dart_scenario("ramps", controller, duration=10.0, seed=seed)
        w.append(r.w[:, 0])
        w_hat.append(r.w_hat[:, 0])
    return float(np.corrcoef(np.concatenate(w), np.concatenate(w_hat))[0, 1])


def test_observer_follows_the_slope_disturbance():
    """Done-when item: w_hat on the ramps follows the true slope disturbance on x
    (correlation >= 0.6), pooled over the 5 course seeds of the map, for both controllers
    (measured with the defaults: robust 0.92, nominal 0.82; with the earlier LIP-only
    observer 0.47 and 0.62: robots/README.md, "Observer options on the ramps")."""
    assert _pooled_correlation("robust") >= 0.6
    assert _pooled_correlation("nominal") >= 0.6

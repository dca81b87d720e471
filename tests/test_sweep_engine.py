"""Sweeps on Dask: a real LocalCluster gives the serial path's rows; failures are rows;
the Parquet table resumes; maps aggregate the table."""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
import pytest
from distributed import Client, LocalCluster

from ismpc_edu.sim.simulate import run_scenario
from ismpc_edu.sweep import SweepSpec, map_table, plot_map, read_table, run_sweep

#: columns that legitimately differ between two executions of the same run
TIMING = ("worker", "elapsed_s", "wall_s")


def tiny_spec(**kw) -> SweepSpec:
    """8 short LIP runs, and 2 DART runs that fail (the paper's z_c is out of the NAO's
    reach): a failing run must be a row, not a stop."""
    base = dict(plant=["lip", "dart"], scenario="random", preset="paper",
                controller=["nominal", "robust"], duration=1.5,
                axes={"delta_max": [0.02, 0.08], "seed": [0, 1]}, batch_seconds=0.2)
    base.update(kw)
    return SweepSpec(**base)


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    """Without the timing columns; holes as None whatever the column's dtype."""
    out = df.drop(columns=[c for c in TIMING if c in df.columns]).reset_index(drop=True)
    out = out.astype(object)
    return out.where(out.notna(), None)


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0", scheduler_kwargs={"dashboard": False},
                      silence_logs=logging.ERROR) as cl, Client(cl) as client:
        yield cl, client


def test_local_cluster_gives_the_serial_rows(cluster, tmp_path):
    _, client = cluster
    spec = tiny_spec()
    serial = run_sweep(spec, out=tmp_path / "serial.parquet", scheduler="serial",
                       progress=False)
    dask = run_sweep(spec, out=tmp_path / "dask.parquet", scheduler=client, progress=False)
    assert len(serial) == len(dask) == spec.n_runs == 16
    pd.testing.assert_frame_equal(comparable(serial), comparable(dask))
    # the rows really came from two worker processes (and the pilot runs in this one)
    workers = set(dask["worker"])
    assert len(workers) >= 3, workers
    assert dask.attrs["sweep"]["tasks"] < spec.n_runs  # LIP runs were batched
    # the table on disk is the returned one
    pd.testing.assert_frame_equal(comparable(read_table(tmp_path / "dask.parquet")),
                                  comparable(dask))
    # one row per run: every parameter, the summary's metrics, version and hash
    row = dask.iloc[0]
    for col in ("params_hash", "status", "plant", "controller", "seed", "delta_max", "r",
                "com_height", "push_acceleration", "infeasible_steps", "internally_stable",
                "max_divergence", "version"):
        assert col in dask.columns, col
    assert row["params_hash"] == spec.runs()[0].params_hash
    # the LIP metrics are those of the same closed loop run directly
    lip = dask[dask["plant"] == "lip"]
    assert (lip["status"] == "ok").all()
    c = spec.runs()[3]
    direct = run_scenario(c.scenario, c.controller, gait=c.gait, robust=c.robust,
                          duration=c.duration, seed=c.seed).summary()
    got = dask[dask["params_hash"] == c.params_hash].iloc[0]
    for k in ("infeasible_steps", "internally_stable", "max_divergence", "steps_completed"):
        assert got[k] == direct[k], k
    # a failing run is a recorded row with its error
    dart = dask[dask["plant"] == "dart"]
    assert len(dart) == 8 and (dart["status"] == "error").all()
    assert dart["error"].str.contains("com_height 0.33 m is not reachable").all()


def test_resume_skips_finished_runs(tmp_path):
    out = tmp_path / "maps.parquet"
    small = tiny_spec(plant="lip", axes={"delta_max": [0.02], "seed": [0, 1]})
    first = run_sweep(small, out=out, scheduler="serial", progress=False)
    assert first.attrs["sweep"]["ran"] == 4
    big = tiny_spec(plant="lip")  # the 4 runs above and 4 more
    second = run_sweep(big, out=out, scheduler="serial", progress=False)
    assert second.attrs["sweep"]["skipped"] == 4 and second.attrs["sweep"]["ran"] == 4
    assert len(read_table(out)) == 8 == len(second)
    kept = second.set_index("params_hash").loc[first["params_hash"]]
    assert (kept["elapsed_s"].to_numpy() == first["elapsed_s"].to_numpy()).all()
    third = run_sweep(big, out=out, scheduler="serial", progress=False)
    assert third.attrs["sweep"]["ran"] == 0


def test_map_table_aggregates_over_seeds_and_plots(tmp_path):
    spec = tiny_spec(plant="lip", axes={"delta_max": [0.02, 0.08], "r": [0.01, 0.05],
                                        "seed": [0, 1]})
    table = run_sweep(spec, scheduler="serial", progress=False)
    grids = map_table(table, "delta_max", "r", "infeasible_steps")
    assert set(grids) == {"nominal", "robust"}
    g = grids["robust"]
    assert list(g.columns) == [0.02, 0.08] and list(g.index) == [0.01, 0.05]
    sel = table[(table.controller == "robust") & (table.delta_max == 0.08) & (table.r == 0.05)]
    assert len(sel) == 2
    assert g.loc[0.05, 0.08] == pytest.approx(sel["infeasible_steps"].mean())
    # r = 0.05 > r_max = d / (2 T_c) = 0.025: the restricted box is empty, every QP fails
    assert g.loc[0.05, 0.08] == pytest.approx(150)
    frac = map_table(table, "delta_max", "r", "internally_stable")["robust"]
    assert np.all((frac.to_numpy() >= 0) & (frac.to_numpy() <= 1))
    fig = plot_map(table, "delta_max", "r", "infeasible_steps")
    assert len(fig.axes) == 3  # two panels and the colour bar
    assert [a.get_title() for a in fig.axes[:2]] == ["controller = nominal",
                                                     "controller = robust"]


def test_progress_widget_follows_the_sweep(tmp_path):
    from ismpc_edu.sweep.progress import SweepProgress

    out = tmp_path / "maps.parquet"
    spec = tiny_spec(axes={"delta_max": [0.02], "seed": [0]})  # 2 LIP ok, 2 DART errors
    bar = SweepProgress()
    seen: list[int] = []
    update = bar.update
    bar.update = lambda done, failed: (seen.append(done), update(done, failed))
    run_sweep(spec, out=out, scheduler="serial", progress=bar)
    assert seen == [1, 2, 3, 4]
    assert bar.bar.max == 4 and bar.bar.value == 4
    assert bar.bar.bar_style == "warning"  # two runs failed
    assert "<b>4/4</b> runs" in bar.label.value and "2 failed" in bar.label.value
    again = SweepProgress()
    run_sweep(spec, out=out, scheduler="serial", progress=again)
    assert again.bar.value == 4 and "4 from the table" in again.label.value


def test_batches_dart_alone_lip_by_cost():
    from ismpc_edu.sweep.engine import make_batches

    runs = tiny_spec(duration=2.0).runs()  # 8 LIP runs, then 8 DART runs
    batches = make_batches(runs, cost_per_sim_s=0.05, batch_seconds=0.5, n_workers=1)
    lip = [b for b in batches if b[0].plant == "lip"]
    dart = [b for b in batches if b[0].plant == "dart"]
    assert [len(b) for b in dart] == [1] * 8
    assert all(r.plant == "lip" for b in lip for r in b)
    # each LIP task reaches the 0.5 s target: 0.05 s/s x 2 s = 0.1 s per run, 5 per task
    assert [len(b) for b in lip] == [5, 3]
    flat = [r.params_hash for b in batches for r in b]
    assert sorted(flat) == sorted(r.params_hash for r in runs)  # each run once
    assert [r.params_hash for b in lip for r in b] == [r.params_hash for r in runs[:8]]
    # a sweep shorter than 0.5 s per worker is split evenly over the workers
    small = make_batches(runs[:8], cost_per_sim_s=0.01, batch_seconds=0.5, n_workers=2)
    assert [len(b) for b in small] == [4, 4]


def test_metrics_keep_only_the_named_summary_keys():
    spec = tiny_spec(plant="lip", controller="robust", axes={"seed": [0]},
                     metrics=["infeasible_steps", "internally_stable"])
    table = run_sweep(spec, scheduler="serial", progress=False)
    assert {"infeasible_steps", "internally_stable"} <= set(table.columns)
    assert "max_divergence" not in table.columns and "label" not in table.columns
    assert table["delta_max"].tolist() == [0.08]  # the random scenario's base Delta^max

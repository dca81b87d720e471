"""Sweeps against real Dask processes: a worker killed mid-sweep, and a cluster started by
hand (``dask scheduler`` / ``dask worker``) reached through ``--scheduler``."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import dask
import pandas as pd
from distributed import Client, LocalCluster

from ismpc_edu.sweep import SweepSpec, read_table, run_sweep

BIN = Path(sys.executable).parent
TIMING = ("worker", "elapsed_s", "wall_s")


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    """Without the timing columns; holes as None whatever the column's dtype."""
    out = df.drop(columns=[c for c in TIMING if c in df.columns]).reset_index(drop=True)
    out = out.astype(object)
    return out.where(out.notna(), None)


class KillOnFirstTask:
    """A progress object that kills, by PID, a worker busy with a task as soon as the first
    task's rows are on disk, and keeps a copy of the table as it was then."""

    def __init__(self, client: Client, out: Path, pilot_rows: int) -> None:
        self.client, self.out, self.pilot_rows = client, out, pilot_rows
        self.killed_pid: int | None = None
        self.on_disk: pd.DataFrame | None = None

    def start(self, total: int, skipped: int) -> None: ...

    def close(self) -> None: ...

    def update(self, done: int, failed: int) -> None:
        if self.killed_pid is not None or done <= self.pilot_rows:
            return
        self.on_disk = read_table(self.out)
        busy = [w for w, keys in self.client.processing().items() if keys]
        assert busy, "no worker is running a task: the sweep is too short for this test"
        pids = self.client.run(os.getpid, workers=busy[:1])
        self.killed_pid = next(iter(pids.values()))
        os.kill(self.killed_pid, signal.SIGKILL)


def test_killed_worker_loses_no_finished_row_and_resume_completes(tmp_path):
    spec = SweepSpec(plant="lip", scenario="random", controller=["nominal", "robust"],
                     duration=3.0, seed=[0, 1, 2, 3], batch_seconds=0.2,
                     axes={"delta_max": [0.02, 0.05, 0.08, 0.1]})  # 32 runs
    out = tmp_path / "maps.parquet"
    # no retry of a task whose worker died: it becomes "crashed" rows at once
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                         dashboard_address=":0", scheduler_kwargs={"dashboard": False},
                         silence_logs=logging.CRITICAL) as cluster, Client(cluster) as client:
        killer = KillOnFirstTask(client, out, pilot_rows=2)
        first = run_sweep(spec, out=out, scheduler=client, progress=killer, flush_every=0)
        assert killer.killed_pid is not None
        # the sweep went on: every run has a row; the killed worker's task(s) are crashed
        assert len(first) == 32 and set(first["params_hash"]) == {
            r.params_hash for r in spec.runs()}
        crashed = first[first["status"] == "crashed"]
        assert len(crashed) >= 1
        assert crashed["error"].str.contains("KilledWorker").all()
        assert set(first["status"]) <= {"ok", "crashed"}
        # no row that was finished (on disk) at the kill was lost or changed
        before = killer.on_disk
        assert len(before) >= 3
        after = read_table(out).set_index("params_hash").loc[before["params_hash"]]
        pd.testing.assert_frame_equal(comparable(after.reset_index()), comparable(before))
        # resume runs exactly the crashed runs, and the table is complete
        second = run_sweep(spec, out=out, scheduler=client, progress=False)
    assert second.attrs["sweep"]["ran"] == len(crashed)
    assert (second["status"] == "ok").all() and len(read_table(out)) == 32
    serial = run_sweep(spec, scheduler="serial", progress=False)
    pd.testing.assert_frame_equal(comparable(second), comparable(serial))


def _wait_for(predicate, timeout: float, what: str) -> None:
    t0 = time.monotonic()
    while not predicate():
        if time.monotonic() - t0 > timeout:
            raise TimeoutError(f"timed out waiting for {what}")
        time.sleep(0.1)


def test_cli_sweep_on_a_cluster_started_by_hand(tmp_path):
    sched_file = tmp_path / "scheduler.json"
    procs: list[subprocess.Popen] = []
    log = (tmp_path / "dask.log").open("w")
    try:
        procs.append(subprocess.Popen(
            [str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--dashboard-address", "127.0.0.1:0",
             "--scheduler-file", str(sched_file)], stdout=log, stderr=log))
        _wait_for(sched_file.exists, 60, "the scheduler file")
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen(
            [str(BIN / "dask"), "worker", address, "--host", "127.0.0.1", "--nworkers", "1",
             "--nthreads", "1", "--no-dashboard", "--no-nanny"], stdout=log, stderr=log))
        with Client(address, set_as_default=False) as c:
            c.wait_for_workers(1, timeout=60)
            (worker_pid,) = c.run(os.getpid).values()
        spec = tmp_path / "spec.toml"
        spec.write_text('scenario = "push"\ncontroller = ["nominal", "robust"]\n'
                        'duration = 1.5\n[axes]\npush_acceleration = [0.3, 0.71]\n')
        out = tmp_path / "maps.parquet"
        res = subprocess.run([str(BIN / "ismpc-edu"), "sweep", str(spec), "--out", str(out),
                              "--scheduler", address, "--json"],
                             capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, res.stderr
        info = json.loads(res.stdout.strip().splitlines()[-1])
        assert info["runs"] == 4 and info["statuses"] == {"ok": 4}
        table = read_table(out)
        # the two runs after the pilot ran on the worker started by hand
        assert f":{worker_pid}" in " ".join(table["worker"])
        serial = run_sweep(SweepSpec.from_toml(spec), scheduler="serial", progress=False)
        pd.testing.assert_frame_equal(comparable(table), comparable(serial))
    finally:
        for p in reversed(procs):  # stop by PID: worker, then scheduler
            os.kill(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.kill(p.pid, signal.SIGKILL)
                p.wait(timeout=5)
        log.close()

"""Sweep tables cannot be corrupted by use: a second writer, a typo, a foreign or truncated
table, another spec's table, a huge spec, an unreachable scheduler, a planted symlink, a
full disk. Each case is refused before any work, in one line and with exit code 2, or
loses nothing."""

from __future__ import annotations

import errno
import itertools
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import pytest

from ismpc_edu.cli.main import main
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.sweep import SweepSpec, read_table, run_sweep
from ismpc_edu.sweep import spec as spec_module
from ismpc_edu.sweep.budget import MAX_RUNS, WORKERS_PER_CORE, bounded_workers, cores
from ismpc_edu.sweep.cluster import remove_stale_scratch
from ismpc_edu.sweep.lock import TableBusy, TableLock
from ismpc_edu.sweep.run import package_version
from ismpc_edu.sweep.store import ResultStore, read_info

BIN = Path(sys.executable).parent

SPEC_A = ('scenario = "push"\ncontroller = ["nominal", "robust"]\nduration = 5.0\n'
          'seed = [0, 1, 2, 3, 4]\n[axes]\npush_acceleration = [0.2, 0.4, 0.6, 0.8]\n'
          'r = [0.01, 0.02]\n')  # 80 runs, several seconds serially
SPEC_B = ('scenario = "push"\ncontroller = "robust"\nduration = 1.0\n'
          '[axes]\npush_acceleration = [0.3, 0.5]\n')  # 2 runs


def small(**kw) -> SweepSpec:
    base = dict(scenario="push", controller=["nominal", "robust"], duration=1.0,
                axes={"push_acceleration": [0.2, 0.6]})
    base.update(kw)
    return SweepSpec(**base)


def cli(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def error_line(err: str) -> str:
    """The one error line (besides the sweep's size line): no traceback, no log."""
    lines = [ln for ln in err.strip().splitlines()
             if ln and not (ln.startswith("sweep ") and " runs, about " in ln)]
    assert len(lines) == 1, f"expected one line, got {err!r}"
    assert lines[0].startswith("ismpc-edu: error: ")
    return lines[0]


# --------------------------------------------------------------------------- writers
def test_a_second_writer_is_refused_at_once_naming_the_first(tmp_path):
    (tmp_path / "b.toml").write_text(SPEC_B)
    out = tmp_path / "shared.parquet"
    with TableLock(out):  # this process is "the first sweep"
        refused = subprocess.run(
            [str(BIN / "ismpc-edu"), "sweep", str(tmp_path / "b.toml"), "--out", str(out),
             "--scheduler", "serial", "--no-progress"],
            capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2, refused
    line = error_line(refused.stderr)
    assert f"is being written by pid {os.getpid()}" in line and "--wait" in line
    assert not out.exists()


def test_two_concurrent_writers_lose_nothing(tmp_path):
    (tmp_path / "a.toml").write_text(SPEC_A)
    (tmp_path / "b.toml").write_text(SPEC_B)
    out = tmp_path / "shared.parquet"
    cmd = [str(BIN / "ismpc-edu"), "sweep", "--scheduler", "serial", "--no-progress",
           "--out", str(out)]
    first = subprocess.Popen(cmd + [str(tmp_path / "a.toml")], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    lock = tmp_path / ".shared.parquet.lock"
    deadline = time.monotonic() + 120
    while not lock.exists():
        assert first.poll() is None, first.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.05)
    second = subprocess.run(cmd + [str(tmp_path / "b.toml"), "--wait", "300", "--force"],
                            capture_output=True, text=True, timeout=400)
    assert first.wait(timeout=300) == 0, first.communicate()
    assert second.returncode == 0, second.stderr
    assert "waiting for pid" in second.stderr  # it did run while the first one wrote
    table = read_table(out)
    assert len(table) == 82 and table["params_hash"].is_unique  # both sweeps' rows
    assert (table["status"] == "ok").all()
    assert not lock.exists()
    assert len(read_info(out).specs) == 2


def test_lock_in_process_refuses_and_times_out(tmp_path):
    out = tmp_path / "t.parquet"
    with TableLock(out):
        with pytest.raises(TableBusy, match="being written by pid"):
            TableLock(out).acquire()
        t0 = time.monotonic()
        with pytest.raises(TableBusy, match=r"waited 0\.5 s"):
            TableLock(out, wait=0.5).acquire()
        assert time.monotonic() - t0 >= 0.45
    with TableLock(out):  # released: free again
        pass


# --------------------------------------------------------------------------- metrics
def test_metric_typo_is_refused_with_a_suggestion(capsys, tmp_path):
    with pytest.raises(ParameterError, match=r"unknown metric 'feasble'.*did you mean "
                                             r"'feasible'"):
        small(metrics=["feasble"])
    spec = tmp_path / "typo.toml"
    spec.write_text('scenario = "push"\nduration = 1.0\nmetrics = ["feasble"]\n')
    code, _, err = cli(capsys, "sweep", str(spec), "--out", str(tmp_path / "t.parquet"))
    assert code == 2 and "did you mean 'feasible'" in error_line(err)
    assert not (tmp_path / "t.parquet").exists()


def test_a_dart_metric_on_the_lip_is_refused():
    with pytest.raises(ParameterError, match="'fell' is a metric of plant 'dart' only"):
        small(metrics=["fell"])
    SweepSpec(plant="dart", scenario="push", metrics=["fell", "infeasible_onsets"])


def test_a_metric_added_later_is_computed_not_left_empty(tmp_path):
    out = tmp_path / "m.parquet"
    first = run_sweep(small(metrics=["infeasible_steps"]), out=out, scheduler="serial",
                      progress=False)
    assert "feasible" not in first.columns
    again = run_sweep(small(metrics=["infeasible_steps", "feasible"]), out=out,
                      scheduler="serial", progress=False)
    assert again.attrs["sweep"]["ran"] == 4  # the rows lacked the metric: run again
    assert again["feasible"].notna().all()
    third = run_sweep(small(metrics=["feasible"]), out=out, scheduler="serial",
                      progress=False)
    assert third.attrs["sweep"]["ran"] == 0  # covered now


def test_rows_older_than_a_summary_key_are_run_again(tmp_path):
    out = tmp_path / "all.parquet"
    run_sweep(small(), out=out, scheduler="serial", progress=False)
    store = ResultStore(out)
    rows = store.frame()
    assert rows["metric_set"].str.contains("zmp_outside_box_ticks").all()
    # rows made before the summary had zmp_outside_box_ticks (the key and its column)
    rows["metric_set"] = rows["metric_set"].str.replace("zmp_outside_box_ticks,", "")
    older = ResultStore(tmp_path / "older.parquet")
    older.add(rows.drop(columns=["zmp_outside_box_ticks"]).to_dict("records"))
    older.flush()
    again = run_sweep(small(), out=tmp_path / "older.parquet", scheduler="serial",
                      progress=False)
    assert again.attrs["sweep"]["ran"] == 4 and again["zmp_outside_box_ticks"].notna().all()


@pytest.mark.dart
def test_metric_names_are_exactly_the_keys_a_dart_run_reports():
    """The DART-only list of :mod:`ismpc_edu.sweep.metric_names` against a real run: every
    key of its row is accepted, and every listed name is in the row (none is stale)."""
    from ismpc_edu.sweep import SweepSpec
    from ismpc_edu.sweep.metric_names import DART_ONLY, known_metrics
    from ismpc_edu.sweep.run import BAND_METRICS, _simulate, infeasibility_columns

    (cfg,) = SweepSpec(plant="dart", scenario="push", duration=0.1).runs()
    res = _simulate(cfg, want_band=True)
    keys = set(res.summary()) | set(infeasibility_columns(
        res.extra.get("infeasibility") or {"by_cause": {}})) | set(BAND_METRICS)
    assert keys <= set(known_metrics(("dart",))), keys - set(known_metrics(("dart",)))
    assert set(DART_ONLY) <= keys, set(DART_ONLY) - keys


# --------------------------------------------------------------------------- tables
def test_foreign_and_truncated_tables_are_one_line_errors(capsys, tmp_path):
    foreign = tmp_path / "foreign.parquet"
    pd.DataFrame({"a": [1, 2]}).to_parquet(foreign)
    truncated = tmp_path / "truncated.parquet"
    truncated.write_bytes(foreign.read_bytes()[:200])
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC_B)
    before = foreign.read_bytes()
    for path, words in ((foreign, "no sweep table"), (truncated, "not a readable Parquet")):
        code, _, err = cli(capsys, "sweep", str(spec), "--out", str(path), "--scheduler",
                           "serial")
        assert code == 2 and words in error_line(err) and str(path) in err
        code, _, err = cli(capsys, "map", str(path), "--x", "push_acceleration", "--y",
                           "r", "--metric", "feasible")
        assert code == 2 and words in error_line(err)
    assert foreign.read_bytes() == before
    code, _, _ = cli(capsys, "sweep", str(spec), "--out", str(truncated), "--scheduler",
                     "serial", "--new")  # asked for: the broken file is replaced
    assert code == 0 and len(read_table(truncated)) == 2


def test_another_specs_table_is_refused_unless_force_or_new(capsys, tmp_path):
    out = tmp_path / "t.parquet"
    run_sweep(small(), out=out, scheduler="serial", progress=False)
    other = small(axes={"push_acceleration": [0.3]})
    with pytest.raises(ParameterError, match="holds 4 runs that are not runs of this spec"):
        run_sweep(other, out=out, scheduler="serial", progress=False)
    assert len(read_table(out)) == 4  # untouched
    # a spec extended by a value: the table's runs are all its runs, resume is fine
    wider = small(axes={"push_acceleration": [0.2, 0.6, 1.0]})
    assert run_sweep(wider, out=out, scheduler="serial", progress=False
                     ).attrs["sweep"]["ran"] == 2
    run_sweep(other, out=out, scheduler="serial", progress=False, force=True)
    assert len(read_table(out)) == 8 and len(read_info(out).specs) == 2
    code, _, err = cli(capsys, "map", str(out), "--x", "push_acceleration", "--y",
                       "controller", "--metric", "feasible", "--facet", "none")
    assert code == 2 and "holds the runs of 2 specs" in error_line(err)
    code, _, _ = cli(capsys, "map", str(out), "--x", "push_acceleration", "--y",
                     "controller", "--metric", "feasible", "--facet", "none", "--force")
    assert code == 0
    fresh = run_sweep(other, out=out, scheduler="serial", progress=False, new=True)
    assert len(read_table(out)) == 2 == len(fresh)
    assert len(read_info(out).specs) == 1


def test_rows_of_another_version_are_refused_unless_force(tmp_path):
    out = tmp_path / "t.parquet"
    run_sweep(small(), out=out, scheduler="serial", progress=False)
    store = ResultStore(out)
    old = store.frame()
    old["version"] = "0.0.1"
    store.add(old.to_dict("records"))
    store.flush()
    with pytest.raises(ParameterError, match="made by ismpc_edu 0.0.1"):
        run_sweep(small(), out=out, scheduler="serial", progress=False)
    run_sweep(small(), out=out, scheduler="serial", progress=False, force=True)
    assert read_info(out).package_version == package_version()


# --------------------------------------------------------------------------- size
def test_ten_million_runs_are_refused_before_expansion(capsys, tmp_path, monkeypatch):
    def no_expansion(self):
        raise AssertionError("the spec was expanded")

    monkeypatch.setattr(spec_module.SweepSpec, "_iter_runs", no_expansion)
    big = tmp_path / "big.toml"
    big.write_text('scenario = "push"\nduration = 1.0\n[axes]\n'
                   'push_acceleration = {start = 0.0, stop = 1.0, num = 100}\n'
                   'r = {start = 0.005, stop = 0.025, num = 100}\n'
                   'seed = {start = 0, stop = 999, step = 1}\n')
    t0 = time.perf_counter()
    code, _, err = cli(capsys, "sweep", str(big), "--out", str(tmp_path / "b.parquet"))
    assert code == 2 and "10000000 runs" in error_line(err) and str(MAX_RUNS) in err
    assert time.perf_counter() - t0 < 10
    spec = SweepSpec.from_toml(big)
    with pytest.raises(ParameterError, match="10000000 runs"):
        spec.runs()


def test_a_long_sweep_needs_yes(capsys, tmp_path):
    spec = tmp_path / "long.toml"  # 2000 DART runs of 10 s: hours
    spec.write_text('plant = "dart"\nscenario = "push"\nduration = 10.0\n[axes]\n'
                    'seed = {start = 0, stop = 1999, step = 1}\n')
    code, _, err = cli(capsys, "sweep", str(spec), "--out", str(tmp_path / "l.parquet"),
                       "--workers", "2")
    line = error_line(err)
    assert code == 2 and "2000 runs, about" in line and "pass --yes" in line


def test_workers_are_bounded_by_the_cores():
    n, note = bounded_workers(1024)
    assert n == WORKERS_PER_CORE * cores() and "--workers 1024" in note
    assert bounded_workers(1) == (1, None)
    assert bounded_workers(None) == (cores(), None)


def test_an_unreachable_scheduler_is_one_line_within_ten_seconds(capsys, tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC_B)
    t0 = time.perf_counter()
    code, _, err = cli(capsys, "sweep", str(spec), "--out", str(tmp_path / "t.parquet"),
                       "--scheduler", "tcp://127.0.0.1:1", "--json")
    assert time.perf_counter() - t0 < 10
    assert code == 2 and "no Dask scheduler answers at 'tcp://127.0.0.1:1'" in error_line(err)


# --------------------------------------------------------------------------- files
def test_a_planted_symlink_is_not_followed(tmp_path, monkeypatch):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "t.parquet"
    def names():  # every temporary file tries the planted name first
        yield "planted"
        yield from (f"fresh{i}" for i in itertools.count())

    monkeypatch.setattr(tempfile, "_get_candidate_names", names)
    (tmp_path / ".t.parquet.planted.tmp.parquet").symlink_to(victim)
    run_sweep(small(), out=out, scheduler="serial", progress=False, flush_every=0)
    assert victim.read_text() == "precious"
    assert len(read_table(out)) == 4
    # a symlink planted as the lock file is not followed either
    monkeypatch.undo()
    lock = tmp_path / ".u.parquet.lock"
    lock.symlink_to(victim)
    with pytest.raises(ParameterError, match="cannot create its lock file"):
        run_sweep(small(), out=tmp_path / "u.parquet", scheduler="serial", progress=False)
    assert victim.read_text() == "precious"
    # the destination itself a symlink: replaced by the table, its target untouched
    link = tmp_path / "v.parquet"
    link.symlink_to(victim)
    with pytest.raises(ParameterError):  # not a Parquet file: refused, nothing written
        run_sweep(small(), out=link, scheduler="serial", progress=False)
    assert victim.read_text() == "precious"


def test_a_full_disk_keeps_the_rows_and_leaves_no_temporary(tmp_path, monkeypatch, capsys):
    import pyarrow.parquet as pq

    out = tmp_path / "t.parquet"
    real = pq.write_table

    def full(table, where, *a, **k):
        target = os.readlink(f"/proc/self/fd/{where.fileno()}")
        if target.startswith(str(tmp_path)):
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(table, where, *a, **k)

    monkeypatch.setattr(pq, "write_table", full)
    table = run_sweep(small(), out=out, scheduler="serial", progress=False, flush_every=0)
    kept = Path(table.attrs["sweep"]["kept"])
    assert "No space left on device" in table.attrs["sweep"]["kept_message"]
    assert str(kept) in table.attrs["sweep"]["kept_message"]
    monkeypatch.undo()
    assert len(read_table(kept)) == 4 and not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no temporary, no lock
    assert "could not write" in capsys.readouterr().err  # said once during the sweep
    kept.unlink()
    kept.parent.rmdir()


def test_stale_temporaries_and_dask_folders_are_removed(tmp_path):
    out = tmp_path / "t.parquet"
    stale = tmp_path / ".t.parquet.abc123.tmp.parquet"
    stale.write_bytes(b"partial")
    run_sweep(small(), out=out, scheduler="serial", progress=False)
    assert not stale.exists()
    dead = tmp_path / "ismpc-edu-dask-999999999-x"
    (dead / "worker").mkdir(parents=True)
    alive = tmp_path / f"ismpc-edu-dask-{os.getpid()}-y"
    alive.mkdir()
    assert remove_stale_scratch(tmp_path) == [dead]
    assert not dead.exists() and alive.exists()


def test_embedded_cluster_uses_a_private_folder_removed_at_close():
    from ismpc_edu.sweep.cluster import local_cluster

    cluster = local_cluster(1)
    folder = cluster.scratch_folder
    try:
        assert folder.is_dir() and (folder.stat().st_mode & 0o777) == 0o700
        assert folder.name.startswith(f"ismpc-edu-dask-{os.getpid()}-")
    finally:
        cluster.close()
    assert not folder.exists()

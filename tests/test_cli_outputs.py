"""Output files of the CLI: checked before the work, replaced with a word, kept on failure.

A path that cannot be written (``--save``, ``--figure``, ``--html``, ``--out``) is an
error before any run (exit code 2 naming the path); an existing file is replaced and the
command says "replaced FILE"; a write that fails after the run puts the result in a
fallback file whose name is printed (exit code 1), so the run is not lost.
"""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path

import pytest

from ismpc_edu.cli.main import main
from ismpc_edu.sim import safe_files
from ismpc_edu.sim import simulate as simulate_module


@pytest.fixture
def read_only_dir(tmp_path):
    """A folder no file can be created in (as root, chmod does not stop writes: /sys)."""
    if os.geteuid() == 0:
        yield Path("/sys")
        return
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o555)
    yield d
    d.chmod(0o755)


@pytest.fixture
def no_run(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("the simulation ran before the output was checked")

    monkeypatch.setattr(simulate_module, "run_scenario", refuse)


@pytest.mark.parametrize("option, name", [("--save", "run.json"), ("--save", "run.npz"),
                                          ("--html", "page.html")])
def test_unwritable_simulate_output_fails_before_the_run(capsys, read_only_dir, no_run,
                                                         option, name):
    target = read_only_dir / name
    code = main(["simulate", "--duration", "0.5", option, str(target)])
    err = capsys.readouterr().err
    assert code == 2
    assert option in err and str(target) in err and "cannot be written" in err


def test_unwritable_map_figure_and_sweep_out_fail_before_the_work(capsys, read_only_dir,
                                                                  tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "push"\nduration = 1.0\n')
    code = main(["sweep", str(spec), "--out", str(read_only_dir / "t.parquet")])
    err = capsys.readouterr().err
    assert code == 2 and "--out" in err and "cannot be written" in err
    code = main(["map", str(tmp_path / "none.parquet"), "--x", "a", "--y", "b", "--metric",
                 "c", "--figure", str(read_only_dir / "f.png")])
    err = capsys.readouterr().err
    assert code == 2 and "--figure" in err and "cannot be written" in err


def test_an_existing_output_is_replaced_and_said(capsys, tmp_path):
    out = tmp_path / "run.json"
    assert main(["simulate", "--duration", "0.5", "--save", str(out)]) == 0
    first = capsys.readouterr().out
    assert "replaced" not in first
    out.write_text("old")
    os.chmod(out, 0o640)
    assert main(["simulate", "--duration", "0.5", "--save", str(out)]) == 0
    assert f"replaced {out}" in capsys.readouterr().out
    assert json.loads(out.read_text())["summary"]["plant"] == "lip"
    assert (out.stat().st_mode & 0o777) == 0o640  # the replaced file's mode is kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json"]  # no temporary


def test_a_write_failing_after_the_run_keeps_the_result(capsys, tmp_path, monkeypatch):
    out = tmp_path / "run.json"
    real = safe_files.atomic_path

    def disk_full(path):
        if Path(path) == out:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(path)

    monkeypatch.setattr(safe_files, "atomic_path", disk_full)
    code = main(["simulate", "--duration", "0.5", "--save", str(out), "--json"])
    captured = capsys.readouterr()
    assert code == 1
    assert json.loads(captured.out)["plant"] == "lip"  # the summary is still printed
    line = next(ln for ln in captured.err.splitlines() if "could not write" in ln)
    assert str(out) in line and "No space left on device" in line
    kept = Path(line.rsplit("kept in ", 1)[1].strip("'"))
    assert kept.name == "run.json" and kept.parent != tmp_path
    assert json.loads(kept.read_text())["summary"]["plant"] == "lip"
    assert not out.exists()
    kept.unlink()
    kept.parent.rmdir()


def test_atomic_writes_remove_their_temporary_on_failure(tmp_path):
    target = tmp_path / "x.csv"
    with pytest.raises(RuntimeError), safe_files.atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("writer failed")
    with pytest.raises(KeyboardInterrupt), safe_files.atomic_file(target) as fh:
        fh.write(b"half")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []

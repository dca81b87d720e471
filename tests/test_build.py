"""The sdist and the wheel build without a deprecation warning (issue 13), offline: the
installed setuptools and ``build`` run on a copy of the tracked files (no isolation)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tracked_files() -> list[str]:
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True)
    return [f for f in out.stdout.decode().split("\0") if f and (ROOT / f).is_file()]


def test_sdist_and_wheel_build_without_deprecation_warnings(tmp_path):
    src = tmp_path / "src"
    for f in _tracked_files():
        (src / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, src / f)
    proc = subprocess.run(
        [sys.executable, "-W", "always", "-m", "build", "--no-isolation", "--sdist", "--wheel",
         "--outdir", str(tmp_path / "dist"), str(src)],
        capture_output=True, text=True, cwd=src, timeout=300)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log[-3000:]
    bad = [line for line in log.splitlines()
           if "deprecat" in line.lower() or "SetuptoolsWarning" in line]
    assert not bad, "\n".join(bad)
    wheel = next((tmp_path / "dist").glob("ismpc_edu-*.whl"))
    sdist = next((tmp_path / "dist").glob("ismpc_edu-*.tar.gz"))
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        meta = z.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    assert "ismpc_edu/viz/meshcat_widget.js" in names  # package data
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    assert "License-Expression: BSD-3-Clause" in meta
    with tarfile.open(sdist) as t:
        assert any(n.endswith("/LICENSE") for n in t.getnames())

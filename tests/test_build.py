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


def _normalise(text: str) -> str:
    return " ".join(line.strip() for line in text.splitlines() if line.strip()
                    and not line.strip().startswith("#"))


def _solution_bodies() -> dict[str, str]:
    """The body of every solution function with at least two statements (one-line bodies
    such as ``return math.sqrt(g / z_c)`` are also the library's own code)."""
    import ast

    out = {}
    for path in (ROOT / "course" / "solutions").glob("*.py"):
        source = path.read_text()
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.FunctionDef):
                body = node.body[1:] if isinstance(node.body[0], ast.Expr) else node.body
                if len(body) >= 2:
                    text = "\n".join(ast.get_source_segment(source, b) for b in body)
                    out[f"{path.stem}.{node.name}"] = _normalise(text)
    return out


def test_wheel_holds_no_solution_and_only_core_dependencies(tmp_path):
    """Exercise solutions stay with the instructor (``course/solutions/``), and a plain
    ``pip install`` pulls the core's dependencies only."""
    src = tmp_path / "src"
    for f in _tracked_files():
        (src / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, src / f)
    proc = subprocess.run(
        [sys.executable, "-m", "build", "--no-isolation", "--wheel",
         "--outdir", str(tmp_path / "dist"), str(src)],
        capture_output=True, text=True, cwd=src, timeout=300)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    wheel = next((tmp_path / "dist").glob("ismpc_edu-*.whl"))
    bodies = _solution_bodies()
    assert len(bodies) > 5
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        meta = z.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
        texts = {n: _normalise(z.read(n).decode()) for n in names if n.endswith(".py")}
    leaked = [(n, name) for n, text in texts.items() for name, body in bodies.items()
              if body in text]
    assert not [n for n in names if "solutions" in n and not n.endswith("solutions_source.py")]
    assert not leaked, leaked[:5]
    plain = sorted(line.split(":", 1)[1].strip().split(">")[0].split("=")[0].split(";")[0]
                   for line in meta.splitlines()
                   if line.startswith("Requires-Dist:") and "extra ==" not in line)
    assert plain == ["daqp", "matplotlib", "numpy", "scipy", "tomli"]

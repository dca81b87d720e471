"""The course notebooks: executed top to bottom, committed clean, paired with jupytext.

Each notebook runs in a fresh kernel (nbclient) with ``ISMPC_EDU_TEST=1``, which shortens
the long runs (the notebooks' ``TEST_MODE``) but executes the same code; no cell may end
in an error. The committed ``.ipynb`` files must carry no outputs, and each must agree
with its ``py:percent`` source.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_DIR = ROOT / "notebooks"

COURSE = [
    "00_start_here",
    "01_lip_divergent_component",
    "02_nominal_ismpc",
    "03_disturbances_robust_stability",
    "04_zmp_restriction",
    "05_propositions_put_to_the_test",
    "06_paper_check",
    "07_nao_dart_push",
    "08_nao_dart_ramps",
    "09_exercises",
]
DASHBOARDS = ["lip", "nominal", "disturbance", "restriction", "sweep", "dart_push",
              "dart_ramps", "dart_live"]
ALL = [f"{n}.ipynb" for n in COURSE] + [f"dashboards/{n}.ipynb" for n in DASHBOARDS]

#: per-notebook timeout (s) in test mode; the whole set takes well under a minute here
TIMEOUT = 300


#: ``git status`` of the repository before the first notebook of this session ran
_STATUS: dict[str, str | None] = {}


def _git_status() -> str | None:
    """``git status --porcelain`` of the repository (None outside a git checkout)."""
    import subprocess

    try:
        res = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain",
                              "--untracked-files=all"], capture_output=True, text=True,
                             timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return res.stdout if res.returncode == 0 else None


@pytest.fixture(scope="module")
def status_before():
    """The repository's status before the notebooks of this module execute."""
    _STATUS.setdefault("before", _git_status())
    return _STATUS["before"]


def _read(path: Path):
    import nbformat

    return nbformat.read(path, as_version=4)


def test_every_notebook_is_listed():
    found = sorted(str(p.relative_to(NOTEBOOK_DIR)) for p in NOTEBOOK_DIR.rglob("*.ipynb")
                   if ".ipynb_checkpoints" not in p.parts)
    assert found == sorted(ALL), "update COURSE / DASHBOARDS in tests/test_notebooks.py"


@pytest.mark.parametrize("name", ALL)
def test_committed_without_outputs(name):
    nb = _read(NOTEBOOK_DIR / name)
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        assert not cell.get("outputs"), f"{name}: cell {i} has outputs (clear them)"
        assert cell.get("execution_count") is None, f"{name}: cell {i} has an execution count"


@pytest.mark.parametrize("name", ALL)
def test_paired_py_is_in_sync(name):
    import jupytext

    ipynb = NOTEBOOK_DIR / name
    py = ipynb.with_suffix(".py")
    assert py.is_file(), f"{name} has no py:percent pair"
    a = jupytext.read(ipynb)
    b = jupytext.read(py)
    cells_a = [(c.cell_type, c.source.strip()) for c in a.cells]
    cells_b = [(c.cell_type, c.source.strip()) for c in b.cells]
    assert cells_a == cells_b, f"{name} and its .py differ: run `jupytext --sync {py.name}`"
    assert "py:percent" in a.metadata.get("jupytext", {}).get("formats", "")


@pytest.mark.parametrize("name", ALL)
def test_each_notebook_has_test_mode_switch(name):
    nb = _read(NOTEBOOK_DIR / name)
    src = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert 'TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"' in src


@pytest.mark.parametrize("name", [f"{n}.ipynb" for n in COURSE])
def test_course_notebook_has_an_exercise_with_a_check(name):
    nb = _read(NOTEBOOK_DIR / name)
    src = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "from ismpc_edu.course.exercises import" in src
    assert "check_" in src
    assert "solutions" not in src, "solutions must stay out of the student notebook"


@pytest.mark.notebooks
@pytest.mark.parametrize("name", ALL)
def test_notebook_executes(name, tmp_path, status_before):
    import nbformat
    from nbclient import NotebookClient

    nb = _read(NOTEBOOK_DIR / name)
    env_before = os.environ.get("ISMPC_EDU_TEST")
    os.environ["ISMPC_EDU_TEST"] = "1"  # inherited by the kernel
    try:
        client = NotebookClient(nb, timeout=TIMEOUT, kernel_name="python3",
                                resources={"metadata": {"path": str(tmp_path)}})
        t0 = time.perf_counter()
        client.execute()
        elapsed = time.perf_counter() - t0
    finally:
        if env_before is None:
            os.environ.pop("ISMPC_EDU_TEST", None)
        else:
            os.environ["ISMPC_EDU_TEST"] = env_before
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors, f"{name}: {errors[0].ename}: {errors[0].evalue}"
    tracebacks = [o for c in nb.cells for o in c.get("outputs", [])
                  if o.output_type == "stream" and o.name == "stderr"
                  and "Traceback" in o.text]
    assert not tracebacks, f"{name}: a traceback was printed: {tracebacks[0].text[:500]}"
    # the dashboards are shown as widgets
    shown = [o for c in nb.cells for o in c.get("outputs", [])
             if o.output_type in ("execute_result", "display_data")
             and "application/vnd.jupyter.widget-view+json" in o.get("data", {})]
    assert shown, f"{name}: no widget was displayed"
    nbformat.validate(nb)
    print(f"{name}: {elapsed:.1f} s")


def test_executing_the_notebooks_leaves_git_status_as_it_was():
    """After the notebooks above executed (in this session), no file of the repository
    changed and none appeared: caches, figures and tables went elsewhere."""
    if _STATUS.get("before") is None:
        pytest.skip("no notebook executed in this session (or no git checkout)")
    assert _git_status() == _STATUS["before"]

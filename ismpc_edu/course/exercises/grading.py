"""Instructor workflow on nbgrader: build the assignment, release it, grade submissions.

nbgrader (Jupyter's own grading tool, the one JupyterHub courses use) works on a *course
directory*::

    course/
      nbgrader_config.py
      source/robust_ismpc/robust_ismpc.ipynb      instructor version (solutions, tests)
      release/robust_ismpc/robust_ismpc.ipynb     student version (made by nbgrader)
      submitted/<student>/robust_ismpc/robust_ismpc.ipynb
      autograded/<student>/robust_ismpc/...        executed and scored by nbgrader
      gradebook.db                                 scores (sqlite)

The source notebook is *built* from the exercise definitions
(:data:`ismpc_edu.course.exercises.multistep.EXERCISES`) and the tested solutions
(``course/solutions/multistep.py``, outside the package), so the assignment, the notebook checks
and CI share one source. Each step is a solution cell (nbgrader replaces the part between
``### BEGIN SOLUTION`` and ``### END SOLUTION`` by ``raise NotImplementedError()``) and a
locked, graded test cell that calls the step's checker; a step scores its points when its
checker says right.

Command line::

    ismpc-edu course generate --dir course            # source + student version
    ismpc-edu course grade --dir course --student alice --submission alice.ipynb --json
"""

from __future__ import annotations

import contextlib
import functools
import inspect
import shutil
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.course.exercises.multistep import EXERCISES
from ismpc_edu.course.exercises.notebook import UNITS, exercise_markdown, step_markdown

ASSIGNMENT = "robust_ismpc"
COURSE_ID = "ismpc_edu"

_CONFIG = f'''"""nbgrader configuration of the ismpc_edu course (written by ismpc-edu course)."""
c = get_config()  # noqa: F821 - provided by nbgrader
c.CourseDirectory.course_id = "{COURSE_ID}"
c.CourseDirectory.root = __file__.rsplit("/", 1)[0]
c.ClearSolutions.code_stub = {{"python": "# YOUR CODE HERE\\nraise NotImplementedError()"}}
# a closed-loop check (exercise 2, step 3) takes a few seconds
c.ExecutePreprocessor.timeout = 120
'''


def _meta(grade_id: str, *, solution: bool = False, grade: bool = False, locked: bool = False,
          points: float = 0.0) -> dict[str, Any]:
    meta: dict[str, Any] = {"grade": grade, "grade_id": grade_id, "locked": locked,
                            "schema_version": 3, "solution": solution, "task": False}
    if grade:
        meta["points"] = float(points)
    return {"nbgrader": meta}


def solution_source(exercise_key: str, step_key: str) -> str:
    """The solution function of a step, as written in ``course/solutions/multistep.py``, with its
    docstring and comments left out (they state the answer, and nbgrader only clears the
    part between the solution markers): the task above the cell says what to write."""
    from ismpc_edu.course.exercises.solutions_source import load_solutions

    solutions = load_solutions("multistep").SOLUTIONS
    return strip_answer_text(inspect.getsource(solutions[exercise_key][step_key]))


def strip_answer_text(source: str) -> str:
    """``source`` (one function) without its docstring and without comment lines other
    than nbgrader's ``### BEGIN/END SOLUTION`` markers.

    Parameters
    ----------
    source : str
        The source of a single ``def``.

    Returns
    -------
    str
        The function's source, stripped.
    """
    import ast

    tree = ast.parse(source.strip() + "\n")
    lines = source.strip().splitlines()
    fn = tree.body[0]
    drop: set[int] = set()
    if (isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)) and fn.body
            and isinstance(fn.body[0], ast.Expr) and isinstance(fn.body[0].value, ast.Constant)
            and isinstance(fn.body[0].value.value, str)):
        doc = fn.body[0]
        drop.update(range(doc.lineno - 1, (doc.end_lineno or doc.lineno)))
    kept = []
    for i, line in enumerate(lines):
        text = line.strip()
        if i in drop:
            continue
        if text.startswith("#") and text not in ("### BEGIN SOLUTION", "### END SOLUTION"):
            continue
        if "  # " in line and not text.startswith("#"):
            line = line[:line.index("  # ")].rstrip()
        kept.append(line)
    return "\n".join(kept)


def build_source_notebook():
    """The instructor's nbgrader notebook (an ``nbformat`` v4 notebook)."""
    import nbformat.v4 as nbf

    total = sum(e.points for e in EXERCISES.values())
    cells = [
        nbf.new_markdown_cell(
            "# Robust IS-MPC, built by hand: three multi-step exercises\n\n"
            "Smaldone et al., *ZMP Constraint Restriction for Robust Gait Generation in "
            "Humanoids*. Write each function in its cell, run the cell below it: the check "
            "says right or wrong and why, and shows the points. Hints open on a click. "
            f"Total: **{total:g} points**. {UNITS}",
            metadata=_meta("intro", locked=True)),
        nbf.new_code_cell(
            "import math\n\nimport numpy as np\nfrom IPython.display import display\n\n"
            "from ismpc_edu.course.exercises.multistep import check_step, hints",
            metadata=_meta("imports", locked=True)),
    ]
    for ex in EXERCISES.values():
        cells.append(nbf.new_markdown_cell(
            exercise_markdown(ex), metadata=_meta(f"{ex.key}_intro", locked=True)))
        for i, st in enumerate(ex.steps, 1):
            cells.append(nbf.new_markdown_cell(
                step_markdown(i, st), metadata=_meta(f"{ex.key}_{st.key}_prompt", locked=True)))
            cells.append(nbf.new_code_cell(solution_source(ex.key, st.key),
                                           metadata=_meta(f"{ex.key}_{st.key}_answer",
                                                          solution=True)))
            cells.append(nbf.new_code_cell(
                f'_result = check_step("{ex.key}", "{st.key}", {st.key})\n'
                "display(_result)\nassert _result.ok, _result.message",
                metadata=_meta(f"{ex.key}_{st.key}", grade=True, locked=True,
                               points=st.points)))
    nb = nbf.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"display_name": "Python 3 (ipykernel)", "language": "python",
                                 "name": "python3"}
    return nb


def _api(root: Path):
    """nbgrader's Python API on ``root``. nbgrader creates its gradebook by running the
    ``alembic`` command, which lives beside this interpreter: make sure it is on PATH
    (a kernel or a test started without the venv activated)."""
    import os
    import sys

    bindir = str(Path(sys.executable).parent)
    if bindir not in os.environ.get("PATH", "").split(os.pathsep):
        os.environ["PATH"] = bindir + os.pathsep + os.environ.get("PATH", "")
    from nbgrader.apps import NbGraderAPI
    from traitlets.config import Config

    cfg = Config()
    cfg.CourseDirectory.root = str(root)
    cfg.CourseDirectory.course_id = COURSE_ID
    cfg.ClearSolutions.code_stub = {"python": "# YOUR CODE HERE\nraise NotImplementedError()"}
    cfg.ExecutePreprocessor.timeout = 120
    # local kernels over Unix sockets: over TCP ipykernel warns, for every graded
    # notebook, that it "is running over TCP without encryption". The sockets' path is
    # absolute (nbgrader starts each kernel in its notebook's folder)
    cfg.KernelManager.transport = "ipc"
    cfg.KernelManager.ip = str(_kernel_dir() / "kernel")
    return NbGraderAPI(config=cfg)


@functools.lru_cache(maxsize=1)
def _kernel_dir() -> Path:
    """One folder per process for the kernels' Unix sockets (removed with their kernels
    but for the empty folder)."""
    import tempfile

    return Path(tempfile.mkdtemp(prefix="ismpc-kernels-"))


def _raise_on_failure(result: dict[str, Any], what: str) -> None:
    if not result.get("success"):
        raise RuntimeError(f"nbgrader {what} failed:\n{result.get('error') or ''}\n"
                           f"{result.get('log') or ''}")


def generate(root: str | Path) -> Path:
    """Write the course directory (config + source notebook) and let nbgrader make the
    student version; returns the student notebook's path."""
    import nbformat

    root = Path(root).resolve()
    src = root / "source" / ASSIGNMENT
    src.mkdir(parents=True, exist_ok=True)
    (root / "nbgrader_config.py").write_text(_CONFIG)
    nbformat.write(build_source_notebook(), src / f"{ASSIGNMENT}.ipynb")
    _raise_on_failure(_api(root).generate_assignment(ASSIGNMENT), "generate_assignment")
    return root / "release" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"


@dataclass
class GradeReport:
    """Scores of one autograded submission.

    Attributes
    ----------
    student : str
    score, max_score : float
        Points earned and available.
    steps : dict
        ``{grade_id: (score, max_score)}`` per graded step.
    """

    student: str
    score: float
    max_score: float
    steps: dict[str, tuple[float, float]] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {"student": self.student, "score": self.score, "max_score": self.max_score,
                "steps": {k: {"score": s, "max_score": m} for k, (s, m) in self.steps.items()}}


@contextlib.contextmanager
def _nbgrader_session_warnings_off() -> Iterator[None]:
    """nbgrader's gradebook (``nbgrader/api.py``) adds submissions to relationships before
    their objects are in its SQLAlchemy session, and SQLAlchemy warns ("Object of type
    <SubmittedAssignment> not in session ...", an ``SAWarning``) on a first grade. The
    rows are written all the same (the scores read back are checked by the tests): the
    warning is nbgrader's, hidden here so that ``course grade`` prints only its result."""
    import warnings

    from sqlalchemy.exc import SAWarning

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Object of type", category=SAWarning)
        yield


def grade(root: str | Path, student: str, submission: str | Path) -> GradeReport:
    """Autograde ``submission`` (a filled-in student notebook) for ``student`` with
    nbgrader and read the scores back from its gradebook."""
    from nbgrader.api import Gradebook

    root = Path(root).resolve()
    if not (root / "release" / ASSIGNMENT).is_dir():
        raise ParameterError(f"{root} has no released assignment: run `ismpc-edu course "
                             "generate` first")
    if not student.isidentifier():
        raise ParameterError(f"student must be a plain identifier (letters, digits, _), "
                             f"got {student!r}")
    dest = root / "submitted" / student / ASSIGNMENT
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(submission, dest / f"{ASSIGNMENT}.ipynb")
    with _nbgrader_session_warnings_off():
        _raise_on_failure(_api(root).autograde(ASSIGNMENT, student), "autograde")
    with _nbgrader_session_warnings_off(), Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        sub = gb.find_submission(ASSIGNMENT, student)
        steps = {}
        for nb in sub.notebooks:
            for g in nb.grades:
                steps[g.name] = (float(g.score), float(g.max_score))
        return GradeReport(student, float(sub.score), float(sub.max_score), steps)

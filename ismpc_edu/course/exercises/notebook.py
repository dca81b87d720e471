"""Notebook 09 (the multi-step exercises for a student), built from their definitions.

The exercises live in :data:`ismpc_edu.course.exercises.multistep.EXERCISES`; the nbgrader
assignment (:mod:`ismpc_edu.course.exercises.grading`) and ``notebooks/09_exercises`` are both
written from them with the same texts (:func:`exercise_markdown`, :func:`step_markdown`),
so the notebook cannot drift from the checks (``tests/test_multistep_exercises.py``
compares the committed notebook with :func:`student_notebook`). After changing an
exercise::

    .venv/bin/python -m ismpc_edu.course.exercises.notebook notebooks/09_exercises.py

writes the ``py:percent`` source and its ``.ipynb`` pair (without outputs).
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path
from typing import Any

from ismpc_edu.course.exercises.multistep import EXERCISES, Exercise, Step, hints_html

UNITS = ("Units: positions in m, times in s, velocities in m/s, accelerations (w, Δmax) in "
         "m/s². Numbers are compared with the package to the relative tolerance each check "
         "states.")

TITLE = "09 · Build it yourself: three multi-step exercises"

SETUP = """\
import math
import os

import numpy as np

from ismpc_edu.course.exercises import Scoreboard

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"  # the checks are short: CI runs them all

board = Scoreboard()  # your points, updated by every check below
board"""


def _wrapped(markdown: str, width: int = 88) -> str:
    """Prose paragraphs of ``markdown`` wrapped for a readable py:percent diff (headings
    and HTML lines kept whole; Markdown and the TeX spans read the same)."""
    paras = []
    for para in markdown.split("\n\n"):
        if para.startswith(("#", "<", "|")):
            paras.append(para)
        else:
            paras.append(textwrap.fill(para, width, break_long_words=False,
                                       break_on_hyphens=False))
    return "\n\n".join(paras)


def total_points() -> float:
    return float(sum(e.points for e in EXERCISES.values()))


def exercise_markdown(ex: Exercise) -> str:
    """The heading and introduction of an exercise."""
    return f"## {ex.title} ({ex.equations}) — {ex.points:g} points\n\n{ex.intro}"


def step_markdown(index: int, st: Step) -> str:
    """A step's heading, task (what to write, with units) and its hints (click to open)."""
    plural = "s" if st.points != 1 else ""
    return (f"### Step {index}: {st.title} ({st.points:g} point{plural})\n\n{st.prompt}\n\n"
            + hints_html(st.hints))


def student_answer(st: Step) -> str:
    """The cell a student fills in: the signature and a stub."""
    return f"{st.signature}\n    # YOUR CODE HERE\n    raise NotImplementedError"


def check_call(exercise_key: str, st: Step) -> str:
    """The cell that checks a step and adds its points to the scoreboard."""
    return f'board.check_step("{exercise_key}", "{st.key}", {st.key})'


def student_notebook() -> Any:
    """Notebook 09 as an ``nbformat`` v4 notebook (no outputs)."""
    import nbformat.v4 as nbf

    cells = [
        nbf.new_markdown_cell(
            f"# {TITLE}\n\n*Robust IS-MPC course — Smaldone, Scianca, Modugno, Lanari, "
            "Oriolo, \"ZMP Constraint Restriction for Robust Gait Generation in "
            "Humanoids\".*\n\n"
            "Three exercises build pieces of the method in steps, each step checked "
            "against the package: the restricted ZMP constraint, a slope r chosen for a "
            "disturbance and verified in closed loop against the adversary, and the robust "
            "stability constraint inside the package's QP. Write each function in place of "
            "`raise NotImplementedError` and run the cell below it: the check says right "
            "or wrong and *why*, with the points. Hints open on a click, one at a time. "
            f"Total: **{total_points():g} points**. {UNITS}\n\n"
            "The scoreboard keeps your points as you go. Later steps may call your "
            "earlier functions. Instructors: the same exercises, checks and points are the "
            "nbgrader assignment `robust_ismpc` (`./dev course generate`, "
            "`course/README.md`)."),
        nbf.new_code_cell(SETUP),
    ]
    for ex in EXERCISES.values():
        cells.append(nbf.new_markdown_cell(exercise_markdown(ex)))
        for i, st in enumerate(ex.steps, 1):
            cells.append(nbf.new_markdown_cell(step_markdown(i, st)))
            cells.append(nbf.new_code_cell(student_answer(st)))
            cells.append(nbf.new_code_cell(check_call(ex.key, st)))
    cells += [
        nbf.new_markdown_cell(
            "## Your score\n\nThe same table as at the top. **Take-away.** Exercise 1 "
            "shows why the paper's r = 0.071 m/s empties the box within T_c = 1 s; "
            "exercise 2 that the printed bound (22) can be too small for the QP as posed "
            "(notebook 05); exercise 3 that the robust controller is the nominal QP with "
            "x_u moved by w_m/η²."),
        nbf.new_code_cell("print(board.summary())\nboard"),
    ]
    nb = nbf.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"display_name": "Python 3 (ipykernel)", "language": "python",
                                 "name": "python3"}
    nb.metadata["jupytext"] = {"formats": "ipynb,py:percent"}
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = _wrapped(cell.source)
    return nb


def write_notebook(py_path: str | Path) -> tuple[Path, Path]:
    """Write :func:`student_notebook` as ``py_path`` (py:percent) and its ``.ipynb``."""
    import jupytext
    import nbformat
    from jupytext.config import load_jupytext_config

    py = Path(py_path)
    nb = student_notebook()
    jupytext.write(nb, py, fmt="py:percent", config=load_jupytext_config(str(py.parent)))
    ipynb = py.with_suffix(".ipynb")
    nbformat.write(jupytext.read(py), ipynb)
    return py, ipynb


if __name__ == "__main__":  # pragma: no cover
    for p in write_notebook(sys.argv[1] if len(sys.argv) > 1 else "notebooks/09_exercises.py"):
        print(p)

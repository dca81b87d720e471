"""Where the instructor's solutions live: the repository's ``course/solutions/``, outside the
installed package, so that a student's kernel cannot import them.

``course/solutions/single_step.py`` holds the notebook exercises' solutions,
``course/solutions/multistep.py`` those of the graded assignment (the instructor notebook
is built from them by :mod:`ismpc_edu.course.exercises.grading`).
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path
from types import ModuleType

from ismpc_edu.core.exceptions import ParameterError

#: The repository's solutions folder (an editable install or a clone); ``ISMPC_EDU_SOLUTIONS``
#: points elsewhere (an instructor's private copy).
SOLUTIONS_DIR = Path(__file__).resolve().parents[3] / "course" / "solutions"
SOLUTION_MODULES = ("single_step", "multistep")


def solutions_dir() -> Path:
    """The folder holding the solution modules (``$ISMPC_EDU_SOLUTIONS`` or the clone's)."""
    return Path(os.environ.get("ISMPC_EDU_SOLUTIONS", SOLUTIONS_DIR))


def load_solutions(name: str) -> ModuleType:
    """Import the solution module ``name`` (one of :data:`SOLUTION_MODULES`) from
    :func:`solutions_dir`.

    Raises
    ------
    ParameterError
        If ``name`` is not a solution module, or the folder is not there (an installed
        wheel has no solutions: they are for the instructor, in the repository).
    """
    if name not in SOLUTION_MODULES:
        raise ParameterError(f"name must be one of {SOLUTION_MODULES}, got {name!r}")
    path = solutions_dir() / f"{name}.py"
    if not path.is_file():
        raise ParameterError(
            f"the exercise solutions are not installed with the package (instructor only): "
            f"{path} does not exist; clone the repository (course/solutions/) or set "
            "ISMPC_EDU_SOLUTIONS to the folder holding them")
    spec = importlib.util.spec_from_file_location(f"ismpc_edu_solutions_{name}", path)
    module = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(module)
    return module

"""QP backends behind one interface (:class:`~ismpc_edu.core.solvers.base.QPBackend`).

``daqp`` (default, fast dual active-set) and ``cvxpy`` (reference: the paper's
formulation in cvxpy, solved by Clarabel).
"""

from __future__ import annotations

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.solvers.base import QPBackend, QPProblem, QPSolution, constraint_violation

BACKENDS = ("daqp", "cvxpy")


def make_backend(name: str, n: int, a: np.ndarray, G: np.ndarray) -> QPBackend:
    """Create the backend called ``name`` (one of :data:`BACKENDS`)."""
    if name == "daqp":
        from ismpc_edu.core.solvers.daqp_backend import DaqpBackend

        return DaqpBackend(n, a, G)
    if name == "cvxpy":
        from ismpc_edu.core.solvers.cvxpy_backend import CvxpyBackend

        return CvxpyBackend(n, a, G)
    raise ParameterError(f"solver must be one of {BACKENDS}, got {name!r}")


__all__ = ["BACKENDS", "QPBackend", "QPProblem", "QPSolution", "constraint_violation",
           "make_backend"]

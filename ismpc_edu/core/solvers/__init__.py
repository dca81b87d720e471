"""QP backends behind one interface (:class:`~ismpc_edu.core.solvers.base.QPBackend`).

``daqp``, the default (a fast dual active-set solver); ``cvxpy``, the paper's formulation
in cvxpy solved by Clarabel, a cross-check that :mod:`ismpc_edu.sim.reference_qp` adds
(``import ismpc_edu`` loads it; it needs the ``[reference]`` extra only when built).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.solvers.base import QPBackend, QPProblem, QPSolution
from ismpc_edu.core.solvers.daqp_backend import DaqpBackend

#: Backend name -> class (or factory) ``(n, a, G) -> QPBackend``.
BACKENDS: dict[str, Callable[[int, np.ndarray, np.ndarray], QPBackend]] = {
    "daqp": DaqpBackend}


def make_backend(name: str, n: int, a: np.ndarray, G: np.ndarray) -> QPBackend:
    """Create the backend called ``name`` (a key of :data:`BACKENDS`)."""
    if name not in BACKENDS:
        raise ParameterError(f"solver must be one of {tuple(BACKENDS)}, got {name!r}")
    return BACKENDS[name](n, a, G)


__all__ = ["BACKENDS", "QPBackend", "QPProblem", "QPSolution", "make_backend"]

"""Problem and solution types shared by the QP backends.

The IS-MPC QP on one axis is::

    minimise    ||u||^2
    subject to  a^T u = b                    (stability constraint, Eq. (7)/(15))
                l <= G u <= h                (ZMP constraint, Eq. (5)/(18))

with ``u`` the C ZMP velocities, ``G = delta * tril(ones)`` and ``l, h`` the bounds minus
the current ZMP.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class QPProblem:
    """One IS-MPC QP (one axis). See the module docstring for the form."""

    a: np.ndarray
    b: float
    G: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


@dataclass
class QPSolution:
    """Result of a backend: the minimiser ``x`` (None unless ``ok``, the backend reported
    an optimal solution) and the backend's own ``status``."""

    x: np.ndarray | None
    ok: bool
    status: str


class QPBackend:
    """Interface: ``solve(problem) -> QPSolution``. Subclasses keep state between calls."""

    name = "base"

    def __init__(self, n: int, a: np.ndarray, G: np.ndarray) -> None:
        self.n = n
        self.a = a
        self.G = G

    def solve(self, problem: QPProblem) -> QPSolution:  # pragma: no cover - abstract
        raise NotImplementedError

    def solve_soft(self, problem: QPProblem, weight: float) -> QPSolution:  # pragma: no cover
        """Minimise ``||u||^2 + weight (a^T u - b)^2`` under the inequalities only (used by
        the controller's last-resort fallback)."""
        raise NotImplementedError

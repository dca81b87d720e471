"""cvxpy reference QP backend, solved by Clarabel: a cross-check of the DAQP default.

The problem is written as in the paper (Sect. II-B), once, with cvxpy ``Parameter``s for
the data that change at each t_k, so each solve only re-binds values:

* cost ``||Xdot_z||^2``;
* stability constraint (7)/(15): ``sum_i e^{-i eta delta} xdot_z^{k+i} == rhs``;
* ZMP constraint (5)/(18): ``lower <= x_z^k + delta * cumsum(Xdot_z) <= upper``.

Clarabel is an interior-point solver for conic programs (P. Goulart, Y. Chen,
"Clarabel: An interior-point solver for conic programs with quadratic objectives", 2024).
"""

from __future__ import annotations

import numpy as np

from ismpc_edu.core.exceptions import ParameterError, require
from ismpc_edu.core.solvers import BACKENDS, QPBackend, QPProblem, QPSolution


class CvxpyBackend(QPBackend):
    """Readable reference: the paper's formulation in cvxpy, solved by Clarabel."""

    name = "cvxpy"

    def __init__(self, n: int, a: np.ndarray, G: np.ndarray, delta: float | None = None) -> None:
        # imported when built, so that the package imports without the [reference] extra
        cp = require("cvxpy", "reference", "the cvxpy reference QP backend")
        require("clarabel", "reference", "the cvxpy reference QP backend")
        self._cp = cp
        super().__init__(n, a, G)
        self.delta = float(G[0, 0]) if delta is None else delta
        self.u = cp.Variable(n, name="zmp_velocity")
        self.rhs = cp.Parameter(name="stability_rhs")
        self.lo = cp.Parameter(n, name="zmp_lower_minus_current")
        self.hi = cp.Parameter(n, name="zmp_upper_minus_current")
        displacement = self.delta * cp.cumsum(self.u)
        self.problem = cp.Problem(
            cp.Minimize(cp.sum_squares(self.u)),
            [a @ self.u == self.rhs, displacement >= self.lo, displacement <= self.hi],
        )

        self.soft_weight = 1e6  # fixed (a Parameter here would make the problem non-DPP)
        self.soft_problem = cp.Problem(
            cp.Minimize(cp.sum_squares(self.u)
                        + self.soft_weight * cp.square(a @ self.u - self.rhs)),
            [displacement >= self.lo, displacement <= self.hi],
        )

    def solve(self, problem: QPProblem) -> QPSolution:
        self.rhs.value = float(problem.b)
        self.lo.value = np.asarray(problem.lower, dtype=float)
        self.hi.value = np.asarray(problem.upper, dtype=float)
        return self._run(self.problem)

    def solve_soft(self, problem: QPProblem, weight: float) -> QPSolution:
        """Minimise ``||u||^2 + weight (a^T u - b)^2`` under the inequalities only."""
        self.rhs.value = float(problem.b)
        self.lo.value = np.asarray(problem.lower, dtype=float)
        self.hi.value = np.asarray(problem.upper, dtype=float)
        if weight != self.soft_weight:
            raise ParameterError(f"weight must be {self.soft_weight:g} for the cvxpy backend "
                                 f"(fixed when the problem is built), got {weight!r}")
        return self._run(self.soft_problem)

    def _run(self, prob) -> QPSolution:
        cp = self._cp
        try:
            prob.solve(solver=cp.CLARABEL, warm_start=True,
                               tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10)
        except cp.error.SolverError as exc:
            return QPSolution(x=None, ok=False, status=f"solver error: {exc}")
        status = str(prob.status)
        ok = status == cp.OPTIMAL and self.u.value is not None
        return QPSolution(x=np.array(self.u.value) if ok else None, ok=ok, status=status)


BACKENDS["cvxpy"] = CvxpyBackend

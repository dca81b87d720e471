"""DAQP backend (the fast default).

DAQP is a dual active-set solver for small dense QPs (D. Arnström, A. Bemporad,
D. Axehill, "A dual active-set solver for embedded quadratic programming using recursive
LDL^T updates", IEEE TAC 2022). The equality constraint is passed as an immutable active
row (sense 5). Its primal feasibility tolerance is 1e-6 by default; we tighten it to 1e-9
so that solutions agree with the interior-point reference to ~1e-8.
"""

from __future__ import annotations

import daqp
import numpy as np

from ismpc_edu.core.solvers.base import QPBackend, QPProblem, QPSolution

_STATUS = {
    1: "optimal", 2: "soft optimal", -1: "infeasible", -2: "cycling", -3: "unbounded",
    -4: "iteration limit", -5: "nonconvex", -6: "initial working set overdetermined",
}


class DaqpBackend(QPBackend):
    """Solve the IS-MPC QP with a persistent ``daqp.Model``: the matrices are set up once,
    each solve only updates the bounds (no allocation)."""

    name = "daqp"

    def __init__(self, n: int, a: np.ndarray, G: np.ndarray, primal_tol: float = 1e-9) -> None:
        super().__init__(n, a, G)
        self._H = np.eye(n)
        self._f = np.zeros(n)
        self._A = np.ascontiguousarray(np.vstack([a[None, :], G]))
        self._bu = np.zeros(n + 1)
        self._bl = np.zeros(n + 1)
        self._bl[1:] = -1.0
        self._bu[1:] = 1.0
        self._sense = np.zeros(n + 1, dtype=np.int32)
        self._sense[0] = 5  # equality: active and immutable
        self._tol = primal_tol
        self._G = np.ascontiguousarray(G)
        self._model = daqp.Model()
        self._model.setup(self._H, self._f, self._A, self._bu, self._bl, self._sense)
        self._model.settings = {"primal_tol": primal_tol}

    def solve(self, problem: QPProblem) -> QPSolution:
        bu, bl = self._bu, self._bl
        bu[0] = bl[0] = problem.b
        bu[1:] = problem.upper
        bl[1:] = problem.lower
        x, flag = self.solve_rows(bl, bu)
        ok = flag in (1, 2)
        return QPSolution(x=x if ok else None, ok=ok, status=_STATUS.get(int(flag), str(flag)))

    def solve_rows(self, lower: np.ndarray, upper: np.ndarray):
        """Fast path: ``lower``/``upper`` are ``[b, bounds_1..n]`` (contiguous), as the
        model's rows ``[a; G]`` expect. Returns ``(x, exitflag)``; ``x`` (a new array
        from each solve) is meaningful only if the flag is 1 or 2."""
        self._model.update(bupper=upper, blower=lower)
        x, _fval, flag, _info = self._model.solve()
        return x, flag

    def solve_soft(self, problem: QPProblem, weight: float) -> QPSolution:
        """Minimise ``||u||^2 + weight (a^T u - b)^2`` under the inequalities only."""
        a = problem.a
        H = np.eye(self.n) + weight * np.outer(a, a)
        f = -weight * problem.b * a
        x, _fval, flag, _info = daqp.solve(
            H, f, self._G, np.asarray(problem.upper, dtype=float),
            np.asarray(problem.lower, dtype=float), np.zeros(self.n, dtype=np.int32),
            primal_tol=self._tol,
        )
        ok = flag in (1, 2)
        return QPSolution(x=np.asarray(x) if ok else None, ok=ok,
                          status=_STATUS.get(int(flag), str(flag)))

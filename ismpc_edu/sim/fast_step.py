"""The latency-tuned path of :meth:`ISMPC.step <ismpc_edu.core.ismpc.ISMPC.step>`, for
closed loops where every microsecond shows (the LIP loop behind a slider).

The same arithmetic in the same order as the readable step, so the numbers are equal to
the last bit (``tests/test_controller.py`` asserts a maximum absolute difference of 0.0
along pushed and walking runs); what differs is how it is done: per-axis scalars as
Python floats read from one packed row (:meth:`HorizonData.axis_scalars
<ismpc_edu.core.qp.HorizonData.axis_scalars>`), the bounds written in place into reused
solver buffers, both axes checked in one matrix product, nothing packed into arrays that
the loop does not read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.ismpc import (
    AXES,
    FEAS_TOL_XU,
    ISMPC,
    InfeasibilityEvent,
    _join,
)
from ismpc_edu.core.qp import AxisHorizon, HorizonData


@dataclass(slots=True)
class FastTick:
    """What :meth:`FastStep.step_lists` returns: the solution (2, C), one row per axis,
    and per-axis values as lists of two."""

    solution: np.ndarray
    feasible: list[bool]
    x_u: list[float]
    x_u_lower: list[float]
    x_u_upper: list[float]
    relaxation: list[float]
    tick_bound: list[bool]
    horizon: HorizonData
    events: list[InfeasibilityEvent]


class FastStep:
    """:meth:`ISMPC.step` for a closed loop that has already checked its state: takes the
    state and mid-range as Python floats (per axis ``[x, y]``) and reuses its buffers.

    It drives the controller's own persistent solvers and records into its ``events``,
    ``qp_log`` and ``solver_log`` exactly as :meth:`ISMPC.step` does.
    """

    def __init__(self, controller: ISMPC) -> None:
        self.ctrl = controller
        C = controller.mats.C
        # per-axis solver bounds [b, lower_1..C] / [b, upper_1..C], reused every step
        self._bounds_lower = np.zeros((2, C + 1))
        self._bounds_upper = np.zeros((2, C + 1))
        self._bounds_lower_zmp = self._bounds_lower[:, 1:]  # views of the ZMP rows
        self._bounds_upper_zmp = self._bounds_upper[:, 1:]
        self._z0_column = np.zeros((2, 1))
        # r = [a; G] x and the two violations of _check, reused every step
        self._check_buffers = tuple(np.empty((2, C + 1)) for _ in range(3))

    def step_lists(self, t: float, xc: list[float], vc: list[float], zz: list[float],
                   w_m: list[float]) -> FastTick:
        """One step; ``w_m`` is used only if the controller uses the mid-range."""
        ctrl = self.ctrl
        mats = ctrl.mats
        eta, gain, inv_delta = mats.eta, mats.gain, 1.0 / mats.delta
        if ctrl.use_midrange:
            w0, w1 = w_m
            shifts = (w0 / eta**2, w1 / eta**2)
        else:
            shifts = (0.0, 0.0)
        hz = ctrl.builder.at(t)
        scalars = hz.axis_scalars()  # per axis, in the order of AxisHorizon's fields
        tol = FEAS_TOL_XU * gain
        x_u = [0.0, 0.0]
        xu_lo = [0.0, 0.0]
        xu_hi = [0.0, 0.0]
        rhs = [0.0, 0.0]
        b_ranges = [(0.0, 0.0), (0.0, 0.0)]
        posed = [False, False]
        for j in (0, 1):
            tail, wlo, whi = scalars[j][:3]
            zj = zz[j]
            xu = xc[j] + vc[j] / eta  # Eq. (2)
            x_u[j] = xu
            bj = gain * (xu - zj + shifts[j]) - tail  # Eq. (15)
            b_min = wlo - zj * inv_delta
            b_max = whi - zj * inv_delta
            xu_lo[j] = xu + (b_min - bj) / gain  # Eq. (21)
            xu_hi[j] = xu + (b_max - bj) / gain
            b_ranges[j] = (b_min, b_max)
            if scalars[j][5] and b_min - tol <= bj <= b_max + tol:  # box_ok, in region
                posed[j] = True
                bj = min(max(bj, b_min), b_max)
            rhs[j] = bj
        sol = np.zeros((2, mats.C))
        solved = [False, False]
        tick = [False, False]
        if posed[0] or posed[1]:
            solved = self._solve_posed_axes(hz, zz, scalars, rhs, b_ranges, posed, sol,
                                            tick)
        relax = [0.0, 0.0]
        new_events: list[InfeasibilityEvent] = []
        if not (solved[0] and solved[1]):
            for j, reason in self._solve_fallback_axes(hz, zz, scalars, rhs, x_u, posed,
                                                       solved, sol, relax, xu_lo, xu_hi):
                new_events.append(InfeasibilityEvent(
                    t=float(t), axis=AXES[j], reason=reason, x_u=x_u[j],
                    x_u_lower=xu_lo[j], x_u_upper=xu_hi[j], relaxation=relax[j]))
            ctrl.events.extend(new_events)
        return FastTick(sol, solved, x_u, xu_lo, xu_hi, relax, tick, hz, new_events)

    def _solve_posed_axes(self, hz: HorizonData, zz: list[float], scalars: list,
                          rhs: list[float], b_ranges: list[tuple[float, float]],
                          posed: list[bool], sol: np.ndarray, tick: list[bool]
                          ) -> list[bool]:
        """The QPs as posed on the axes where they are feasible (the tick bound as in
        :meth:`ISMPC.axis_qp`), into ``sol``; which axes were solved and checked."""
        ctrl = self.ctrl
        bl, bu = self._bounds_lower, self._bounds_upper
        z0 = self._z0_column
        z0[0, 0], z0[1, 0] = zz
        np.subtract(hz.lower_by_axis, z0, out=self._bounds_lower_zmp)
        np.subtract(hz.upper_by_axis, z0, out=self._bounds_upper_zmp)
        solved = [False, False]
        tick_ratio, w1st = ctrl._tick_ratio, ctrl._w1
        for j in (0, 1):
            if not posed[j]:
                continue
            bj = rhs[j]
            if ctrl.tick_constraint:
                (_, _, _, tick_lo, tick_hi, _, _, _, _, _, _, first_lo,
                 first_hi) = scalars[j]  # AxisHorizon's fields
                zj = zz[j]
                b_min, b_max = b_ranges[j]
                lo0, hi0 = first_lo - zj, first_hi - zj
                new_lo = max(lo0, (tick_lo - zj) * tick_ratio)
                new_hi = min(hi0, (tick_hi - zj) * tick_ratio)
                if (new_lo <= new_hi and b_min + w1st * (new_lo - lo0) <= bj
                        <= b_max + w1st * (new_hi - hi0)):
                    bl[j, 1], bu[j, 1] = new_lo, new_hi
                    tick[j] = True
            x = self._solve_posed(j, bj)
            if x is not None:
                sol[j] = x
                solved[j] = True
        ok = self._check(sol)
        return [solved[0] and ok[0], solved[1] and ok[1]]

    def _solve_fallback_axes(self, hz: HorizonData, zz: list[float], scalars: list,
                             rhs: list[float], x_u: list[float], posed: list[bool],
                             solved: list[bool], sol: np.ndarray, relax: list[float],
                             xu_lo: list[float], xu_hi: list[float]
                             ) -> list[tuple[int, str]]:
        """The declared fallback on every axis not in ``solved``; ``(axis, reason)``."""
        ctrl = self.ctrl
        fallback = [j for j in (0, 1) if not solved[j]]
        notes = []
        for j in fallback:
            reason = "solver failed on a feasible QP" if posed[j] else ""
            relax[j], soft, reason, region = ctrl._relax(
                j, rhs[j], AxisHorizon(*scalars[j]), zz[j], x_u[j], reason)
            xu_lo[j], xu_hi[j] = region
            notes.append((j, soft, reason))
        bl, bu = self._bounds_lower, self._bounds_upper
        if len(fallback) == 2:
            (s0, s1), (z0, z1) = relax, zz
            np.subtract(hz.midpoint_lower_by_axis, ((z0 + s0,), (z1 + s1,)), out=bl[:, 1:])
            np.subtract(hz.midpoint_upper_by_axis, ((z0 - s0,), (z1 - s1,)), out=bu[:, 1:])
        else:
            (j,) = fallback
            np.subtract(hz.midpoint_lower_by_axis[j], zz[j] + relax[j], out=bl[j, 1:])
            np.subtract(hz.midpoint_upper_by_axis[j], zz[j] - relax[j], out=bu[j, 1:])
        failures = {}
        for j, soft, _ in notes:
            if soft:
                bl[j, 0], bu[j, 0] = -np.inf, np.inf  # the check does not impose (15)
                x, failures[j] = ctrl._solve_relaxed(j, rhs[j], bl[j, 1:], bu[j, 1:], True)
            else:
                x = self._solve_posed(j, rhs[j])
                failures[j] = None if x is not None else "failed"
            if x is not None:
                sol[j] = x
        ok = self._check(sol)
        out = []
        for j, _, reason in notes:
            failure = failures[j]
            if failure is None and not ok[j]:
                failure = "returned a solution that violates the relaxed bounds"
            if failure is not None:
                sol[j] = 0.0
                reason = _join(reason, f"fallback solver: {failure}; zero ZMP velocity "
                                       "applied")
            out.append((j, reason))
        return out

    def _check(self, sol: np.ndarray) -> list[bool]:
        """:meth:`ISMPC._satisfies` on both axes at once, against the solver buffers."""
        r, below, above = self._check_buffers
        np.matmul(sol, self.ctrl._constraint_rows_t, out=r)
        np.subtract(self._bounds_lower, r, out=below)
        np.subtract(r, self._bounds_upper, out=above)
        np.maximum(below, above, out=below)
        viol = np.maximum.reduce(below, axis=1)
        return (viol <= 1e-6).tolist()

    def _solve_posed(self, j: int, b: float) -> np.ndarray | None:
        """The QP of axis j in the solver buffers with right-hand side ``b``."""
        ctrl = self.ctrl
        bl, bu = self._bounds_lower[j], self._bounds_upper[j]
        bl[0] = bu[0] = b
        if ctrl.qp_log is not None:
            from ismpc_edu.core.solvers import QPProblem

            ctrl.qp_log.append(QPProblem(a=ctrl.mats.weights, b=b, G=ctrl.mats.integrator,
                                         lower=bl[1:].copy(), upper=bu[1:].copy()))
        x, ok = ctrl._call_solver(j, bl, bu)
        return x if ok else None

"""The IS-MPC controller, nominal (Sect. II-B) or robust (Sect. III), both axes.

One object, one method: :meth:`ISMPC.step` takes the state ``(x_c, xdot_c, x_z)`` of
both axes and the mid-range disturbance ``w_m`` and returns the ZMP velocity to apply.

Infeasibility
-------------
Before solving, the controller checks feasibility exactly (the QP is feasible iff the
restricted box is non-empty at every sample and x_u lies in the feasibility region (21),
see :mod:`ismpc_edu.core.feasibility`). If the QP is infeasible, or the solver does not report
an optimal solution, an :class:`InfeasibilityEvent` is recorded (time, axis, reason,
x_u and the region's limits) and the declared **fallback** applies:

    1. samples where the restricted box is empty (R > d/2, Eq. (17) violated) are
       shrunk to their midpoint: the smallest per-sample relaxation, which is the same
       as saturating R at d/2;
    2. if x_u is still outside the (thus modified) region, the ZMP bounds of the whole
       control horizon are relaxed by the *smallest* uniform margin ``s`` that makes the
       QP feasible (closed form, plus 1e-7 m), and that QP is solved;
    3. the relaxation is capped at ``fallback_margin`` (by default up to the edge of
       the real sole: the ZMP cannot leave the support polygon). If more would be needed,
       the bounds are relaxed by the cap and the stability constraint becomes a penalty
       (weight 1e6): the CoM is then free to diverge, as it would on a robot.

A uniform relaxation of the sampled bounds by ``s`` widens ``[b_min, b_max]`` by
``s / delta`` on each side (the weights telescope), so ``s = max(delta (b_min - b),
delta (b - b_max), 0)``. The closed loop goes on and its outcome (how far the ZMP leaves
the box, whether the CoM diverges) can be seen. Nothing a failed solver returned is
ever applied.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import linear_restriction_from_proposition
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.lip import DiscreteLIP
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.core.qp import HorizonBuilder, HorizonData
from ismpc_edu.core.restriction import NoRestriction, Restriction, make_restriction
from ismpc_edu.core.solvers import QPProblem, make_backend

AXES = ("x", "y")

#: Tolerance on x_u when deciding feasibility (m): 1 micrometre; within it the right-hand
#: side of (15) is clipped to the attainable range. It is far looser than what it guards:
#: on the theorem grid (``ismpc_edu.studies.adversarial_study``, docs/theorem_derivation.md,
#: Eq. (A14)) the
#: measured numerical noise on x_u's margin stayed below 3.4e-15 m, and the adversaries'
#: real violations of the printed bound were 8.8e-5 m or more. The theorem checks use
#: their own tolerance (1e-9 m plus the measured allowance), not this one.
FEAS_TOL_XU = 1e-6


@dataclass(slots=True)
class InfeasibilityEvent:
    """An infeasible (or unsolved) QP at time ``t`` on ``axis``.

    A plain record (not frozen: a robust run with the paper's r creates two per tick and
    a frozen dataclass takes 2.6x as long to build, measured).

    Attributes
    ----------
    t : float
        Time t_k (s).
    axis : str
        ``"x"`` or ``"y"``.
    reason : str
        ``"x_u above region"``, ``"x_u below region"``, ``"restricted box empty"`` or
        ``"solver: <status>"``.
    x_u, x_u_lower, x_u_upper : float
        The divergent component and the limits of the (robust) feasibility region.
    relaxation : float
        The margin s (m) of the fallback that was applied.
    """

    t: float
    axis: str
    reason: str
    x_u: float
    x_u_lower: float
    x_u_upper: float
    relaxation: float


@dataclass
class StepOutput:
    """What :meth:`ISMPC.step` returns.

    Attributes
    ----------
    zmp_velocity : (2,) ndarray
        First sample ``xdot_z^k`` of the solution on (x, y).
    feasible : (2,) bool ndarray
        Whether the QP of each axis was feasible as posed (no fallback).
    relaxation : (2,) ndarray
        Fallback margin s per axis (0 when feasible).
    x_u, x_u_lower, x_u_upper : (2,) ndarray
        Divergent component and (robust) feasibility-region limits, Eq. (21).
    horizon : HorizonData
        The QP data used (restricted bounds, tail).
    solution : (C, 2) ndarray
        The full optimal ZMP-velocity sequence per axis.
    """

    zmp_velocity: np.ndarray
    feasible: np.ndarray
    relaxation: np.ndarray
    x_u: np.ndarray
    x_u_lower: np.ndarray
    x_u_upper: np.ndarray
    horizon: HorizonData
    solution: np.ndarray
    events: list[InfeasibilityEvent] = field(default_factory=list)


class ISMPC:
    """IS-MPC gait generator with fixed footsteps (constant orientation).

    Parameters
    ----------
    gait : GaitParams
        LIP, timing and horizons.
    plan : FootstepPlan
        Footsteps; the ZMP bounds (5) and the anticipative tail come from it.
    robust : RobustParams or None
        None: nominal IS-MPC (stability constraint (7), ZMP constraint (5)). Otherwise
        robust IS-MPC: constraint (15) with w_m (if ``robust.robust_stability``) and the
        restricted ZMP constraint (18) with the restriction it names.
    solver : str
        ``"daqp"`` (default) or ``"cvxpy"`` (reference).
    restriction : Restriction or None
        Overrides the restriction built from ``robust``.
    tick_constraint : bool
        Also bound the ZMP at the next control tick (see :meth:`_solve_feasible`).
    fallback_margin : (2,) floats or None
        Largest relaxation of the ZMP bounds the fallback may use per axis (m); by
        default the margin between the ZMP box and the real sole,
        ``((sole_length - d)/2, (sole_width - d)/2)``. Beyond it the ZMP cannot go on a
        real robot, so the stability constraint is softened instead and the CoM may
        diverge, which the closed loop then shows.
    builder : HorizonBuilder or None
        The horizon data (bounds (5)/(18), tail) to use instead of building them: another
        controller's, for the same ``gait`` and ``plan`` and a restriction with the same
        samples R(i delta) (checked; a ParameterError otherwise). Its horizons, computed
        when first asked, are then shared (a dashboard re-running a loop for another
        disturbance recomputes none).
    """

    def __init__(
        self,
        gait: GaitParams,
        plan: FootstepPlan,
        robust: RobustParams | None = None,
        solver: str = "daqp",
        restriction: Restriction | None = None,
        tick_constraint: bool = True,
        fallback_margin: tuple[float, float] | None = None,
        builder: HorizonBuilder | None = None,
    ) -> None:
        self.gait = gait
        self.plan = plan
        self.robust = robust
        if restriction is None:
            restriction = self._restriction_from(robust)
        self.restriction = restriction
        self.use_midrange = bool(robust is not None and robust.robust_stability)
        if builder is None:
            builder = HorizonBuilder(gait, plan, restriction)
        elif not (builder.gait == gait and builder.plan is plan
                  and np.array_equal(builder.R, restriction(gait.delta
                                                            * np.arange(1, gait.C + 1)))):
            raise ParameterError("builder must be built for this gait, this plan and a "
                                 "restriction with the same samples R(i delta)")
        self.builder = builder
        mats = self.builder.mats
        self.mats = mats
        self.solver_name = solver
        self.backends = [make_backend(solver, mats.C, mats.weights, mats.integrator)
                         for _ in AXES]
        self.events: list[InfeasibilityEvent] = []
        self.tick_constraint = tick_constraint
        self.qp_log: list[QPProblem] | None = None  # set to [] to record feasible QPs
        #: set to [] to record every call of the persistent solvers, ``(axis, lower,
        #: upper)`` (copies), in order: what :meth:`replay_solver_calls` repeats
        self.solver_log: list[tuple[int, np.ndarray, np.ndarray]] | None = None
        #: calls of the persistent solvers so far (0: they are as built)
        self.solver_calls = 0
        self._tick_ratio = self.mats.delta / gait.control_dt
        self._w1 = float(self.mats.zmp_weights[0])
        # [a; G] transposed: r = x @ rows_t gives (a^T x, G x) for one or both axes
        self._constraint_rows_t = np.ascontiguousarray(
            np.vstack([mats.weights[None, :], mats.integrator]).T)
        # per-axis solver bounds [b, lower_1..C] / [b, upper_1..C], reused every step
        self._bounds_lower = np.zeros((2, mats.C + 1))
        self._bounds_upper = np.zeros((2, mats.C + 1))
        self._bounds_lower_zmp = self._bounds_lower[:, 1:]  # views of the ZMP rows
        self._bounds_upper_zmp = self._bounds_upper[:, 1:]
        self._z0_column = np.zeros((2, 1))
        # r = [a; G] x and the two violations of _check, reused every step
        self._check_buffers = tuple(np.empty((2, mats.C + 1)) for _ in range(3))
        self._fast = hasattr(self.backends[0], "solve_rows")
        if fallback_margin is None:
            fallback_margin = ((gait.sole_length - gait.zmp_box) / 2,
                               (gait.sole_width - gait.zmp_box) / 2)
        self._fallback_caps = [float(m) for m in fallback_margin]
        self.model = DiscreteLIP.build(gait.eta, gait.control_dt)

    @property
    def fallback_margin(self) -> np.ndarray:
        """Largest relaxation of the ZMP bounds the fallback may use, per axis (m)."""
        return np.array(self._fallback_caps)

    def _restriction_from(self, robust: RobustParams | None) -> Restriction:
        if robust is None or robust.restriction == "none":
            return NoRestriction()
        g = self.gait
        r = robust.r
        if r is None and robust.restriction in ("linear", "saturated"):
            r = linear_restriction_from_proposition(g, robust.delta_max, robust.proposition,
                                                    robust.bound_form).r
        return make_restriction(robust.restriction, r=r, saturation=robust.saturation,
                                time_constant=robust.time_constant, zmp_box=g.zmp_box)

    @property
    def is_robust(self) -> bool:
        return self.robust is not None

    def problem_key(self) -> tuple:
        """What fixes the QPs of a tick and their solutions: two controllers with equal
        keys, as built, answer the same ticks with the same numbers."""
        return (self.gait, id(self.plan), self.use_midrange, self.builder.R.tobytes(),
                self.solver_name, self.tick_constraint, tuple(self._fallback_caps))

    def replay_solver_calls(self, calls: list[tuple[int, np.ndarray, np.ndarray]]) -> None:
        """Repeat recorded calls of the persistent solvers (:attr:`solver_log`).

        The solvers are warm-started (DAQP keeps its working set from one solve to the
        next), so a solution depends, in its last digits (measured: up to 8e-12 on the
        QPs of a 6 s walk), on the solves before it. Replaying the calls of a loop's
        first ticks on a controller as built leaves its solvers exactly as that loop left
        them, without the rest of the loop's work (what
        :func:`~ismpc_edu.sim.simulate.simulate_lip` does to continue a
        :class:`~ismpc_edu.sim.simulate.LoopPrefix`).
        """
        for j, lower, upper in calls:
            self._call_solver(j, lower, upper)

    def _call_solver(self, j: int, lower: np.ndarray, upper: np.ndarray):
        """The persistent solver of axis j on rows ``[b, bounds_1..C]``: ``(x, ok)``."""
        self.solver_calls += 1
        if self.solver_log is not None:
            self.solver_log.append((j, lower.copy(), upper.copy()))
        backend = self.backends[j]
        if self._fast:
            x, flag = backend.solve_rows(lower, upper)
            return x, flag == 1 or flag == 2
        res = backend.solve(QPProblem(a=self.mats.weights, b=float(lower[0]),
                                      G=self.mats.integrator, lower=lower[1:].copy(),
                                      upper=upper[1:].copy()))
        return res.x, res.ok

    def reset(self) -> None:
        """Forget recorded events."""
        self.events = []

    def step(self, t: float, state: np.ndarray, w_m=(0.0, 0.0)) -> StepOutput:
        """One IS-MPC iteration at t_k = t.

        Parameters
        ----------
        t : float
            Current time (s).
        state : (3, 2) array
            ``(x_c, xdot_c, x_z)`` (rows) for the x and y axes (columns).
        w_m : (2,) array
            Mid-range disturbance on (x, y) (m/s^2). Ignored by nominal IS-MPC.

        Returns
        -------
        StepOutput
        """
        state = np.asarray(state, dtype=float)
        if state.shape != (3, 2):
            raise ParameterError(f"state must have shape (3, 2) ((x_c, xdot_c, x_z) x "
                                 f"(x, y)), got {state.shape}")
        # Scalar work per axis runs on Python floats and the vector work on both axes at
        # once: on 2 x 20 numbers numpy's per-call overhead, not arithmetic, is the cost.
        xc, vc, zz = state.tolist()
        if not math.isfinite(sum(xc) + sum(vc) + sum(zz)):
            raise ParameterError(f"state must be finite (any real numbers), got {state.tolist()}")
        w = (0.0, 0.0)
        if self.use_midrange:
            w_arr = np.asarray(w_m, dtype=float)
            if w_arr.shape != (2,) or not math.isfinite(float(w_arr[0] + w_arr[1])):
                raise ParameterError(f"w_m must be two finite numbers (m/s^2, on x and y), "
                                     f"got {w_arr.tolist()}")
            w = w_arr.tolist()
        return self.step_floats(t, xc, vc, zz, w)

    def step_floats(self, t: float, xc: list[float], vc: list[float], zz: list[float],
                    w_m: list[float]) -> StepOutput:
        """:meth:`step` on state and mid-range already given as Python floats (per axis
        ``[x, y]``) and already checked finite: what a closed loop that has just checked
        its state calls (no conversion, no validation). ``w_m`` is used only if the
        controller uses the mid-range (robust stability constraint (15))."""
        sol, solved, x_u, xu_lo, xu_hi, relax, hz, new_events = self.step_lists(
            t, xc, vc, zz, w_m)
        per_axis = np.array((x_u, xu_lo, xu_hi, relax))  # one conversion, row views
        return StepOutput(zmp_velocity=sol[:, 0].copy(), feasible=np.array(solved),
                          relaxation=per_axis[3], x_u=per_axis[0], x_u_lower=per_axis[1],
                          x_u_upper=per_axis[2], horizon=hz, solution=sol.T,
                          events=new_events)

    def step_lists(self, t: float, xc: list[float], vc: list[float], zz: list[float],
                   w_m: list[float]) -> tuple:
        """:meth:`step_floats` without packing a :class:`StepOutput`: returns
        ``(solution, feasible, x_u, x_u_lower, x_u_upper, relaxation, horizon, events)``
        with the solution (2, C), one row per axis, and the per-axis values as lists of
        two (what the closed loop records, row by row, with no array built per tick)."""
        mats = self.mats
        eta, gain, inv_delta = mats.eta, mats.gain, 1.0 / mats.delta
        if self.use_midrange:
            w0, w1 = w_m
            shifts = (w0 / eta**2, w1 / eta**2)
        else:
            shifts = (0.0, 0.0)
        hz = self.builder.at(t)
        scalars = hz.axis_scalars()  # per axis, in the order of qp.HORIZON_SCALARS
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
            # Eq. (15) (Eq. (7) when w_m = 0): right-hand side
            bj = gain * (xu - zj + shifts[j]) - tail
            # range of its left side over the sampled (restricted) box, then Eq. (21)
            # (Eq. (8) when R = 0 and w_m = 0), exact for the sampled QP
            b_min = wlo - zj * inv_delta
            b_max = whi - zj * inv_delta
            xu_lo[j] = xu + (b_min - bj) / gain
            xu_hi[j] = xu + (b_max - bj) / gain
            b_ranges[j] = (b_min, b_max)
            if scalars[j][5] and b_min - tol <= bj <= b_max + tol:  # box_ok, in region
                posed[j] = True
                bj = min(max(bj, b_min), b_max)
            rhs[j] = bj
        sol = np.zeros((2, mats.C))  # per axis (rows), as the solver buffers
        solved = [False, False]
        if posed[0] or posed[1]:
            solved = self._solve_posed_axes(hz, zz, scalars, rhs, b_ranges, posed, sol)
        relax = [0.0, 0.0]
        new_events: list[InfeasibilityEvent] = []
        if not (solved[0] and solved[1]):
            for j, reason in self._solve_fallback_axes(hz, zz, scalars, rhs, x_u, posed,
                                                       solved, sol, relax, xu_lo, xu_hi):
                new_events.append(InfeasibilityEvent(
                    t=float(t), axis=AXES[j], reason=reason, x_u=x_u[j],
                    x_u_lower=xu_lo[j], x_u_upper=xu_hi[j], relaxation=relax[j]))
            self.events.extend(new_events)
        return sol, solved, x_u, xu_lo, xu_hi, relax, hz, new_events

    def _solve_posed_axes(self, hz: HorizonData, zz: list[float], scalars: list,
                          rhs: list[float], b_ranges: list[tuple[float, float]],
                          posed: list[bool], sol: np.ndarray) -> list[bool]:
        """Solve the QPs as posed (Eqs. (15) and (18)) on the axes where they are
        feasible, into ``sol``; returns which axes were solved and passed :meth:`_check`.

        Besides the paper's samples every delta, the ZMP is also bounded at the next
        control tick: the applied ZMP moves for one control period, and the bound on
        ``z_1 = x_z^k + delta xdot_z^k`` is scaled by ``delta / control_dt``. It is used
        only when the QP stays feasible with it, so it never makes a feasible QP
        infeasible.
        """
        # solver bounds, rows (axis) of [b, z_1 - x_z^k .. z_C - x_z^k]: the ZMP
        # displacements from x_z^k allowed at samples 1..C, Eq. (18)
        bl, bu = self._bounds_lower, self._bounds_upper
        z0 = self._z0_column  # x_z^k as a (2, 1) column: no array built per step
        z0[0, 0], z0[1, 0] = zz
        np.subtract(hz.lower_by_axis, z0, out=self._bounds_lower_zmp)
        np.subtract(hz.upper_by_axis, z0, out=self._bounds_upper_zmp)
        solved = [False, False]
        tick_ratio, w1st = self._tick_ratio, self._w1
        for j in (0, 1):
            if not posed[j]:
                continue
            bj = rhs[j]
            if self.tick_constraint:
                (_, _, _, tick_lo, tick_hi, _, _, _, _, _, _, first_lo,
                 first_hi) = scalars[j]  # qp.HORIZON_SCALARS
                zj = zz[j]
                b_min, b_max = b_ranges[j]
                lo0, hi0 = first_lo - zj, first_hi - zj  # first sample, as written above
                new_lo = max(lo0, (tick_lo - zj) * tick_ratio)
                new_hi = min(hi0, (tick_hi - zj) * tick_ratio)
                if (new_lo <= new_hi and b_min + w1st * (new_lo - lo0) <= bj
                        <= b_max + w1st * (new_hi - hi0)):
                    bl[j, 1], bu[j, 1] = new_lo, new_hi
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
        """Apply the declared fallback on every axis not in ``solved`` (module docstring).

        Writes the solutions into ``sol`` (zero where even the fallback solver failed:
        nothing a failed solver returned is applied), the margins into ``relax`` and the
        regions of the midpoint-shrunk box into ``xu_lo``/``xu_hi``. Returns
        ``(axis, reason)`` per axis handled.
        """
        fallback = [j for j in (0, 1) if not solved[j]]
        notes = []
        for j in fallback:
            reason = "solver failed on a feasible QP" if posed[j] else ""
            relax[j], soft, reason, region = self._relax(j, rhs[j], scalars[j], zz[j],
                                                         x_u[j], reason)
            xu_lo[j], xu_hi[j] = region
            notes.append((j, soft, reason))
        # the relaxed, midpoint-shrunk bounds in the solver buffers (both axes in one op)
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
            x, failures[j] = self._solve_relaxed(j, rhs[j], soft)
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
        """Independent check of what the solver returned (never apply garbage): the
        equality (15) and the sampled bounds (18) in the solver buffers, both axes at once
        (``r = [a; G] x``), within 1e-6. ``sol`` is (2, C), one row per axis."""
        r, below, above = self._check_buffers
        np.matmul(sol, self._constraint_rows_t, out=r)
        np.subtract(self._bounds_lower, r, out=below)
        np.subtract(r, self._bounds_upper, out=above)
        np.maximum(below, above, out=below)
        viol = np.maximum.reduce(below, axis=1)
        return (viol <= 1e-6).tolist()

    def _solve_posed(self, j: int, b: float) -> np.ndarray | None:
        """Solve the QP of axis j posed in the solver buffers with right-hand side ``b``;
        None unless the solver reports success."""
        bl, bu = self._bounds_lower[j], self._bounds_upper[j]
        bl[0] = bu[0] = b
        if self.qp_log is not None:
            self.qp_log.append(QPProblem(a=self.mats.weights, b=b, G=self.mats.integrator,
                                         lower=bl[1:].copy(), upper=bu[1:].copy()))
        x, ok = self._call_solver(j, bl, bu)
        return x if ok else None

    def _relax(self, j: int, b: float, scalars: list[float], z0: float, x_u: float,
               reason: str) -> tuple[float, bool, str, tuple[float, float]]:
        """The declared fallback of axis j (see the module docstring): the smallest
        uniform margin ``s`` that makes the QP on the midpoint-shrunk box feasible,
        capped at ``fallback_margin``; beyond the cap the stability constraint is to be
        softened.

        Returns ``(s, soft, reason, (x_u^m, x_u^M))``; the region is that of the
        midpoint-shrunk box. Scalars only: the caller writes the relaxed bounds.
        """
        mats = self.mats
        crossed, mid_wlo, mid_whi = scalars[6:9]  # see qp.HORIZON_SCALARS
        if crossed:
            reason = _join(reason, "restricted box empty (Eq. 17 violated)")
        # range of the left side of (15) over the midpoint-shrunk box (stability_lhs_range)
        bmin = mid_wlo - z0 / mats.delta
        bmax = mid_whi - z0 / mats.delta
        region = (x_u + (bmin - b) / mats.gain, x_u + (bmax - b) / mats.gain)
        need = max(mats.delta * (bmin - b), mats.delta * (b - bmax), 0.0)
        if need > 0:
            reason = _join(reason, "x_u above region" if b > bmax else "x_u below region")
        cap = self._fallback_caps[j]
        s = need * (1 + 1e-6) + 1e-7 if need > 0 else 0.0
        soft = s > cap
        if soft:
            s = cap
            reason = _join(reason, f"relaxation capped at {cap:.4g} m (real sole): "
                                   "stability constraint softened")
        return s, soft, reason, region

    def _solve_relaxed(self, j: int, b: float, soft: bool
                       ) -> tuple[np.ndarray | None, str | None]:
        """Solve the fallback QP on the relaxed bounds in the solver buffers; ``(x, None)``
        or ``(None, why)``. If ``soft``, ``||u||^2 + 1e6 (a^T u - b)^2`` is minimised
        under the bounds only, and the stability row of the buffers is set to +-inf so
        that :meth:`_check` does not impose it."""
        if not soft:
            x = self._solve_posed(j, b)
            return (x, None) if x is not None else (None, "failed")
        bl, bu = self._bounds_lower[j], self._bounds_upper[j]
        bl[0], bu[0] = -np.inf, np.inf
        mats = self.mats
        problem = QPProblem(a=mats.weights, b=b, G=mats.integrator,
                            lower=bl[1:].copy(), upper=bu[1:].copy())
        res = self.backends[j].solve_soft(problem, 1e6)
        return (res.x, None) if res.ok else (None, res.status)

    def integrate_model(self, state: np.ndarray, zmp_velocity, w_m=(0.0, 0.0)) -> np.ndarray:
        """Propagate the prediction model (16) over one control period with the first
        input (the CoM reference that a kinematic controller tracks, Sect. II-B)."""
        w = np.asarray(w_m, dtype=float) if self.use_midrange else np.zeros(2)
        return self.model.step(state, zmp_velocity, w)


def _join(a: str, b: str) -> str:
    return f"{a}; {b}" if a else b

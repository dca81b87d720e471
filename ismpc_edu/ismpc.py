"""The IS-MPC controller, nominal (Sect. II-B) or robust (Sect. III), both axes.

One object, one method: :meth:`ISMPC.step` takes the state ``(x_c, xdot_c, x_z)`` of
both axes and the mid-range disturbance ``w_m`` and returns the ZMP velocity to apply.

Infeasibility
-------------
Before solving, the controller checks feasibility exactly (the QP is feasible iff the
restricted box is non-empty at every sample and x_u lies in the feasibility region (21),
see :mod:`ismpc_edu.feasibility`). If the QP is infeasible, or the solver does not report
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

from dataclasses import dataclass, field

import numpy as np

from .feasibility import linear_restriction_from_proposition
from .footsteps import FootstepPlan
from .lip import DiscreteLIP
from .params import GaitParams, RobustParams
from .qp import HorizonBuilder, HorizonData
from .restriction import NoRestriction, Restriction, make_restriction
from .solvers import QPProblem, make_backend

AXES = ("x", "y")

#: Tolerance on x_u when deciding feasibility (m): 1 micrometre. A worst-case class member
#: drives x_u onto the region's limit (the exact bound of Props. 1-2 is tight), where the
#: solver's own tolerance (1e-9 on each constraint) accumulates to ~1e-7 m; within the
#: tolerance the right-hand side of (15) is clipped to the attainable range.
FEAS_TOL_XU = 1e-6


@dataclass(frozen=True)
class InfeasibilityEvent:
    """An infeasible (or unsolved) QP at time ``t`` on ``axis``.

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
    ) -> None:
        self.gait = gait
        self.plan = plan
        self.robust = robust
        if restriction is None:
            restriction = self._restriction_from(robust)
        self.restriction = restriction
        self.use_midrange = bool(robust is not None and robust.robust_stability)
        self.builder = HorizonBuilder(gait, plan, restriction)
        mats = self.builder.mats
        self.mats = mats
        self.solver_name = solver
        self.backends = [make_backend(solver, mats.C, mats.weights, mats.integrator)
                         for _ in AXES]
        self.events: list[InfeasibilityEvent] = []
        self.tick_constraint = tick_constraint
        self.qp_log: list[QPProblem] | None = None  # set to [] to record feasible QPs
        self._tick_ratio = self.mats.delta / gait.control_dt
        self._w1 = float(self.mats.zmp_weights[0])
        # [a; G] transposed: r = x @ rows_t gives (a^T x, G x) for one or both axes
        self._constraint_rows_t = np.ascontiguousarray(
            np.vstack([mats.weights[None, :], mats.integrator]).T)
        # per-axis solver bounds [b, lower_1..C] / [b, upper_1..C], reused every step
        self._bounds_lower = np.zeros((2, mats.C + 1))
        self._bounds_upper = np.zeros((2, mats.C + 1))
        self._fast = hasattr(self.backends[0], "solve_rows")
        if fallback_margin is None:
            fallback_margin = ((gait.sole_length - gait.zmp_box) / 2,
                               (gait.sole_width - gait.zmp_box) / 2)
        self.fallback_margin = np.asarray(fallback_margin, dtype=float)
        self.model = DiscreteLIP.build(gait.eta, gait.control_dt)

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
        mats = self.mats
        eta, gain, inv_delta = mats.eta, mats.gain, 1.0 / mats.delta
        hz = self.builder.at(t)
        # Scalar work per axis runs on Python floats and the vector work on both axes at
        # once: on 2 x 20 numbers numpy's per-call overhead, not arithmetic, is the cost.
        xc, vc, zz = state.tolist()
        if self.use_midrange:
            w0, w1 = w_m
            shifts = (float(w0) / eta**2, float(w1) / eta**2)
        else:
            shifts = (0.0, 0.0)
        tails = hz.tail.tolist()
        wlo, whi = hz.weighted_lower.tolist(), hz.weighted_upper.tolist()
        box_ok = hz.box_ok.tolist()
        # solver bounds, rows (axis) of [b, z_1 - x_z^k .. z_C - x_z^k]: the ZMP
        # displacements from x_z^k allowed at samples 1..C, Eq. (18)
        bl, bu = self._bounds_lower, self._bounds_upper
        z0 = state[2][:, None]
        np.subtract(hz.lower_by_axis, z0, out=bl[:, 1:])
        np.subtract(hz.upper_by_axis, z0, out=bu[:, 1:])
        tol = FEAS_TOL_XU * gain
        x_u = [0.0, 0.0]
        xu_lo = [0.0, 0.0]
        xu_hi = [0.0, 0.0]
        rhs = [0.0, 0.0]
        posed_feasible = [False, False]
        solved = [False, False]
        sol = np.zeros((2, mats.C))  # per axis (rows), as the solver buffers
        for j in (0, 1):
            zj = zz[j]
            xu = xc[j] + vc[j] / eta  # Eq. (2)
            x_u[j] = xu
            # Eq. (15) (Eq. (7) when w_m = 0): right-hand side
            bj = gain * (xu - zj + shifts[j]) - tails[j]
            # range of its left side over the sampled (restricted) box, then Eq. (21)
            # (Eq. (8) when R = 0 and w_m = 0), exact for the sampled QP
            b_min = wlo[j] - zj * inv_delta
            b_max = whi[j] - zj * inv_delta
            xu_lo[j] = xu + (b_min - bj) / gain
            xu_hi[j] = xu + (b_max - bj) / gain
            rhs[j] = bj
            if box_ok[j] and b_min - tol <= bj <= b_max + tol:
                posed_feasible[j] = True
                bj = min(max(bj, b_min), b_max)
                rhs[j] = bj
                if self.tick_constraint:
                    self._add_tick_bound(j, bj, hz, zj, b_min, b_max)
                x = self._solve_posed(j, bj)
                if x is not None:
                    sol[j] = x
                    solved[j] = True
        if solved[0] or solved[1]:
            ok = self._check(sol)
            solved = [solved[0] and ok[0], solved[1] and ok[1]]
        relax = [0.0, 0.0]
        new_events: list[InfeasibilityEvent] = []
        if not (solved[0] and solved[1]):
            for j in (0, 1):
                if solved[j]:
                    continue
                reason = "solver failed on a feasible QP" if posed_feasible[j] else ""
                x, s, reason, region = self._fallback(j, rhs[j], hz, zz[j], x_u[j], reason)
                relax[j] = s
                xu_lo[j], xu_hi[j] = region
                new_events.append(InfeasibilityEvent(
                    t=float(t), axis=AXES[j], reason=reason, x_u=x_u[j],
                    x_u_lower=region[0], x_u_upper=region[1], relaxation=s))
                sol[j] = x
            self.events.extend(new_events)
        return StepOutput(zmp_velocity=sol[:, 0].copy(), feasible=np.array(solved),
                          relaxation=np.array(relax), x_u=np.array(x_u),
                          x_u_lower=np.array(xu_lo), x_u_upper=np.array(xu_hi), horizon=hz,
                          solution=sol.T, events=new_events)

    def _check(self, sol: np.ndarray) -> list[bool]:
        """Independent check of what the solver returned (never apply garbage): the
        equality (15) and the sampled bounds (18) in the solver buffers, both axes at once
        (``r = [a; G] x``), within 1e-6. ``sol`` is (2, C), one row per axis."""
        r = sol @ self._constraint_rows_t
        viol = np.maximum(self._bounds_lower - r, r - self._bounds_upper).max(axis=1)
        return (viol <= 1e-6).tolist()

    def _add_tick_bound(self, j: int, b: float, hz: HorizonData, z0: float,
                        b_min: float, b_max: float) -> None:
        """Bound the ZMP at the next control tick too, when the QP stays feasible with it.

        The paper samples the ZMP constraint every delta. The applied ZMP moves for one
        control period only, so we also bound it at ``t_k + control_dt``: this is a bound
        on ``z_1 = x_z^k + delta xdot_z^k`` scaled by ``delta / control_dt``. It is used
        only when the QP stays feasible with it (it never makes a feasible QP infeasible).
        Writes the first sample's bounds of axis j in the solver buffers.
        """
        bl, bu = self._bounds_lower[j], self._bounds_upper[j]
        lt = (float(hz.tick_lower[j]) - z0) * self._tick_ratio
        ut = (float(hz.tick_upper[j]) - z0) * self._tick_ratio
        lo0, hi0 = float(bl[1]), float(bu[1])
        new_lo, new_hi = max(lo0, lt), min(hi0, ut)
        if new_lo <= new_hi:
            w1 = self._w1
            if b_min + w1 * (new_lo - lo0) <= b <= b_max + w1 * (new_hi - hi0):
                bl[1], bu[1] = new_lo, new_hi

    def _solve_posed(self, j: int, b: float) -> np.ndarray | None:
        """Solve the QP of axis j posed in the solver buffers with right-hand side ``b``;
        None unless the solver reports success."""
        bl, bu = self._bounds_lower[j], self._bounds_upper[j]
        bl[0] = bu[0] = b
        if self.qp_log is not None:
            self.qp_log.append(QPProblem(a=self.mats.weights, b=b, G=self.mats.integrator,
                                         lower=bl[1:].copy(), upper=bu[1:].copy()))
        backend = self.backends[j]
        if self._fast:
            x, flag = backend.solve_rows(bl, bu)
            return x if flag == 1 or flag == 2 else None
        res = backend.solve(QPProblem(a=self.mats.weights, b=b, G=self.mats.integrator,
                                      lower=bl[1:].copy(), upper=bu[1:].copy()))
        return res.x if res.ok else None

    def _fallback(self, j: int, b: float, hz: HorizonData, z0: float, x_u: float,
                  reason: str) -> tuple[np.ndarray, float, str, tuple[float, float]]:
        """Declared fallback for an infeasible QP of axis j (see the module docstring).

        Returns ``(solution, relaxation, reason, (x_u^m, x_u^M))``; the region is that
        of the midpoint-shrunk box.
        """
        mats = self.mats
        if hz.crossed[j]:
            reason = _join(reason, "restricted box empty (Eq. 17 violated)")
        # range of the left side of (15) over the midpoint-shrunk box (stability_lhs_range)
        bmin = float(hz.midpoint_weighted_lower[j]) - z0 / mats.delta
        bmax = float(hz.midpoint_weighted_upper[j]) - z0 / mats.delta
        region = (x_u + (bmin - b) / mats.gain, x_u + (bmax - b) / mats.gain)
        need = max(mats.delta * (bmin - b), mats.delta * (b - bmax), 0.0)
        if need > 0:
            reason = _join(reason, "x_u above region" if b > bmax else "x_u below region")
        cap = float(self.fallback_margin[j])
        s = need * (1 + 1e-6) + 1e-7 if need > 0 else 0.0
        soft = s > cap
        if soft:
            s = cap
            reason = _join(reason, f"relaxation capped at {cap:.4g} m (real sole): "
                                   "stability constraint softened")
        bl, bu = self._bounds_lower[j], self._bounds_upper[j]
        np.subtract(hz.midpoint_lower_by_axis[j], z0 + s, out=bl[1:])
        np.subtract(hz.midpoint_upper_by_axis[j], z0 - s, out=bu[1:])
        if not soft:
            x = self._solve_posed(j, b)
            if x is not None and self._check_axis(j, x):
                return x, s, reason, region
            status = "failed or returned a solution that violates the relaxed bounds"
        else:
            problem = QPProblem(a=mats.weights, b=b, G=mats.integrator,
                                lower=bl[1:].copy(), upper=bu[1:].copy())
            res = self.backends[j].solve_soft(problem, 1e6)
            if res.ok:
                return res.x, s, reason, region
            status = res.status
        # never apply what a failed solver returned
        reason = _join(reason, f"fallback solver: {status}; zero ZMP velocity applied")
        return np.zeros(mats.C), s, reason, region

    def _check_axis(self, j: int, x: np.ndarray) -> bool:
        """:meth:`_check` for one axis."""
        r = x @ self._constraint_rows_t
        viol = np.maximum(self._bounds_lower[j] - r, r - self._bounds_upper[j]).max()
        return bool(viol <= 1e-6)

    def integrate_model(self, state: np.ndarray, zmp_velocity, w_m=(0.0, 0.0)) -> np.ndarray:
        """Propagate the prediction model (16) over one control period with the first
        input (the CoM reference that a kinematic controller tracks, Sect. II-B)."""
        w = np.asarray(w_m, dtype=float) if self.use_midrange else np.zeros(2)
        return self.model.step(state, zmp_velocity, w)


def _join(a: str, b: str) -> str:
    return f"{a}; {b}" if a else b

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
from .qp import HorizonBuilder, HorizonData, stability_lhs_range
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
        self._fast = hasattr(self.backends[0], "solve_bounds")
        self._tick_ratio = self.mats.delta / gait.control_dt
        self._w1 = float(self.mats.zmp_weights[0])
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
        eta, gain = mats.eta, mats.gain
        z0 = state[2]
        x_u = state[0] + state[1] / eta  # Eq. (2)
        hz = self.builder.at(t)
        shift = (np.asarray(w_m, dtype=float) / eta**2 if self.use_midrange
                 else np.zeros(2))
        # Eq. (15) (Eq. (7) when w_m = 0): right-hand side
        b = gain * (x_u - z0 + shift) - hz.tail
        lower = hz.lower - z0  # ZMP displacements from x_z^k allowed at samples 1..C
        upper = hz.upper - z0
        zw = mats.zmp_weights
        b_min = zw @ lower
        b_max = zw @ upper
        # Eq. (21) (Eq. (8) when R = 0 and w_m = 0), exact for the sampled QP
        xu_lo = x_u + (b_min - b) / gain
        xu_hi = x_u + (b_max - b) / gain
        u0 = np.zeros(2)
        sol = np.zeros((mats.C, 2))
        feasible = np.ones(2, dtype=bool)
        relax = np.zeros(2)
        new_events: list[InfeasibilityEvent] = []
        for j in range(2):
            lo, hi = lower[:, j], upper[:, j]
            bj = float(b[j])
            tol = FEAS_TOL_XU * gain
            if hz.box_ok[j] and b_min[j] - tol <= bj <= b_max[j] + tol:
                bj = min(max(bj, float(b_min[j])), float(b_max[j]))
                x = self._solve_feasible(j, bj, lo, hi, hz, float(z0[j]),
                                         (float(b_min[j]), float(b_max[j])))
                if x is not None:
                    sol[:, j] = x
                    u0[j] = x[0]
                    continue
                reason = "solver failed on a feasible QP"
            else:
                reason = ""
            x, s, reason, region = self._fallback(j, bj, lo, hi, float(x_u[j]), reason)
            feasible[j] = False
            relax[j] = s
            xu_lo[j], xu_hi[j] = region
            new_events.append(InfeasibilityEvent(
                t=float(t), axis=AXES[j], reason=reason, x_u=float(x_u[j]),
                x_u_lower=float(xu_lo[j]), x_u_upper=float(xu_hi[j]), relaxation=float(s)))
            sol[:, j] = x
            u0[j] = x[0]
        self.events.extend(new_events)
        return StepOutput(zmp_velocity=u0, feasible=feasible, relaxation=relax, x_u=x_u,
                          x_u_lower=xu_lo, x_u_upper=xu_hi, horizon=hz, solution=sol,
                          events=new_events)

    def _solve_feasible(self, j: int, b: float, lo: np.ndarray, hi: np.ndarray,
                        hz: HorizonData, z0: float, b_range: tuple[float, float]
                        ) -> np.ndarray | None:
        """Solve the (feasible) QP of axis j; add the next-tick ZMP bound when compatible.

        The paper samples the ZMP constraint every delta. The applied ZMP moves for one
        control period only, so we also bound it at ``t_k + control_dt``: this is a bound
        on ``z_1 = x_z^k + delta xdot_z^k`` scaled by ``delta / control_dt``. It is used
        only when the QP stays feasible with it (it never makes a feasible QP infeasible).
        ``lo`` and ``hi`` are modified in place.
        """
        if self.tick_constraint:
            lt = (hz.tick_lower[j] - z0) * self._tick_ratio
            ut = (hz.tick_upper[j] - z0) * self._tick_ratio
            lo0, hi0 = lo[0], hi[0]
            new_lo, new_hi = max(lo0, lt), min(hi0, ut)
            if new_lo <= new_hi:
                w1 = self._w1
                if (b_range[0] + w1 * (new_lo - lo0) <= b
                        <= b_range[1] + w1 * (new_hi - hi0)):
                    lo[0], hi[0] = new_lo, new_hi
        backend = self.backends[j]
        if self.qp_log is not None:
            self.qp_log.append(QPProblem(a=self.mats.weights, b=b, G=self.mats.integrator,
                                         lower=lo.copy(), upper=hi.copy()))
        if self._fast:
            x, flag = backend.solve_bounds(b, lo, hi)
            ok = flag == 1 or flag == 2
        else:
            res = backend.solve(QPProblem(a=self.mats.weights, b=b, G=self.mats.integrator,
                                          lower=lo, upper=hi))
            x, ok = res.x, res.ok
        if not ok:
            return None
        # independent check of what the solver returned (never apply garbage)
        z = self.mats.integrator @ x
        viol = max(abs(float(self.mats.weights @ x) - b), float((lo - z).max()),
                   float((z - hi).max()))
        return x if viol <= 1e-6 else None

    def _fallback(self, j: int, b: float, lo: np.ndarray, hi: np.ndarray, x_u: float,
                  reason: str):
        """Declared fallback for an infeasible QP (see the module docstring).

        Returns ``(solution, relaxation, reason, (x_u^m, x_u^M))``.
        """
        mats = self.mats
        crossed = lo > hi
        if crossed.any():
            mid = 0.5 * (lo + hi)
            lo = np.where(crossed, mid, lo)
            hi = np.where(crossed, mid, hi)
            reason = _join(reason, "restricted box empty (Eq. 17 violated)")
        bmin, bmax = stability_lhs_range(mats, 0.0, lo, hi)
        region = (x_u + (bmin - b) / mats.gain, x_u + (bmax - b) / mats.gain)
        need = max(mats.delta * (bmin - b), mats.delta * (b - bmax), 0.0)
        if need > 0:
            reason = _join(reason, "x_u above region" if b > bmax else "x_u below region")
        cap = float(self.fallback_margin[j])
        s = need * (1 + 1e-6) + 1e-7 if need > 0 else 0.0
        problem = QPProblem(a=mats.weights, b=b, G=mats.integrator, lower=lo, upper=hi)
        if s <= cap:
            problem.lower, problem.upper = lo - s, hi + s
            res = self.backends[j].solve(problem)
        else:
            s = cap
            problem.lower, problem.upper = lo - s, hi + s
            reason = _join(reason, f"relaxation capped at {cap:.4g} m (real sole): "
                                   "stability constraint softened")
            res = self.backends[j].solve_soft(problem, 1e6)
        if res.ok:
            return res.x, s, reason, region
        # never apply what a failed solver returned
        reason = _join(reason, f"fallback solver: {res.status}; zero ZMP velocity applied")
        return np.zeros(mats.C), s, reason, region

    def integrate_model(self, state: np.ndarray, zmp_velocity, w_m=(0.0, 0.0)) -> np.ndarray:
        """Propagate the prediction model (16) over one control period with the first
        input (the CoM reference that a kinematic controller tracks, Sect. II-B)."""
        w = np.asarray(w_m, dtype=float) if self.use_midrange else np.zeros(2)
        return self.model.step(state, zmp_velocity, w)


def _join(a: str, b: str) -> str:
    return f"{a}; {b}" if a else b

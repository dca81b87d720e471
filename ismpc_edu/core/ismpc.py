"""The IS-MPC controller, nominal (Sect. II-B) or robust (Sect. III), both axes.

:meth:`ISMPC.step` takes the state ``(x_c, xdot_c, x_z)`` of both axes and the mid-range
disturbance ``w_m`` and returns the ZMP velocity to apply: per axis it builds the QP of
Eqs. (15) and (18) in one function, :meth:`ISMPC.axis_qp`, solves it and reports.
:mod:`ismpc_edu.sim.fast_step` is the same computation tuned for latency (a test keeps the
two equal to the last bit).

Infeasibility
-------------
Feasibility is decided exactly before solving: the restricted box is non-empty at every
sample and x_u lies in the region (21) (:mod:`ismpc_edu.core.feasibility`). An infeasible
QP, or one the solver reports no optimum for, is recorded as an :class:`InfeasibilityEvent`
and the declared **fallback** applies:

1. samples where the restricted box is empty (R > d/2, Eq. (17) violated) are shrunk to
   their midpoint: the smallest per-sample relaxation, the same as saturating R at d/2;
2. if x_u is still outside the region, the ZMP bounds of the whole control horizon are
   relaxed by the smallest uniform margin ``s`` that makes the QP feasible: relaxing the
   sampled bounds by ``s`` widens ``[b_min, b_max]`` by ``s / delta`` on each side (the
   weights telescope), so ``s = max(delta (b_min - b), delta (b - b_max), 0)`` (+ 1e-7 m);
3. ``s`` is capped at ``fallback_margin`` (by default the edge of the real sole, which the
   ZMP cannot leave); beyond it the stability constraint becomes a penalty (weight 1e6)
   and the CoM is free to diverge, as on a robot.

The closed loop goes on and shows the outcome. Nothing a failed solver returned is applied.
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
from ismpc_edu.core.qp import AxisHorizon, HorizonBuilder, HorizonData
from ismpc_edu.core.restriction import NoRestriction, Restriction, make_restriction
from ismpc_edu.core.solvers import QPProblem, make_backend

AXES = ("x", "y")

#: Tolerance on x_u when deciding feasibility (m); within it the right-hand side of (15) is
#: clipped to the attainable range. Far above the numerical noise on x_u's margin, far
#: below the adversaries' violations of the printed bound (docs/theorem_derivation.md,
#: Eq. (A14)).
FEAS_TOL_XU = 1e-6


@dataclass(slots=True)
class InfeasibilityEvent:
    """An infeasible (or unsolved) QP at time ``t`` (s) on ``axis`` (``"x"`` or ``"y"``).

    Not frozen: a robust run with the paper's r creates two per tick, and a frozen
    dataclass is slower to build.

    Attributes
    ----------
    reason : str
        What failed: ``"x_u above region"``, ``"restricted box empty (...)"``, ...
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
    """What :meth:`ISMPC.step` returns; (2,) arrays are per axis (x, y).

    Attributes
    ----------
    zmp_velocity : (2,) ndarray
        First sample ``xdot_z^k`` of the solution.
    feasible : (2,) bool ndarray
        The QP was feasible as posed (no fallback).
    relaxation : (2,) ndarray
        Fallback margin s (0 when feasible).
    x_u, x_u_lower, x_u_upper : (2,) ndarray
        Divergent component and (robust) feasibility-region limits, Eq. (21).
    horizon : HorizonData
        The QP data used (restricted bounds, tail).
    solution : (C, 2) ndarray
        The optimal ZMP-velocity sequence.
    events : list of InfeasibilityEvent
        This step's events (also appended to :attr:`ISMPC.events`).
    tick_bound : (2,) bool ndarray
        The ZMP was also bounded at the next control tick (:meth:`ISMPC.axis_qp`).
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
    tick_bound: np.ndarray = field(default_factory=lambda: np.zeros(2, dtype=bool))


@dataclass
class AxisQP:
    """The QP of one axis at t_k, Eqs. (15) and (18), as :meth:`ISMPC.axis_qp` poses it:
    ``min ||u||^2`` s.t. ``a u = b`` and ``lower <= G u <= upper``, with ``u`` the ZMP
    velocities over the control horizon, ``a_i = e^{-i eta delta}``, ``G = delta
    tril(ones)`` (the ZMP displacements from ``x_z^k`` at the samples).

    Attributes
    ----------
    b : float
        Right-hand side of (15), within the region's tolerance moved onto ``[b_min, b_max]``,
        the range of ``a u`` over the box.
    lower, upper : (C,) ndarray
        Eq. (18) minus ``x_z^k`` at ``t_k + i delta`` (the first at the next control tick
        when ``tick_bound``).
    x_u, x_u_lower, x_u_upper : float
        The divergent component (2) and the feasibility region (21).
    box_ok, feasible : bool
        The restricted box is non-empty at every sample (Eq. 17); the QP is feasible.
    """

    b: float
    lower: np.ndarray
    upper: np.ndarray
    x_u: float
    x_u_lower: float
    x_u_upper: float
    b_min: float
    b_max: float
    box_ok: bool
    feasible: bool
    tick_bound: bool


class ISMPC:
    """IS-MPC gait generator with fixed footsteps (constant orientation).

    Parameters
    ----------
    gait : GaitParams
        LIP, timing and horizons.
    plan : FootstepPlan
        Footsteps: the ZMP bounds (5) and the anticipative tail.
    robust : RobustParams or None
        None: nominal IS-MPC (constraints (7) and (5)). Otherwise robust IS-MPC: (15) with
        w_m (if ``robust.robust_stability``) and the restricted ZMP constraint (18).
    solver : str
        ``"daqp"`` (default) or ``"cvxpy"`` (reference).
    restriction : Restriction or None
        Overrides the restriction built from ``robust``.
    tick_constraint : bool
        Also bound the ZMP at the next control tick (:meth:`axis_qp`).
    fallback_margin : (2,) floats or None
        Largest relaxation of the ZMP bounds the fallback may use per axis (m); by default
        the margin to the real sole, ``((sole_length - d)/2, (sole_width - d)/2)``.
    builder : HorizonBuilder or None
        Another controller's horizon data (bounds (5)/(18), tail), shared instead of
        built: for the same ``gait``, ``plan`` and samples R(i delta) (else ParameterError).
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
        # the next tick's ZMP bound, written on the first sample: scaled by delta / dt
        self._tick_ratio = self.mats.delta / gait.control_dt
        self._w1 = float(self.mats.zmp_weights[0])
        # [a; G] transposed: r = x @ rows_t gives (a^T x, G x) for one or both axes
        self._constraint_rows_t = np.ascontiguousarray(
            np.vstack([mats.weights[None, :], mats.integrator]).T)
        self._fast = hasattr(self.backends[0], "solve_rows")
        if fallback_margin is None:
            fallback_margin = ((gait.sole_length - gait.zmp_box) / 2,
                               (gait.sole_width - gait.zmp_box) / 2)
        self._fallback_caps = [float(m) for m in fallback_margin]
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

    def problem_key(self) -> tuple:
        """Two controllers with equal keys, as built, answer the same ticks with the same
        numbers."""
        return (self.gait, id(self.plan), self.use_midrange, self.builder.R.tobytes(),
                self.solver_name, self.tick_constraint, tuple(self._fallback_caps))

    def replay_solver_calls(self, calls: list[tuple[int, np.ndarray, np.ndarray]]) -> None:
        """Repeat recorded calls of the persistent solvers (:attr:`solver_log`).

        The solvers are warm-started, so a solution depends in its last digits (8e-12 on a
        6 s walk) on the solves before it: the replay leaves a controller as built exactly
        as a loop's first ticks left theirs (:class:`~ismpc_edu.sim.simulate.LoopPrefix`).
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

    # ------------------------------------------------------------------ the step
    def step(self, t: float, state: np.ndarray, w_m=(0.0, 0.0)) -> StepOutput:
        """One IS-MPC iteration at t_k = t, as the paper states it.

        For each axis: build the QP of Eqs. (15) and (18) (:meth:`axis_qp`), solve it when
        it is feasible as posed, else apply the declared fallback (module docstring) and
        record an :class:`InfeasibilityEvent`.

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
        state, w = self._checked(state, w_m)
        hz = self.builder.at(t)
        solution = np.zeros((2, self.mats.C))
        feasible, relaxation, tick_bound = [False, False], [0.0, 0.0], [False, False]
        x_u, x_u_lower, x_u_upper = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
        events: list[InfeasibilityEvent] = []
        for j in (0, 1):
            x_c, xdot_c, x_z = state[:, j].tolist()
            qp = self.axis_qp(hz, j, x_c, xdot_c, x_z, w[j])
            x_u[j], x_u_lower[j], x_u_upper[j] = qp.x_u, qp.x_u_lower, qp.x_u_upper
            tick_bound[j] = qp.tick_bound
            if qp.feasible:
                x = self._solve_rows(j, qp.b, qp.lower, qp.upper)
                if x is not None and self._satisfies(x, qp.b, qp.b, qp.lower, qp.upper):
                    solution[j], feasible[j] = x, True
                    continue
            event = self._fallback(t, j, hz, qp, x_z, solution)
            x_u_lower[j], x_u_upper[j] = event.x_u_lower, event.x_u_upper
            relaxation[j] = event.relaxation
            events.append(event)
        self.events.extend(events)
        return StepOutput(zmp_velocity=solution[:, 0].copy(), feasible=np.array(feasible),
                          relaxation=np.array(relaxation), x_u=np.array(x_u),
                          x_u_lower=np.array(x_u_lower), x_u_upper=np.array(x_u_upper),
                          horizon=hz, solution=solution.T, events=events,
                          tick_bound=np.array(tick_bound))

    def axis_qp(self, hz: HorizonData, j: int, x_c: float, xdot_c: float, x_z: float,
                w_m: float) -> AxisQP:
        """The QP of axis ``j`` at t_k: ``min ||u||^2`` over the ZMP velocities ``u`` with

        * the (robust) stability constraint, Eq. (15) (Eq. (7) for nominal IS-MPC)::

              a u = b,   a_i = e^{-i eta delta},
              b = eta / (1 - e^{-eta delta}) (x_u^k - x_z^k + w_m^k / eta^2) - tail

        * the (restricted) ZMP constraint, Eq. (18) (Eq. (5) when R = 0), sampled at
          ``t_k + i delta``: ``lower_i <= delta sum_{l<i} u_l <= upper_i``, the bounds
          taken relative to the current ZMP ``x_z^k``;

        and its feasibility decided exactly: the region (21) (Eq. (8) when R = 0 and
        w_m = 0) is the range of x_u for which ``b`` lies in the range of ``a u`` over the
        box. When the QP is feasible and ``tick_constraint`` is on, the ZMP is also bounded
        at the next control tick if that keeps the QP feasible (:attr:`AxisQP.tick_bound`).
        """
        m = self.mats
        eta, gain, inv_delta = m.eta, m.gain, 1.0 / m.delta
        h = hz.axis(j)
        x_u = x_c + xdot_c / eta  # Eq. (2)
        shift = w_m / eta**2 if self.use_midrange else 0.0
        b = gain * (x_u - x_z + shift) - h.tail  # Eq. (15)
        # the range of a u over the sampled (restricted) box, and the region (21)
        b_min = h.weighted_lower - x_z * inv_delta
        b_max = h.weighted_upper - x_z * inv_delta
        x_u_lower = x_u + (b_min - b) / gain
        x_u_upper = x_u + (b_max - b) / gain
        tol = FEAS_TOL_XU * gain
        feasible = bool(h.box_ok) and b_min - tol <= b <= b_max + tol
        if feasible:
            b = min(max(b, b_min), b_max)  # within the tolerance: onto the attainable range
        lower = hz.lower_by_axis[j] - x_z  # Eq. (18), ZMP displacements from x_z^k
        upper = hz.upper_by_axis[j] - x_z
        tick_bound = False
        if feasible and self.tick_constraint:
            # z_1 = x_z^k + delta u_0 moves for one control period only: its bound at the
            # next tick, scaled by delta / control_dt, unless that empties the region
            lo0, hi0 = h.first_lower - x_z, h.first_upper - x_z
            new_lo = max(lo0, (h.tick_lower - x_z) * self._tick_ratio)
            new_hi = min(hi0, (h.tick_upper - x_z) * self._tick_ratio)
            w1st = self._w1
            if (new_lo <= new_hi and b_min + w1st * (new_lo - lo0) <= b
                    <= b_max + w1st * (new_hi - hi0)):
                lower[0], upper[0] = new_lo, new_hi
                tick_bound = True
        return AxisQP(b=b, lower=lower, upper=upper, x_u=x_u, x_u_lower=x_u_lower,
                      x_u_upper=x_u_upper, b_min=b_min, b_max=b_max, box_ok=bool(h.box_ok),
                      feasible=feasible, tick_bound=tick_bound)

    def _fallback(self, t: float, j: int, hz: HorizonData, qp: AxisQP, x_z: float,
                  solution: np.ndarray) -> InfeasibilityEvent:
        """The declared fallback on axis ``j`` (module docstring): midpoint-shrunk box,
        smallest uniform relaxation ``s`` (capped at the real sole), soft stability
        constraint beyond the cap. Writes the applied solution (zero if even that failed)."""
        reason = "solver failed on a feasible QP" if qp.feasible else ""
        s, soft, reason, (lo_xu, hi_xu) = self._relax(j, qp.b, hz.axis(j), x_z, qp.x_u,
                                                      reason)
        lower = hz.midpoint_lower_by_axis[j] - (x_z + s)
        upper = hz.midpoint_upper_by_axis[j] - (x_z - s)
        x, failure = self._solve_relaxed(j, qp.b, lower, upper, soft)
        if x is not None:
            b_lo, b_hi = (-np.inf, np.inf) if soft else (qp.b, qp.b)
            if self._satisfies(x, b_lo, b_hi, lower, upper):
                solution[j] = x
            else:
                failure = "returned a solution that violates the relaxed bounds"
        if failure is not None:
            solution[j] = 0.0
            reason = _join(reason, f"fallback solver: {failure}; zero ZMP velocity applied")
        return InfeasibilityEvent(t=float(t), axis=AXES[j], reason=reason, x_u=qp.x_u,
                                  x_u_lower=lo_xu, x_u_upper=hi_xu, relaxation=s)

    def _satisfies(self, x: np.ndarray, b_lo: float, b_hi: float, lower: np.ndarray,
                   upper: np.ndarray) -> bool:
        """Independent check of a solver's answer (never apply garbage): ``a x`` in
        ``[b_lo, b_hi]`` and the sampled bounds, within 1e-6."""
        r = x @ self._constraint_rows_t  # (a x, G x)
        lo = np.concatenate(((b_lo,), lower))
        hi = np.concatenate(((b_hi,), upper))
        return float(np.max(np.maximum(lo - r, r - hi))) <= 1e-6

    def _solve_rows(self, j: int, b: float, lower: np.ndarray,
                    upper: np.ndarray) -> np.ndarray | None:
        """Solve ``a u = b``, ``lower <= G u <= upper`` on axis ``j``'s persistent solver;
        None unless the solver reports success."""
        if self.qp_log is not None:
            self.qp_log.append(QPProblem(a=self.mats.weights, b=b, G=self.mats.integrator,
                                         lower=lower.copy(), upper=upper.copy()))
        x, ok = self._call_solver(j, np.concatenate(((b,), lower)),
                                  np.concatenate(((b,), upper)))
        return x if ok else None

    def _solve_relaxed(self, j: int, b: float, lower: np.ndarray, upper: np.ndarray,
                       soft: bool) -> tuple[np.ndarray | None, str | None]:
        """Solve the fallback QP on the relaxed bounds: ``(x, None)`` or ``(None, why)``.
        If ``soft``, ``||u||^2 + 1e6 (a u - b)^2`` is minimised under the bounds only."""
        if not soft:
            x = self._solve_rows(j, b, lower, upper)
            return (x, None) if x is not None else (None, "failed")
        mats = self.mats
        problem = QPProblem(a=mats.weights, b=b, G=mats.integrator, lower=lower.copy(),
                            upper=upper.copy())
        res = self.backends[j].solve_soft(problem, 1e6)
        return (res.x, None) if res.ok else (None, res.status)

    def _relax(self, j: int, b: float, h: AxisHorizon, z0: float, x_u: float,
               reason: str) -> tuple[float, bool, str, tuple[float, float]]:
        """The smallest uniform margin ``s`` that makes the QP on the midpoint-shrunk box
        feasible, capped at ``fallback_margin``; beyond the cap the stability constraint
        is to be softened. Returns ``(s, soft, reason, (x_u^m, x_u^M))``, the region of
        the midpoint-shrunk box."""
        mats = self.mats
        if h.crossed:
            reason = _join(reason, "restricted box empty (Eq. 17 violated)")
        bmin = h.midpoint_weighted_lower - z0 / mats.delta
        bmax = h.midpoint_weighted_upper - z0 / mats.delta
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

    def _checked(self, state: np.ndarray, w_m) -> tuple[np.ndarray, list[float]]:
        """The state as a (3, 2) float array and w_m as two floats ((0, 0) when the
        controller does not use the mid-range), or a ParameterError naming the bad one."""
        state = np.asarray(state, dtype=float)
        if state.shape != (3, 2):
            raise ParameterError(f"state must have shape (3, 2) ((x_c, xdot_c, x_z) x "
                                 f"(x, y)), got {state.shape}")
        if not np.isfinite(state).all():
            raise ParameterError(f"state must be finite (any real numbers), got {state.tolist()}")
        if not self.use_midrange:
            return state, [0.0, 0.0]
        w_arr = np.asarray(w_m, dtype=float)
        if w_arr.shape != (2,) or not math.isfinite(float(w_arr[0] + w_arr[1])):
            raise ParameterError(f"w_m must be two finite numbers (m/s^2, on x and y), "
                                 f"got {w_arr.tolist()}")
        return state, w_arr.tolist()

    def integrate_model(self, state: np.ndarray, zmp_velocity, w_m=(0.0, 0.0)) -> np.ndarray:
        """Propagate the prediction model (16) over one control period with the first
        input (the CoM reference that a kinematic controller tracks, Sect. II-B)."""
        w = np.asarray(w_m, dtype=float) if self.use_midrange else np.zeros(2)
        return self.model.step(state, zmp_velocity, w)


def _join(a: str, b: str) -> str:
    return f"{a}; {b}" if a else b

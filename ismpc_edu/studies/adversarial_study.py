"""Props. 1-2 against the strongest adversary: the exact sufficient condition put to work.

The exact condition (Eq. (A12) of ``docs/theorem_derivation.md``, form ``"exact"`` of
:func:`ismpc_edu.core.feasibility.restriction_slope_bounds`) is proven for the QP as posed
when the MPC is re-solved every delta. Here it is attacked in closed loop:

* :func:`run_adversary` -- one LIP closed loop, MPC re-solved every delta, an
  adversary of :mod:`ismpc_edu.studies.adversaries` choosing the class member interval by
  interval; records x_u, the region's limits, the margin and the *explained noise*
  (below).
* :func:`theorem_cell` / :func:`theorem_sweep` -- a grid over (T_c, T_p, delta,
  Delta^max, proposition) with the three adversaries and r from the exact and the
  printed bound; cells where ``r_min > d/(2 T_c)`` are reported unsatisfiable.
* :func:`bisect_r_min` -- the smallest r the adversary cannot break, found by bisection.

Tolerance (what is noise, what is a violation)
----------------------------------------------
Eq. (A14) of the derivation: with the condition met, the margin at t_{k+1} can fall
below zero only through what the solver returned at t_k -- bound violations ``eps_k``
(DAQP's primal tolerance is 1e-9), the residual ``e_k`` of the equality (15) -- and
through x_u having been outside at t_k by ``c_k`` (the controller then clips the
right-hand side of (15), within ``FEAS_TOL_XU``):
``margin_{k+1} >= -(rho eps_k + e^{eta delta} (|e_k| / g + c_k))`` with ``rho = (1 -
e^{-eta delta}) / (eta delta)`` and ``g`` the gain of (15). That right side, computed
from the residuals *measured* at every step, is the noise allowance; a step is a
**violation** if its margin is below ``-(1e-9 + allowance)``. The float64 rounding of
the margin itself is measured separately (:func:`margin_rounding`).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ismpc_edu.core.disturbances import check_membership
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.lip import DiscreteLIP
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.core.restriction import LinearRestriction, Restriction
from ismpc_edu.studies.adversaries import ADVERSARIES, Adversary, make_adversary

#: The issue's threshold on the margin (m), on top of the measured noise allowance.
MARGIN_TOL = 1e-9

#: Gait of the theorem grid: the paper's, with a 2 s initial double support (so the
#: first QPs are feasible at every T_c of the grid) and the MPC re-solved every delta.
BASE_GAIT = preset("paper").replace(initial_double_support=2.0)


def theorem_gait(control_horizon: float, preview_horizon: float, delta: float,
                 base: GaitParams | None = None) -> GaitParams:
    """The grid's gait: ``base`` (default :data:`BASE_GAIT`) with T_c, T_p, delta and
    ``control_dt = delta`` (the proof's recursion needs the MPC re-solved every delta)."""
    g = base or BASE_GAIT
    return g.replace(delta=delta, control_dt=delta, control_horizon=control_horizon,
                     preview_horizon=preview_horizon)


@dataclass
class AdversaryRun:
    """One closed loop against an adversary (MPC re-solved every delta).

    Attributes
    ----------
    t : (n,) ndarray
        Times t_k (s).
    x_u, lower, upper : (n, 2) ndarray
        x_u and the limits of the region (21) the controller computed at t_k.
    margin : (n, 2) ndarray
        ``min(upper - x_u, x_u - lower)`` (m); negative: x_u outside.
    allowance : (n, 2) ndarray
        Noise allowance of each step, Eq. (A14), from the residuals of the previous
        solution (0 at the first step).
    feasible : (n, 2) bool ndarray
        The QP was feasible as posed (x_u inside within ``FEAS_TOL_XU``, solved, checked).
    w, w_m : (n, 2) ndarray
        The disturbance and its mid-range on each interval.
    eps, eq_res : (n, 2) ndarray
        Largest bound violation of the returned solution and residual of (15) (m, and in
        units of the left side of (15)).
    """

    label: str
    gait: GaitParams
    r: float
    t: np.ndarray
    x_u: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    margin: np.ndarray
    allowance: np.ndarray
    feasible: np.ndarray
    w: np.ndarray
    w_m: np.ndarray
    eps: np.ndarray
    eq_res: np.ndarray
    wall_s: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def min_margin(self) -> float:
        return float(self.margin.min())

    @property
    def infeasible(self) -> int:
        """Steps with an infeasible QP (any axis)."""
        return int((~self.feasible.all(axis=1)).sum())

    @property
    def initially_feasible(self) -> bool:
        """The first QP (t = 0, before the adversary acts) was feasible: the premise of
        Props. 1-2, which say nothing about a run that starts outside the region."""
        return bool(self.feasible[0].all())

    @property
    def breaks(self) -> int:
        """Feasible QP followed by an infeasible one: a failure of recursive feasibility
        (what Props. 1-2 exclude), counted even if the run did not start feasible."""
        ok = self.feasible.all(axis=1)
        return int((ok[:-1] & ~ok[1:]).sum())

    @property
    def violations(self) -> int:
        """Steps whose margin is below ``-(MARGIN_TOL + allowance)`` (any axis)."""
        return int((self.margin < -(MARGIN_TOL + self.allowance)).any(axis=1).sum())

    @property
    def max_allowance(self) -> float:
        return float(self.allowance.max())

    def membership(self) -> bool:
        """Whether the disturbance passes :func:`check_membership` on both axes."""
        dm, d = self.extra["delta_max"], self.gait.delta
        return all(check_membership(self.t, self.w[:, j], dm, d, w_m=self.w_m[:, j]).member
                   for j in (0, 1))

    def plot(self, axis: int = 1, fig=None):
        """x_u against the edges of the region over time (top) and the margin (bottom)."""
        import matplotlib.pyplot as plt

        from ismpc_edu.sim.plots import PROJECTOR_STYLE

        if fig is None:
            with plt.rc_context(PROJECTOR_STYLE):
                fig, (a0, a1) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        else:
            a0, a1 = fig.subplots(2, 1, sharex=True)
        name = "xy"[axis]
        a0.fill_between(self.t, self.lower[:, axis], self.upper[:, axis], color="tab:green",
                        alpha=0.25, label="feasibility region (21)")
        a0.plot(self.t, self.x_u[:, axis], "k-", lw=2, label=f"$x_u$ ({name})")
        a0.set_ylabel("[m]")
        a0.set_title(f"{self.label}: r = {self.r:.4f} m/s")
        a0.legend(loc="upper left")
        a1.plot(self.t, 1e6 * self.margin[:, axis], "b.-", label="margin to the edge")
        a1.axhline(0.0, color="r", lw=1.5)
        a1.set_ylabel("margin [µm]")
        a1.set_xlabel("t [s]")
        a1.set_ylim(min(-5.0, 1e6 * float(self.margin[:, axis].min()) * 1.1), 200.0)
        a1.legend(loc="upper right")
        fig.tight_layout()
        return fig

    def summary(self) -> dict[str, Any]:
        return {"label": self.label, "r": self.r, "min_margin": self.min_margin,
                "infeasible": self.infeasible, "violations": self.violations,
                "initially_feasible": self.initially_feasible, "breaks": self.breaks,
                "max_allowance": self.max_allowance, "steps": int(self.t.size),
                "member": self.membership(), "wall_s": self.wall_s}


def _residuals(ctrl: ISMPC, out, state: np.ndarray, w_m: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Largest bound violation ``eps`` (m) and |residual of (15)| of the solution the
    controller returned, against the QP as posed (right-hand side clipped to the region
    as the controller does)."""
    m = ctrl.mats
    hz = out.horizon
    z0 = state[2]
    x = out.solution  # (C, 2)
    disp = m.integrator @ x
    eps = np.maximum(np.maximum(hz.lower - z0 - disp, disp - (hz.upper - z0)), 0.0).max(axis=0)
    shift = w_m if ctrl.use_midrange else np.zeros(2)
    b = -hz.tail + m.gain * (out.x_u - z0 + shift / m.eta**2)
    b_min = m.zmp_weights @ hz.lower - z0 / m.delta
    b_max = m.zmp_weights @ hz.upper - z0 / m.delta
    b = np.clip(b, b_min, b_max)
    return eps, np.abs(m.weights @ x - b)


def run_adversary(gait: GaitParams, r: float | Restriction, adversary: Adversary,
                  duration: float = 6.0,
                  plan: FootstepPlan | None = None, proposition: int | None = None,
                  label: str = "") -> AdversaryRun:
    """LIP closed loop, MPC re-solved every delta, against ``adversary``.

    ``r`` is the slope of the linear restriction (19), or any :class:`Restriction`.
    At each t_k: the controller gets the state and ``w_m^k`` (the oracle mid-range the
    propositions assume), the adversary then chooses ``Delta w^k`` and ``w_m^{k+1}``
    (knowing the input just computed), the plant integrates (9) exactly over delta.

    Raises
    ------
    ParameterError
        If ``gait.control_dt != gait.delta`` (the recursion of the proof, and so the
        condition, needs the MPC re-solved every delta; for a faster controller run a
        :class:`~ismpc_edu.studies.adversaries.FootstepBangBang` through
        :func:`ismpc_edu.sim.simulate.simulate_lip`).
    """
    if abs(gait.control_dt - gait.delta) > 1e-12:
        raise ParameterError(f"control_dt must equal delta={gait.delta:g} s for an "
                             f"adversarial run (the proof's recursion), got {gait.control_dt!r}")
    if abs(adversary.delta - gait.delta) > 1e-12:
        raise ParameterError(f"adversary.delta must equal delta={gait.delta:g} s, "
                             f"got {adversary.delta!r}")
    plan = plan or FootstepPlan.generate(gait)
    prop = proposition or adversary.proposition
    restriction = r if isinstance(r, Restriction) else LinearRestriction(float(r))
    r = float(getattr(restriction, "r", math.nan))
    ctrl = ISMPC(gait, plan, RobustParams(delta_max=adversary.delta_max, proposition=prop),
                 restriction=restriction)
    model = DiscreteLIP.build(gait.eta, gait.delta)
    adversary.reset()
    n = int(round(duration / gait.delta))
    c0 = plan.zmp_centre(0.0)
    state = np.array([c0, [0.0, 0.0], c0])
    keys = ("x_u", "lower", "upper", "w", "w_m", "eps", "eq_res", "zmp")
    rec = {k: np.zeros((n, 2)) for k in keys}
    feasible = np.ones((n, 2), dtype=bool)
    eta, delta = gait.eta, gait.delta
    rho = (1 - math.exp(-eta * delta)) / (eta * delta)
    growth = math.exp(eta * delta)
    gain = ctrl.mats.gain
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k in range(n):
            t = k * delta
            w_m = adversary.current_midrange()
            out = ctrl.step(t, state, w_m)
            rec["x_u"][k], rec["lower"][k], rec["upper"][k] = out.x_u, out.x_u_lower, out.x_u_upper
            rec["zmp"][k] = state[2]
            feasible[k] = out.feasible
            # residuals only where the QP was solved as posed: after a fallback the
            # solution leaves the posed box on purpose, that is a violation, not noise
            eps, eq = _residuals(ctrl, out, state, w_m)
            rec["eps"][k], rec["eq_res"][k] = (np.where(out.feasible, eps, 0.0),
                                               np.where(out.feasible, eq, 0.0))
            dw, w_m_next = adversary.decide(t, state, w_m, out, ctrl, model)
            adversary.commit(dw, w_m_next)
            rec["w"][k], rec["w_m"][k] = w_m + dw, w_m
            state = model.step(state, out.zmp_velocity, w_m + dw)
            if max(abs(state[0] + state[1] / eta - state[2])) > 10 * gait.divergence_threshold:
                n = k + 1  # the CoM has run away: stop (as simulate_lip does)
                break
    rec = {key: v[:n] for key, v in rec.items()}
    feasible = feasible[:n]
    margin = np.minimum(rec["upper"] - rec["x_u"], rec["x_u"] - rec["lower"])
    allowance = noise_allowance(margin, rec["eps"], rec["eq_res"], rho, growth, gain)
    return AdversaryRun(label=label or adversary.label, gait=gait, r=float(r),
                        t=delta * np.arange(n),
                        x_u=rec["x_u"], lower=rec["lower"], upper=rec["upper"], margin=margin,
                        allowance=allowance, feasible=feasible, w=rec["w"], w_m=rec["w_m"],
                        eps=rec["eps"], eq_res=rec["eq_res"], wall_s=time.perf_counter() - t0,
                        extra={"delta_max": adversary.delta_max, "proposition": prop,
                               "zmp": rec["zmp"], "restriction": restriction})


def noise_allowance(margin: np.ndarray, eps: np.ndarray, eq_res: np.ndarray, rho: float,
                    growth: float, gain: float) -> np.ndarray:
    """Noise envelope of Eq. (A14), step by step, (n, 2):

    ``N_k = rho eps_{k-1} + e^{eta delta} (|e_{k-1}| / g + min(max(-m_{k-1}, 0), N_{k-1}))``

    with ``N_0 = 0``: the deficit the solver's residuals at the previous step can cause,
    plus the previous deficit *as far as it was itself noise* (the controller clips it
    and x_u outside the region grows by ``e^{eta delta}`` per delta). A violation at k-1
    (deficit above ``MARGIN_TOL + N_{k-1}``) is not carried over: it cannot excuse the
    next one.
    """
    n = margin.shape[0]
    out = np.zeros_like(margin)
    for k in range(1, n):
        deficit = np.maximum(-margin[k - 1], 0.0)
        explained = deficit <= MARGIN_TOL + out[k - 1]
        carried = np.where(explained, np.minimum(deficit, out[k - 1]), 0.0)
        out[k] = rho * eps[k - 1] + growth * (eq_res[k - 1] / gain + carried)
    return out


def margin_rounding(run: AdversaryRun) -> float:
    """Largest difference between the float64 margins of ``run`` and the same margins
    recomputed in extended precision (``np.longdouble``) from the recorded x_u and the
    region's inputs: the rounding of the margin itself (m)."""
    g = run.gait
    plan = FootstepPlan.generate(g)
    ctrl = ISMPC(g, plan, None, restriction=run.extra["restriction"])
    m = ctrl.mats
    ld = np.longdouble
    eta = ld(m.eta)
    a = np.exp(-eta * ld(m.delta))
    gain = eta / (1 - a)
    i = np.arange(1, m.C + 1)
    zw = np.where(i < m.C, a ** (i - 1) - a ** i, a ** (m.C - 1)) / ld(m.delta)
    worst = 0.0
    x_u = run.x_u.astype(ld)
    shift = run.w_m.astype(ld) / eta**2
    zmp = run.extra["zmp"].astype(ld)
    for k, t in enumerate(run.t):
        hz = ctrl.builder.at(float(t))
        z0, tail = zmp[k], hz.tail.astype(ld)
        up = z0 + (zw @ hz.upper.astype(ld) - z0 / ld(m.delta) + tail) / gain - shift[k]
        lo = z0 + (zw @ hz.lower.astype(ld) - z0 / ld(m.delta) + tail) / gain - shift[k]
        exact = np.minimum(up - x_u[k], x_u[k] - lo)
        worst = max(worst, float(np.abs(exact - run.margin[k].astype(ld)).max()))
    return worst


# --------------------------------------------------------------------------- the grid


@dataclass(frozen=True)
class CellSpec:
    """One cell of the theorem grid."""

    control_horizon: float
    preview_horizon: float
    delta: float
    delta_max: float
    proposition: int


@dataclass
class CellResult:
    """Outcome of one cell: bounds, and per (form, adversary) the worst run's numbers."""

    spec: CellSpec
    r_exact: float
    r_paper: float
    r_max: float
    satisfiable: bool
    beta_per_r: float = math.nan
    runs: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def initially_feasible(self) -> bool:
        """Every run with the exact r started with a feasible QP (the premise)."""
        return all(v["initially_feasible"] for k, v in self.runs.items()
                   if k.startswith("exact/"))

    @property
    def deficit_per_step(self) -> float:
        """What the printed r loses per delta on the edge against the exact one (A6):
        ``(r_exact - r_paper) beta_per_r_exact`` (m)."""
        return (self.r_exact - self.r_paper) * self.beta_per_r

    @property
    def differs(self) -> bool:
        """The printed r is below the exact one by more than the threshold and the noise
        can hide: the deficit per step exceeds ``MARGIN_TOL`` plus the largest noise
        allowance measured in the cell."""
        noise = max((v["max_allowance"] for v in self.runs.values()), default=0.0)
        return self.deficit_per_step > MARGIN_TOL + noise

    def as_row(self) -> dict[str, Any]:
        row = asdict(self.spec)
        row.update({"r_exact": self.r_exact, "r_paper": self.r_paper, "r_max": self.r_max,
                    "satisfiable": self.satisfiable,
                    "deficit_per_step": self.deficit_per_step if self.satisfiable else None})
        for key, v in self.runs.items():
            for name in ("min_margin", "infeasible", "violations", "max_allowance", "member",
                         "rounding", "initially_feasible", "breaks"):
                row[f"{key}:{name}"] = v[name]
        return row


def theorem_cell(spec: CellSpec, adversaries: Sequence[str] = ADVERSARIES,
                 forms: Sequence[str] = ("exact", "paper"), duration: float = 6.0,
                 seed: int = 0, lookahead: int = 3, start: float = 0.5) -> CellResult:
    """Run the adversaries against r from each form of the bound, in one cell.

    Unsatisfiable cells (``r_min^exact > d / (2 T_c)``) are not run (the theorem says
    nothing there); ``runs`` is then empty.
    """
    g = theorem_gait(spec.control_horizon, spec.preview_horizon, spec.delta)
    plan = FootstepPlan.generate(g)
    v = float(plan.max_centre_speed().max())
    be = restriction_slope_bounds(g, spec.delta_max, spec.proposition, v, form="exact")
    bp = restriction_slope_bounds(g, spec.delta_max, spec.proposition, v, form="paper")
    res = CellResult(spec, be.r_min, bp.r_min, be.r_max, be.satisfiable, be.beta_per_r)
    if not be.satisfiable:
        return res
    r_of = {"exact": be.r_min, "paper": bp.r_min}
    for form in forms:
        for kind in adversaries:
            kw = {"lookahead": lookahead} if kind == "receding" else {}
            if kind == "footstep":
                kw = {"duration": duration + 1.0}
            adv = make_adversary(kind, plan, spec.delta_max, spec.delta, spec.proposition,
                                 seed=seed, start=start, **kw)
            run = run_adversary(g, r_of[form], adv, duration, plan=plan)
            res.runs[f"{form}/{kind}"] = run.summary()
            res.runs[f"{form}/{kind}"]["rounding"] = margin_rounding(run)
    return res


#: The full grid of the issue (the CLI's ``ismpc-edu theorem``).
FULL_GRID = {
    "control_horizon": (0.1, 0.2, 0.3, 0.4),
    "preview_horizon": (1.0, 2.0, 3.0),
    "delta": (0.02, 0.05, 0.1),
    "delta_max": (0.02, 0.05, 0.1, 0.28),
    "proposition": (1, 2),
}


def grid_cells(grid: dict[str, Sequence] | None = None) -> list[CellSpec]:
    """All cells of ``grid`` (default :data:`FULL_GRID`) whose T_c and T_p are integer
    multiples of delta."""
    grid = grid or FULL_GRID
    cells = []
    for tc in grid["control_horizon"]:
        for tp in grid["preview_horizon"]:
            for d in grid["delta"]:
                if any(abs(x / d - round(x / d)) > 1e-9 for x in (tc, tp)):
                    continue
                for dm in grid["delta_max"]:
                    for p in grid["proposition"]:
                        cells.append(CellSpec(float(tc), float(tp), float(d), float(dm), int(p)))
    return cells


def theorem_sweep(cells: Sequence[CellSpec] | None = None, progress: Any = None,
                  **kw: Any) -> list[CellResult]:
    """:func:`theorem_cell` over ``cells`` (default the full grid)."""
    cells = list(cells) if cells is not None else grid_cells()
    out = []
    for i, c in enumerate(cells):
        out.append(theorem_cell(c, **kw))
        if progress is not None:
            progress(i + 1, len(cells))
    return out


def sweep_verdict(results: Sequence[CellResult]) -> dict[str, Any]:
    """Counts over a sweep: satisfiable cells; among them those whose first QP is
    infeasible with the exact r (``not_initially_feasible``: the premise fails, only
    feasible -> infeasible transitions count against the theorem there); exact-r runs
    that fail (an infeasible QP or a violation, or in those cells a transition);
    printed-r cells broken by at least one adversary; smallest margins."""
    sat = [c for c in results if c.satisfiable and c.initially_feasible]
    premise = [c for c in results if c.satisfiable and not c.initially_feasible]
    exact_bad = sum(v["breaks"] > 0 for c in premise for k, v in c.runs.items()
                    if k.startswith("exact/"))
    paper_broken, paper_cells = 0, 0
    worst_exact, worst_allow, worst_round, worst_paper = math.inf, 0.0, 0.0, -math.inf
    for c in sat:
        for key, v in c.runs.items():
            if key.startswith("exact/"):
                worst_round = max(worst_round, v.get("rounding", 0.0))
                exact_bad += int(v["infeasible"] > 0 or v["violations"] > 0)
                worst_exact = min(worst_exact, v["min_margin"])
                worst_allow = max(worst_allow, v["max_allowance"])
        paper = [v for key, v in c.runs.items() if key.startswith("paper/")]
        if paper and c.differs:
            paper_cells += 1
            paper_broken += int(any(v["violations"] > 0 for v in paper))
            # the least deep break of the printed r in the cell (by its best adversary)
            worst_paper = max(worst_paper, min(v["min_margin"] for v in paper))
    return {"cells": len(results), "satisfiable": len(sat) + len(premise),
            "unsatisfiable": len(results) - len(sat) - len(premise),
            "not_initially_feasible": len(premise), "exact_runs_failing": exact_bad,
            "exact_min_margin": worst_exact, "max_allowance": worst_allow,
            "max_rounding": worst_round, "paper_cells": paper_cells,
            "paper_cells_broken": paper_broken, "paper_shallowest_break": worst_paper}


def grid_rows(results: Sequence[CellResult]) -> list[dict[str, Any]]:
    """One row per cell: its parameters, both slopes, and per (form, adversary) the
    smallest margin over the run (m) with the infeasible QPs in brackets (the details
    behind :func:`grid_summary`)."""
    rows = []
    for c in results:
        row: dict[str, Any] = {
            "T_c": c.spec.control_horizon, "T_p": c.spec.preview_horizon,
            "delta": c.spec.delta, "Delta^max": c.spec.delta_max,
            "Prop.": c.spec.proposition, "r printed": c.r_paper, "r exact": c.r_exact,
            "satisfiable": c.satisfiable}
        for key, v in c.runs.items():
            row[key] = f"{v['min_margin']:.1e} ({v['infeasible']})"
        rows.append(row)
    return rows


def grid_summary(results: Sequence[CellResult]) -> list[dict[str, Any]]:
    """The grid in a few rows: per proposition and form of r, the cells run (satisfiable
    ones), the adversary runs, how many of them broke the margin (a violation) or met an
    infeasible QP, and the smallest margin (m)."""
    rows = []
    for prop in sorted({c.spec.proposition for c in results}):
        cells = [c for c in results if c.spec.proposition == prop]
        sat = [c for c in cells if c.satisfiable]
        for form, label in (("paper", "printed (22)/(23)"), ("exact", "exact (A12)")):
            runs = [v for c in sat for k, v in c.runs.items() if k.startswith(f"{form}/")]
            margins = [v["min_margin"] for v in runs]
            rows.append({
                "Prop.": prop, "r from": label, "cells": len(cells),
                "satisfiable": len(sat), "adversary runs": len(runs),
                "runs breaking the margin": sum(int(v["violations"] > 0) for v in runs),
                "runs with an infeasible QP": sum(int(v["infeasible"] > 0) for v in runs),
                "smallest margin [m]": f"{min(margins):.1e}" if margins else "—"})
    return rows


def bisect_r_min(gait: GaitParams, delta_max: float, proposition: int,
                 adversary: str = "greedy", duration: float = 4.0, iterations: int = 12,
                 r_low: float = 0.0, r_high: float | None = None, seed: int = 0) -> float:
    """Smallest r (to ``(r_high - r_low) / 2^iterations``) that ``adversary`` cannot
    break (no violation in a run of ``duration``), by bisection. Default ``r_high``:
    twice the exact bound."""
    plan = FootstepPlan.generate(gait)
    if r_high is None:
        r_high = 2 * restriction_slope_bounds(gait, delta_max, proposition,
                                              form="exact").r_min
    lo, hi = r_low, r_high
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        adv = make_adversary(adversary, plan, delta_max, gait.delta, proposition, seed=seed)
        run = run_adversary(gait, mid, adv, duration, plan=plan)
        if run.violations > 0:
            lo = mid
        else:
            hi = mid
    return hi


# --------------------------------------------------------------------------- control rate


def control_rate_study(duration: float = 8.0, seeds: Sequence[int] = (0, 1, 2)
                       ) -> list[dict[str, Any]]:
    """What happens at 100 Hz on the 0.05 s grid, where no condition is proven
    (``docs/theorem_derivation.md``, last section): infeasible ticks with r from (A12)
    against the footstep-timed bang-bang, and undisturbed with r = 0 and r from (A12).
    T_c = 0.2 s, T_p = 2 s (a cell where (A12) is satisfiable)."""
    from ismpc_edu.core.disturbances import Disturbance
    from ismpc_edu.sim.simulate import LoopOptions, simulate_lip
    from ismpc_edu.studies.adversaries import FootstepBangBang

    g = theorem_gait(0.2, 2.0, 0.05).replace(control_dt=0.01)
    plan = FootstepPlan.generate(g)
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for dm, prop in ((0.0, 2), (0.05, 2), (0.28, 2), (0.05, 1)):
            r_exact = restriction_slope_bounds(g, dm, prop, form="exact").r_min
            for r in ((0.0, r_exact) if dm == 0 else (r_exact,)):
                bad = []
                for seed in (seeds if dm > 0 else (0,)):
                    dist = (FootstepBangBang(delta_max=dm, delta=g.delta, proposition=prop,
                                             plan=plan, seed=seed, duration=duration + 1)
                            if dm > 0 else Disturbance())
                    ctrl = ISMPC(g, plan, RobustParams(delta_max=dm, r=r, proposition=prop),
                                 restriction=LinearRestriction(r))
                    res = simulate_lip(g, ctrl, dist, LoopOptions(duration=duration,
                                                                  midrange_source="oracle"))
                    bad.append(int((~res.feasible.all(axis=1)).sum()))
                rows.append({"delta_max": dm, "proposition": prop, "r": r,
                             "control_dt": g.control_dt, "runs": len(bad),
                             "infeasible_ticks": bad, "ticks_per_run": int(duration / 0.01)})
    return rows


# --------------------------------------------------------------------------- CLI

#: Cells of the CI test and of ``ismpc-edu theorem --quick``: every delta, both
#: propositions, T_p from 1 to 3 s, T_c from 0.1 to 0.4 s.
QUICK_CELLS = (
    CellSpec(0.2, 1.0, 0.05, 0.05, 2), CellSpec(0.2, 2.0, 0.05, 0.05, 1),
    CellSpec(0.4, 1.0, 0.1, 0.02, 1), CellSpec(0.4, 3.0, 0.02, 0.02, 2),
    CellSpec(0.1, 1.0, 0.02, 0.1, 2), CellSpec(0.3, 2.0, 0.1, 0.05, 2),
    CellSpec(0.2, 3.0, 0.02, 0.02, 1), CellSpec(0.4, 2.0, 0.05, 0.28, 1),
)

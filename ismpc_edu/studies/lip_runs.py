"""LIP runs behind notebooks 03-06: one run with a given r, sweeps of Props. 1-2, the drift.

Everything here is plain library code (the notebooks only explain and call it):

* :func:`run_lip` -- one LIP closed loop with a given restriction slope ``r`` (or kind),
  Delta^max and disturbance; returns the :class:`~ismpc_edu.sim.result.SimulationResult`.
* :func:`infeasibility_sweep` -- Props. 1-2 put to the test: many runs over a grid of
  (Delta^max, r) with random and worst-case class members, counting infeasible QPs,
  classified as below / at / above the bound ``r_min`` of Eq. (22) or (23).
* :func:`nominal_drift_time`, :func:`nominal_drift` -- why nominal IS-MPC falls under a
  constant push, and how soon: the time to its first infeasible QP predicted from
  Eq. (10), against the LIP closed loop (notebook 03, exercise 3.3).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ismpc_edu.core.disturbances import Disturbance
from ismpc_edu.core.exceptions import ParameterError, check_range
from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.sim.scenario_disturbances import MidrangeDisturbance
from ismpc_edu.sim.simulate import LoopOptions, simulate_lip


def robust_params(delta_max: float, r: float | None, restriction: str = "linear",
                  proposition: int = 1, **kw: Any) -> RobustParams:
    """RobustParams for a restriction kind; ``r=None`` takes Prop. 1/2's ``r_min``."""
    return RobustParams(delta_max=delta_max, restriction=restriction, r=r,
                        proposition=proposition, **kw)


def run_lip(
    gait: GaitParams,
    disturbance: Disturbance,
    robust: RobustParams | None,
    duration: float = 10.0,
    plan: FootstepPlan | None = None,
    midrange_source: str = "oracle",
    label: str = "",
) -> SimulationResult:
    """One LIP closed loop: robust IS-MPC (``robust`` given) or nominal (``None``).

    The mid-range comes from the disturbance (``"oracle"``: the paper's assumption that
    w_m^k is known), from the observer, or is zero.
    """
    plan = plan or FootstepPlan.generate(gait)
    ctrl = ISMPC(gait, plan, robust)
    res = simulate_lip(gait, ctrl, disturbance,
                       LoopOptions(duration=duration, midrange_source=midrange_source),
                       label=label or ("robust" if robust is not None else "nominal"))
    res.extra.update({"restriction": ctrl.restriction.name,
                      "r": getattr(ctrl.restriction, "r", None),
                      "delta_max": robust.delta_max if robust is not None else 0.0,
                      "disturbance": disturbance.label})
    return res


# --------------------------------------------------------------------------- sweep

#: Relative tolerance used to call a slope "at" the bound: ``|r / r_min - 1| <= AT_TOL``.
AT_TOL = 0.05


@dataclass
class SweepResult:
    """Outcome of :func:`infeasibility_sweep`.

    Attributes
    ----------
    delta_max : (n_d,) ndarray
        Range amplitudes Delta^max tried (m/s^2).
    r : (n_d, n_r) ndarray
        Slopes tried for each Delta^max (m/s): ``r_factors * r_min`` capped at ``r_max``
        when ``relative``, else the same absolute grid for every row.
    r_min : (n_d,) ndarray
        Left side of (22) (``proposition=1``) or (23) (``proposition=2``).
    r_max : float
        ``d / (2 T_c)``, Eq. (20).
    kinds : tuple of str
        Disturbance kinds: ``"random"`` and/or ``"worst"``.
    infeasible : (n_kinds, n_d, n_r, n_seeds) int ndarray
        Controller ticks with an infeasible QP (any axis), per run.
    ticks : (n_kinds, n_d, n_r, n_seeds) int ndarray
        Ticks simulated per run.
    stable : (n_kinds, n_d, n_r, n_seeds) bool ndarray
        Internal stability (``|x_u - x_z|`` bounded) of each run.
    initially_feasible : (n_kinds, n_d, n_r, n_seeds) bool ndarray
        Whether the first QP of the run was feasible. Props. 1-2 are statements of
        *recursive* feasibility: they say nothing about a run whose first QP is
        infeasible.
    breaks : (n_kinds, n_d, n_r, n_seeds) int ndarray
        Number of feasible -> infeasible transitions (a feasible QP at one tick followed
        by an infeasible one at the next): each is a failure of recursive feasibility.
    proposition : int
        Which bound ``r_min`` is.
    wall_s : float
        Total wall time (s).
    """

    delta_max: np.ndarray
    r: np.ndarray
    r_min: np.ndarray
    r_max: float
    kinds: tuple[str, ...]
    infeasible: np.ndarray
    ticks: np.ndarray
    stable: np.ndarray
    initially_feasible: np.ndarray
    breaks: np.ndarray
    proposition: int
    seeds: tuple[int, ...]
    midrange: float = 0.0
    form: str = "paper"
    wall_s: float = 0.0

    @property
    def n_runs(self) -> int:
        return int(self.infeasible.size)

    def position(self) -> np.ndarray:
        """``(n_d, n_r)`` array of ``"below"``, ``"at"`` or ``"above"`` r_min
        (``"at"``: within :data:`AT_TOL` relative)."""
        rel = self.r / self.r_min[:, None]
        out = np.where(rel < 1 - AT_TOL, "below", np.where(rel > 1 + AT_TOL, "above", "at"))
        return out

    def within_20(self) -> np.ndarray:
        """``(n_d, n_r)`` bool: the slope respects Eq. (20), ``r <= d / (2 T_c)``."""
        return self.r <= self.r_max * (1 + 1e-12)

    def guaranteed(self) -> np.ndarray:
        """``(n_d, n_r)`` bool: Prop. 1/2 guarantees recursive feasibility there
        (``r_min <= r <= r_max``)."""
        return (self.r >= self.r_min[:, None] * (1 - 1e-12)) & self.within_20()

    def table(self) -> list[dict[str, Any]]:
        """Counts per kind and position (below / at / above r_min) and Eq. (20).

        Each row: kind, position, respects (20), runs, runs with >= 1 infeasible QP,
        runs whose first QP was infeasible, runs with a feasible -> infeasible transition
        (recursive feasibility lost), infeasible ticks, ticks, runs internally stable.
        """
        rows = []
        pos = self.position()
        ok20 = self.within_20()
        for ki, kind in enumerate(self.kinds):
            for p in ("below", "at", "above"):
                for within in (True, False):
                    sel = (pos == p) & (ok20 == within)
                    if not sel.any():
                        continue
                    inf = self.infeasible[ki][sel]  # (n_sel, n_seeds)
                    rows.append({
                        "kind": kind, "position": p, "respects_20": within,
                        "runs": int(inf.size), "runs_infeasible": int((inf > 0).sum()),
                        "runs_initially_infeasible": int((~self.initially_feasible[ki][sel])
                                                         .sum()),
                        "runs_losing_feasibility": int((self.breaks[ki][sel] > 0).sum()),
                        "infeasible_ticks": int(inf.sum()),
                        "ticks": int(self.ticks[ki][sel].sum()),
                        "runs_stable": int(self.stable[ki][sel].sum()),
                    })
        return rows

    def counterexamples(self) -> list[dict[str, Any]]:
        """Runs where the guarantee holds (``r_min <= r <= r_max``), the first QP was
        feasible, and yet a feasible QP was followed by an infeasible one: a failure of
        the sufficient condition for the QP as implemented."""
        out = []
        g = self.guaranteed()
        for ki, kind in enumerate(self.kinds):
            for i, j in zip(*np.nonzero(g), strict=True):
                for s, seed in enumerate(self.seeds):
                    n = int(self.breaks[ki, i, j, s])
                    if n > 0 and self.initially_feasible[ki, i, j, s]:
                        out.append({"kind": kind, "delta_max": float(self.delta_max[i]),
                                    "r": float(self.r[i, j]), "seed": seed,
                                    "transitions": n,
                                    "infeasible_ticks": int(self.infeasible[ki, i, j, s])})
        return out

    def fraction_infeasible(self, kind: str) -> np.ndarray:
        """``(n_d, n_r)`` fraction of runs of ``kind`` with at least one infeasible QP."""
        ki = self.kinds.index(kind)
        return (self.infeasible[ki] > 0).mean(axis=-1)

    def plot(self, kind: str | None = None, fig=None, ax=None):
        """Map of the fraction of runs with an infeasible QP over (Delta^max, r), with the
        bound r_min of (22)/(23) and r_max of (20) drawn on top."""
        import matplotlib.pyplot as plt

        from ismpc_edu.sim.plots import PROJECTOR_STYLE

        kinds = [kind] if kind else list(self.kinds)
        if ax is None:
            with plt.rc_context(PROJECTOR_STYLE):
                fig, axes = plt.subplots(1, len(kinds), figsize=(6.5 * len(kinds), 5),
                                         squeeze=False)
            axes = axes[0]
        else:
            axes = np.atleast_1d(ax)
            fig = axes[0].figure
        for a, k in zip(axes, kinds, strict=True):
            frac = self.fraction_infeasible(k)
            dm = np.repeat(self.delta_max[:, None], self.r.shape[1], axis=1)
            sc = a.scatter(dm.ravel(), self.r.ravel(), c=frac.ravel(), cmap="RdYlGn_r",
                           vmin=0, vmax=1, s=120, edgecolors="k")
            a.plot(self.delta_max, self.r_min, "b-", lw=2,
                   label=f"$r_{{min}}$, Eq. ({22 if self.proposition == 1 else 23}), "
                         f"{self.form} form")
            a.axhline(self.r_max, color="k", ls="--", lw=2, label="$r_{max}=d/(2T_c)$ (20)")
            a.set_xlabel(r"$\Delta^{max}$ [m/s$^2$]")
            a.set_ylabel("r [m/s]")
            a.set_title(f"{k} class members: runs with an infeasible QP")
            a.legend(loc="upper left")
            fig.colorbar(sc, ax=a, label="fraction of runs")
        fig.tight_layout()
        return fig


def infeasibility_sweep(
    gait: GaitParams | None = None,
    delta_max: Sequence[float] = (0.01, 0.02, 0.04, 0.08),
    r_factors: Sequence[float] = (0.0, 0.5, 1.0, 1.5),
    *,
    r_values: Sequence[float] | None = None,
    kinds: Sequence[str] = ("random", "worst"),
    seeds: Sequence[int] = (0, 1),
    proposition: int = 1,
    duration: float = 8.0,
    midrange: float = 0.0,
    start: float = 0.0,
    cap_at_r_max: bool = False,
    form: str = "paper",
    progress: Any = None,
) -> SweepResult:
    """Props. 1-2 put to the test on the LIP: count infeasible QPs over a grid.

    For each Delta^max, the slopes are ``r_factors * r_min`` (``r_min`` from (22) for
    ``proposition=1``, (23) for 2), optionally capped at ``r_max = d/(2 T_c)``; or the
    absolute ``r_values`` for every Delta^max. Each (Delta^max, r, kind, seed) is one
    closed loop of ``duration`` seconds on the lateral axis with a
    :class:`MidrangeDisturbance` (``varying`` mid-range for Prop. 1, constant for Prop.
    2; ``kind="worst"`` is the bang-bang member) whose mid-range the controller knows.
    The disturbance acts from ``start`` (default: from the first QP on, so that with
    ``proposition=2`` the mid-range really is constant over the whole run, as Prop. 2
    assumes; its constant part ``midrange`` is present from ``start``).

    Parameters
    ----------
    form : {"paper", "exact"}
        Which form of the bound gives ``r_min``: as printed in (22)/(23), or the exact
        one for the QP as posed (Eq. (A12) of ``docs/theorem_derivation.md``; the
        adversarial test of it is :mod:`ismpc_edu.studies.adversarial_study`).
    progress : callable, optional
        Called as ``progress(done, total)`` after each run (e.g. to move a progress bar).
    """
    gait = gait or preset("paper")
    for k in kinds:
        if k not in ("random", "worst"):
            raise ParameterError(f"kinds must be 'random' or 'worst', got {k!r}")
    dm = np.asarray(delta_max, dtype=float)
    plan = FootstepPlan.generate(gait)
    v_max = float(plan.max_centre_speed().max())
    r_min = np.array([restriction_slope_bounds(gait, float(d), proposition, v_max,
                                               form=form).r_min for d in dm])
    r_max = gait.zmp_box / (2 * gait.control_horizon)
    if r_values is not None:
        r = np.tile(np.asarray(r_values, dtype=float), (dm.size, 1))
    else:
        r = r_min[:, None] * np.asarray(r_factors, dtype=float)[None, :]
        if cap_at_r_max:
            r = np.minimum(r, r_max)
    shape = (len(kinds), dm.size, r.shape[1], len(seeds))
    infeasible = np.zeros(shape, dtype=int)
    ticks = np.zeros(shape, dtype=int)
    stable = np.zeros(shape, dtype=bool)
    first_ok = np.zeros(shape, dtype=bool)
    breaks = np.zeros(shape, dtype=int)
    total = int(np.prod(shape))
    done = 0
    t0 = time.perf_counter()
    for ki, kind in enumerate(kinds):
        for i, d in enumerate(dm):
            for j in range(r.shape[1]):
                rp = RobustParams(delta_max=float(d), restriction="linear", r=float(r[i, j]),
                                  proposition=proposition)
                for s, seed in enumerate(seeds):
                    dist = MidrangeDisturbance(
                        w_m=midrange, delta_max=float(d), delta=gait.delta, axis=1,
                        start=start, onset="step", worst_case=kind == "worst",
                        varying=proposition == 1, seed=int(seed), duration=duration + 1)
                    res = run_lip(gait, dist, rp, duration=duration, plan=plan)
                    ok = res.feasible.all(axis=1)
                    infeasible[ki, i, j, s] = int((~ok).sum())
                    ticks[ki, i, j, s] = res.t.size
                    stable[ki, i, j, s] = res.summary()["internally_stable"]
                    first_ok[ki, i, j, s] = bool(ok[0]) if ok.size else False
                    breaks[ki, i, j, s] = int((ok[:-1] & ~ok[1:]).sum())
                    done += 1
                    if progress is not None:
                        progress(done, total)
    return SweepResult(delta_max=dm, r=r, r_min=r_min, r_max=r_max, kinds=tuple(kinds),
                       infeasible=infeasible, ticks=ticks, stable=stable,
                       initially_feasible=first_ok, breaks=breaks,
                       proposition=proposition, seeds=tuple(int(s) for s in seeds),
                       midrange=float(midrange), form=form, wall_s=time.perf_counter() - t0)


# ------------------------------------------------------------- nominal drift (nb 03)
def nominal_drift_time(w: float, eta: float, zmp_box: float) -> float:
    """Time (s) from the onset of a constant push ``w`` to nominal IS-MPC's first
    infeasible QP, to first order, from Eq. (10).

    Nominal IS-MPC (7) takes ``w = 0``: the ZMP it plans is the one of the unpushed walk,
    and (10) with that ZMP moves ``x_u`` away from the unpushed run by
    ``w / eta^2 (e^{eta t} - 1)``. The ZMP can follow at most across the whole box (its
    width ``d``); once the deviation exceeds ``d`` no ZMP in the box bounds ``x_u`` and
    the QP of (7) is infeasible: ``t = ln(1 + eta^2 d / w) / eta``.

    Parameters
    ----------
    w : float
        Constant push (m/s^2), > 0.
    eta : float
        ``sqrt(g / z_c)`` (1/s).
    zmp_box : float
        Width ``d`` of the ZMP box (m).

    Returns
    -------
    float
        The predicted time (s). It ignores how the controller re-plans while the push
        builds up, which absorbs small pushes entirely (see :func:`nominal_drift`).
    """
    check_range("w", w, 1e-9, 50.0, unit="m/s^2")
    return math.log(1.0 + eta**2 * zmp_box / w) / eta


@dataclass(frozen=True)
class DriftPoint:
    """One push of :func:`nominal_drift`.

    Attributes
    ----------
    w : float
        The push (m/s^2).
    predicted_s : float
        :func:`nominal_drift_time` (s after the onset).
    measured_s : float or None
        First infeasible QP of nominal IS-MPC on the LIP (s after the onset); None when
        every QP stayed feasible (the nominal robot walks on).
    fell : bool
        Whether the LIP run diverged.
    """

    w: float
    predicted_s: float
    measured_s: float | None
    fell: bool

    @property
    def error(self) -> float | None:
        """``predicted / measured - 1`` (None without a measurement)."""
        return None if self.measured_s is None else self.predicted_s / self.measured_s - 1.0


@dataclass(frozen=True)
class NominalDrift:
    """Nominal IS-MPC under constant pushes: prediction (10) against the LIP.

    Attributes
    ----------
    gait : GaitParams
    onset : float
        Push onset (s).
    points : tuple of DriftPoint
        One per push, in the order given.
    """

    gait: GaitParams
    onset: float
    points: tuple[DriftPoint, ...]

    @property
    def threshold(self) -> tuple[float | None, float | None]:
        """(largest push that stays feasible, smallest that does not) among the pushes."""
        ok = [p.w for p in self.points if p.measured_s is None]
        bad = [p.w for p in self.points if p.measured_s is not None]
        return (max(ok) if ok else None, min(bad) if bad else None)

    def rows(self) -> list[dict[str, Any]]:
        """A short table: push, predicted and measured time, error, outcome."""
        out = []
        for p in self.points:
            out.append({
                "w [m/s²]": p.w,
                "predicted (10) [s]": round(p.predicted_s, 3),
                "LIP: first infeasible QP [s]": ("none" if p.measured_s is None
                                                 else round(p.measured_s, 3)),
                "error": "—" if p.error is None else f"{p.error:+.0%}",
                "LIP outcome": "falls" if p.fell else "up at the end of the run",
            })
        return out


#: pushes of :func:`nominal_drift` (m/s^2): around the threshold, up to the paper's
DRIFT_PUSHES = (0.05, 0.06, 0.1, 0.2, 0.4, 0.71, 1.0)


def nominal_drift(gait: GaitParams | None = None, pushes: Sequence[float] = DRIFT_PUSHES,
                  onset: float = 2.5, duration: float = 6.0) -> NominalDrift:
    """Run nominal IS-MPC on the LIP under each constant lateral push from ``onset`` on
    and compare its first infeasible QP with :func:`nominal_drift_time`.

    Parameters
    ----------
    gait : GaitParams, optional
        Defaults to the paper's gait.
    pushes : sequence of float
        Lateral pushes w (m/s^2), each > 0.
    onset, duration : float
        Push onset and simulated time (s).

    Returns
    -------
    NominalDrift
    """
    from ismpc_edu.sim.scenario_disturbances import ConstantPush

    gait = gait or preset("paper")
    check_range("onset", onset, 0.0, None, unit="s")
    check_range("duration", duration, onset + gait.delta, 600.0, unit="s")
    plan = FootstepPlan.generate(gait)
    opts = LoopOptions(duration=duration, midrange_source="zero")
    points = []
    for w in pushes:
        check_range("pushes", w, 1e-9, 50.0, unit="m/s^2")
        res = simulate_lip(gait, ISMPC(gait, plan, None), ConstantPush(float(w), onset),
                           opts, label=f"nominal, w = {w:g}")
        summ = res.summary()
        first = summ["first_infeasible_time"]
        points.append(DriftPoint(float(w), nominal_drift_time(float(w), gait.eta,
                                                              gait.zmp_box),
                                 None if first is None else float(first) - onset,
                                 res.diverged_at is not None))
    return NominalDrift(gait, float(onset), tuple(points))

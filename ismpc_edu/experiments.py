"""Experiments behind the notebooks: class disturbances, sweeps of Props. 1-2, paper check.

Everything here is plain library code (the notebooks only explain and call it):

* :class:`MidrangeDisturbance` -- a member of the class (11)-(12) built from a known
  mid-range (constant, or a random walk) plus a deviation ``Delta w`` within
  ``+-Delta^max``; its ``midrange`` is what the paper assumes the controller knows.
* :func:`run_lip` -- one LIP closed loop with a given restriction slope ``r`` (or kind),
  Delta^max and disturbance; returns the :class:`~ismpc_edu.result.SimulationResult`.
* :func:`infeasibility_sweep` -- Props. 1-2 put to the test: many runs over a grid of
  (Delta^max, r) with random and worst-case class members, counting infeasible QPs,
  classified as below / at / above the bound ``r_min`` of Eq. (22) or (23).
* :func:`paper_check` -- every number of Sect. IV recomputed from the library, each with
  the paper's value and whether they agree.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .disturbances import Disturbance, RandomClassDisturbance
from .exceptions import ParameterError, check_range
from .feasibility import restriction_slope_bounds
from .footsteps import FootstepPlan
from .ismpc import ISMPC
from .params import GaitParams, RobustParams, preset
from .result import SimulationResult
from .simulate import LoopOptions, simulate_lip

# --------------------------------------------------------------------------- disturbances


@dataclass
class MidrangeDisturbance(Disturbance):
    """A member of the class (11)-(12) with a *known* mid-range, on one axis.

    ``w(t) = w_m^k + Delta w(t)`` from ``start`` on (zero before), where

    * ``w_m^k`` is ``w_m`` (constant: the setting of Prop. 2) plus, if
      ``varying``, a random walk with steps of at most ``Delta^max`` per interval
      ``delta`` (Eq. 12; the setting of Prop. 1);
    * ``Delta w`` is uniform in ``[-Delta^max, Delta^max]`` held for ``hold`` seconds, or
      with ``worst_case`` always at ``+-Delta^max`` (bang-bang) and, when ``varying``,
      mid-range steps of exactly ``+-Delta^max``.

    Parameters
    ----------
    w_m : float
        Constant part of the mid-range (m/s^2), e.g. a known push.
    delta_max : float
        Range amplitude Delta^max (m/s^2).
    delta : float
        Sampling interval of the class (the IS-MPC delta).
    axis : int
        0 (x, sagittal) or 1 (y, coronal).
    start : float
        Time at which the disturbance starts (s).
    worst_case, varying : bool
        See above.
    seed : int
        Random seed.
    duration : float
        Length of the pre-drawn random sequences (s); later times hold the last value.
    hold : float
        Hold time of the deviation (s).
    onset : {"ramp", "step"}
        How the constant part ``w_m`` starts: ``"ramp"`` grows by ``Delta^max`` per
        interval (so the signal stays in the class: Eq. (12) bounds every jump of the
        mid-range), ``"step"`` jumps at ``start`` (like the paper's push, which is then
        *outside* the class at its onset unless ``|w_m| <= Delta^max``). With
        ``Delta^max = 0`` the onset is always a step.
    """

    w_m: float = 0.0
    delta_max: float = 0.08
    delta: float = 0.05
    axis: int = 1
    start: float = 1.5
    worst_case: bool = False
    varying: bool = False
    seed: int = 0
    duration: float = 12.0
    hold: float = 0.01
    onset: str = "ramp"
    _member: RandomClassDisturbance = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_range("w_m", self.w_m, -20.0, 20.0, unit="m/s^2")
        check_range("start", self.start, 0.0, None, unit="s")
        if self.axis not in (0, 1):
            raise ParameterError(f"axis must be 0 (x) or 1 (y), got {self.axis!r}")
        if self.onset not in ("ramp", "step"):
            raise ParameterError(f"onset must be 'ramp' or 'step', got {self.onset!r}")
        # the random part starts once the ramp of the constant part is complete, so that
        # the two never move the mid-range together (each jump stays <= Delta^max)
        self.member_start = self.start + self.delta * self.ramp_intervals
        self._member = RandomClassDisturbance(
            delta_max=self.delta_max, delta=self.delta, duration=self.duration,
            seed=self.seed, step_fraction=1.0 if self.varying else 0.0, hold=self.hold,
            start=self.member_start, worst_case=self.worst_case, axes=(self.axis,),
        )

    @property
    def ramp_intervals(self) -> int:
        """Number of intervals delta the onset ramp of ``w_m`` takes (0 for a step)."""
        if self.onset != "ramp" or self.delta_max <= 0 or self.w_m == 0:
            return 0
        return max(int(math.ceil(abs(self.w_m) / self.delta_max - 1e-9)) - 1, 0)

    def _push(self, t: float) -> np.ndarray:
        w = np.zeros(2)
        if t >= self.start:
            if self.onset == "ramp" and self.delta_max > 0:
                k = math.floor((t - self.start) / self.delta + 1e-9)
                w[self.axis] = math.copysign(min(abs(self.w_m), (k + 1) * self.delta_max),
                                             self.w_m)
            else:
                w[self.axis] = self.w_m
        return w

    def value(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        return self._push(t) + self._member.value(t, com)

    def midrange_at(self, t: float) -> np.ndarray:
        """The mid-range w_m^k of the interval containing t (both axes)."""
        return self._push(t) + self._member.midrange(t)

    def midrange(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        return self.midrange_at(t)

    @property
    def label(self) -> str:
        kind = "worst-case" if self.worst_case else "random"
        mid = "varying" if self.varying else "constant"
        return (f"{kind} class member, {mid} mid-range {self.w_m:g} m/s^2, "
                f"Delta^max {self.delta_max:g} m/s^2 on {'xy'[self.axis]}")


# --------------------------------------------------------------------------- one run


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

        from .viz.plots import PROJECTOR_STYLE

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
                   label=f"$r_{{min}}$, Eq. ({22 if self.proposition == 1 else 23})")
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
    r_min = np.array([restriction_slope_bounds(gait, float(d), proposition, v_max).r_min
                      for d in dm])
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
                       midrange=float(midrange), wall_s=time.perf_counter() - t0)


# --------------------------------------------------------------------------- paper check


@dataclass(frozen=True)
class CheckRow:
    """One number of the paper next to its recomputation.

    Attributes
    ----------
    item : str
        What is checked (with the equation number).
    paper : str
        The paper's value or expression, as printed.
    recomputed : str
        What the library gives.
    agrees : bool
        Whether they agree (within the paper's printed precision).
    note : str
        Why they differ, or what the agreement means.
    """

    item: str
    paper: str
    recomputed: str
    agrees: bool
    note: str = ""


def _fmt(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}g}"


def paper_check(gait: GaitParams | None = None, nao_mass: float | None = None,
                closed_loop: bool = True) -> list[CheckRow]:
    """Recompute every number of Sect. IV (and the related formulas) from the library.

    Parameters
    ----------
    gait : GaitParams
        Defaults to the ``paper`` preset.
    nao_mass : float, optional
        Mass of the NAO model (kg); by default the project's NAO model
        (:func:`ismpc_edu.dart.nao_description.total_mass`) if importable.
    closed_loop : bool
        Also run the two LIP scenarios with the paper's r (a fraction of a second each).

    Returns
    -------
    list of CheckRow
    """
    from .restriction import LinearRestriction

    g = gait or preset("paper")
    eta, delta, Tc, d = g.eta, g.delta, g.control_horizon, g.zmp_box
    rows: list[CheckRow] = []
    rows.append(CheckRow(
        "eta = sqrt(g / z_c), Eq. (1)", "z_c = 0.33 m (eta not printed)",
        f"eta = {eta:.4f} 1/s, e^(eta delta) = {math.exp(eta * delta):.4f}", True,
        "Input to every bound below."))
    b1 = restriction_slope_bounds(g, 0.08, 1)
    rows.append(CheckRow(
        "r for the push, Eq. (22), Delta^max = 0.08", "r = 0.071",
        f"r_min = {b1.r_min:.5f}", abs(b1.r_min - 0.071) < 5e-4,
        f"mu^max = {b1.mu_max:.2g} m is negligible; gamma^max = {b1.gamma_max:.4g} m."))
    b2 = restriction_slope_bounds(g, 0.28, 2)
    dm_035 = 0.035 / b2.r_min * 0.28
    rows.append(CheckRow(
        "r for the ramps, Eq. (23), Delta^max = 0.28", "r = 0.035",
        f"r_min = {b2.r_min:.5f}", abs(b2.r_min - 0.035) < 5e-4,
        f"(23) gives {b2.r_min:.4f}, not 0.035; 0.035 would correspond to Delta^max = "
        f"{dm_035:.3f} m/s^2 in (23)."))
    r_max = d / (2 * Tc)
    rows.append(CheckRow(
        "upper bound r_max = d / (2 T_c), Eq. (20)", "r <= d/(2 T_c) with d = 0.05, T_c = 1",
        f"r_max = {r_max:.4f} m/s", False,
        f"Both of the paper's slopes (0.071 and 0.035) exceed r_max = {r_max:g}: (20), and "
        "so (17), is violated; (22) and (23) cannot hold for the paper's Delta^max."))
    for r_paper in (0.071, 0.035):
        lr = LinearRestriction(r_paper)
        tc = lr.crossing_time(d, Tc)
        rows.append(CheckRow(
            f"restricted box with r = {r_paper}, Eq. (17)-(18)", "|R(t)| <= d/2 on [0, T_c]",
            f"R(T_c) = {lr.peak(Tc):.3f} m > d/2 = {d / 2:g} m; empty from t = {tc:.2f} s",
            False, "The restricted ZMP constraint (18) is empty for the rest of the control "
                   "horizon, so every QP with this r is infeasible as posed."))
    tol1 = b1.delta_max_tolerable
    tol2 = restriction_slope_bounds(g, 0.28, 2).delta_max_tolerable
    rows.append(CheckRow(
        "tolerable Delta^max (remark after Prop. 2)", "Delta^max = 0.08 (push), 0.28 (ramps)",
        f"Prop. 1: {tol1:.4f}; Prop. 2: {tol2:.4f} m/s^2", False,
        "Equating both sides of (22)/(23): the largest range amplitude for which the "
        "propositions can guarantee anything with the paper's d and T_c."))
    e = math.exp(eta * delta)
    rows.append(CheckRow(
        "gamma bound in the proof of Prop. 2 vs Eq. (23)",
        "proof: Delta e^(eta delta) (e^(eta delta) - 1) / eta^2; (23): Delta (e^(eta delta)-1)"
        " / eta^2",
        f"(1/eta) int_0^delta e^(eta s) Delta ds = Delta (e^(eta delta) - 1)/eta^2 "
        f"= {0.28 * (e - 1) / eta**2:.5f} (Delta = 0.28)", False,
        f"The proof carries an extra factor e^(eta delta) = {e:.4f}; the integral and "
        "Eq. (23) agree without it (the library uses (23))."))
    shrink_eta = LinearRestriction(0.071).weighted_integral(eta, Tc)
    shrink_plain = shrink_eta / eta
    rows.append(CheckRow(
        "restriction integral in the robust region, Eq. (21)",
        "int e^(-eta tau) R dtau (no factor eta)",
        f"r = 0.071: eta int e^(-eta tau) R dtau = {shrink_eta:.4f} m vs without eta "
        f"{shrink_plain:.4f} m", False,
        "Eq. (8) carries eta in front of the integrals it restricts, and R and the region "
        "are in metres: the factor eta is missing in (21). The exact QP region "
        "(ismpc_edu.feasibility) shrinks by the eta-weighted value."))
    lr = LinearRestriction(0.071)
    bp, bx = lr.beta_paper(eta, delta, Tc), lr.beta_exact(eta, delta, Tc)
    bn = lr.beta(eta, delta, Tc)
    rows.append(CheckRow(
        "beta for the linear restriction (proof of Prop. 1)", "beta = r delta (1 - e^(-eta T_c))",
        f"r = 0.071: printed {bp:.6f}, exact r delta (1 - e^(-eta (T_c - delta))) {bx:.6f}, "
        f"quadrature {bn:.6f}", abs(bp - bx) / bx < 1e-3,
        f"Relative difference {abs(bp - bx) / bx:.2%}: the printed form slightly "
        "overestimates beta (so (22) is slightly optimistic)."))
    m_paper = 3.2 / 0.71
    if nao_mass is None:
        try:
            from .dart.nao_description import total_mass

            nao_mass = float(total_mass())
        except Exception:  # noqa: BLE001 - DART model optional here
            nao_mass = None
    if nao_mass is not None:
        rows.append(CheckRow(
            "push 3.2 N <-> w = 0.71 m/s^2, Eq. (9)", "3.2 N, w = 0.71 m/s^2",
            f"implied mass 3.2 / 0.71 = {m_paper:.3f} kg; NAO model {nao_mass:.4f} kg -> "
            f"w = {3.2 / nao_mass:.3f} m/s^2", abs(m_paper - nao_mass) < 0.05,
            "w = F / m: the paper's numbers imply a 4.5 kg robot, lighter than the NAO."))
    w_ramp = g.gravity * math.sin(math.radians(1.6))
    rows.append(CheckRow(
        "ramp disturbance g sin(1.6 deg)", "+-0.28 m/s^2", f"{w_ramp:.4f} m/s^2",
        abs(w_ramp - 0.28) < 0.01, "Agrees to the printed precision (0.274 rounds to 0.27)."))
    if closed_loop:
        from .simulate import run_scenario

        for sc in ("push", "ramps"):
            res = run_scenario(sc, "robust", gait=g, duration=10.0)
            s = res.summary()
            frac = s["infeasible_steps"] / max(res.t.size, 1)
            rows.append(CheckRow(
                f"LIP closed loop '{sc}' with the paper's r (robust IS-MPC)",
                "recursively feasible (Props. 1-2)",
                f"r = {s['r']:.4f}: {s['infeasible_steps']} of {res.t.size} QPs infeasible "
                f"({frac:.0%}); internally stable: {s['internally_stable']}",
                s["infeasible_steps"] == 0,
                "The restricted box is empty (r > r_max), so the QPs are infeasible as posed; "
                "what keeps the gait is the controller's declared fallback "
                "(ismpc_edu.ismpc)."))
    return rows


def check_rows_html(rows: Sequence[CheckRow]) -> str:
    """An HTML table of :func:`paper_check` rows (agreeing rows green, others red)."""
    import html

    head = ("<tr><th>item</th><th>paper</th><th>recomputed</th><th>agrees</th>"
            "<th>note</th></tr>")
    body = []
    for r in rows:
        colour = "#d9f2d9" if r.agrees else "#f9d6d5"
        body.append(
            f"<tr style='background:{colour}'><td>{html.escape(r.item)}</td>"
            f"<td>{html.escape(r.paper)}</td><td>{html.escape(r.recomputed)}</td>"
            f"<td><b>{'yes' if r.agrees else 'NO'}</b></td><td>{html.escape(r.note)}</td></tr>")
    return ("<table style='font-size:15px;border-collapse:collapse' border='1' "
            "cellpadding='5'>" + head + "".join(body) + "</table>")

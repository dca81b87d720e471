"""Feasibility region (8), its robust version (21), and the bounds of Props. 1-2.

* :func:`feasibility_region` is exact for the QP as implemented (ZMP sampled on the
  prediction grid, ``x_z^k`` fixed by the state): Eq. (8)/(21) for the piecewise-linear ZMP
  that starts at ``x_z^k``.
* :func:`feasibility_region_paper` is Eq. (8)/(21) as printed (the ZMP at t_k anywhere in
  the box); it differs by ``(1 - (1 - e^{-eta delta}) / (eta delta)) (bound(t_k) - x_z^k)``
  (12.47 % of that distance with the paper's values).

The bounds of Props. 1-2 come as ``"paper"`` (Eqs. (22)-(23) as printed) or ``"exact"``
(the sufficient condition for the QP as posed: sampled constraints, x_z^k a state, sampled
tail; Eq. (A12) of ``docs/theorem_derivation.md``), :data:`BOUND_FORMS`.

Eq. (21) as printed has no factor eta on the restriction integral, but it comes from the
eta-weighted integral of (8) and must carry it (R and the region are in m): we include it
(``docs/paper_check.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.params import GaitParams
from ismpc_edu.core.qp import HorizonBuilder, HorizonData, stability_lhs_range
from ismpc_edu.core.restriction import LinearRestriction, Restriction


@dataclass(frozen=True)
class FeasibilityRegion:
    """Limits ``[x_u^m, x_u^M]`` of the (robust) feasibility region on both axes.

    ``empty`` is True on an axis where the restricted box is empty somewhere in the
    control horizon (R > d/2, Eq. (17) violated): then no x_u is feasible.
    """

    lower: np.ndarray
    upper: np.ndarray
    empty: np.ndarray

    def contains(self, x_u) -> np.ndarray:
        x_u = np.asarray(x_u)
        return (~self.empty) & (self.lower <= x_u + 1e-12) & (x_u <= self.upper + 1e-12)


def feasibility_region(
    builder: HorizonBuilder, horizon: HorizonData, z0, w_m=0.0
) -> FeasibilityRegion:
    """Exact feasibility region of the QP at t_k: Eq. (8), robust form Eq. (21).

    x_u is feasible iff ``x_u^m <= x_u <= x_u^M`` with
    ``x_u^{m/M} = x_z^k + (b_{min/max} + tail) / gain - w_m / eta^2`` where ``b_min,
    b_max`` is the range of the left side of (15) over the sampled restricted box.
    """
    mats = builder.mats
    b_min, b_max = stability_lhs_range(mats, z0, horizon.lower, horizon.upper)
    z0 = np.asarray(z0, dtype=float)
    shift = np.asarray(w_m, dtype=float) / mats.eta**2
    lower = z0 + (b_min + horizon.tail) / mats.gain - shift
    upper = z0 + (b_max + horizon.tail) / mats.gain - shift
    empty = np.any(horizon.lower > horizon.upper + 1e-12, axis=0)
    return FeasibilityRegion(lower=lower, upper=upper, empty=empty)


def feasibility_region_paper(
    gait: GaitParams, plan, restriction: Restriction, t: float, w_m=0.0, n: int = 2001
) -> FeasibilityRegion:
    """Eqs. (8) and (21) as printed (with eta on the restriction integral), by quadrature.

    ``x_u^M = eta int_{t_k}^{t_k+T_c} e^{-eta(tau-t_k)} (x_z^M - R) dtau
    + eta int_{t_k+T_c}^inf e^{-eta(tau-t_k)} x~_z dtau - w_m / eta^2``; the tail ZMP
    ``x~_z`` starts at the bound at ``t_k + T_c`` and follows the anticipative tail up to
    ``T_p``, then stays.
    """
    eta, Tc, Tp = gait.eta, gait.control_horizon, gait.preview_horizon
    tau = np.linspace(0.0, Tc, n)
    lo, hi = plan.zmp_bounds(t + tau)
    R = restriction(tau)[:, None]
    wexp = np.exp(-eta * tau)[:, None]
    inner_hi = eta * np.trapezoid(wexp * (hi - R), tau, axis=0)
    inner_lo = eta * np.trapezoid(wexp * (lo + R), tau, axis=0)
    # tail: x~_z(tau) = bound(T_c) + (c(tau) - c(T_c)) for tau in [T_c, T_p], constant after
    tt = np.linspace(Tc, Tp, n)
    c = plan.zmp_centre(t + tt)
    dc = c - c[0]
    wt = np.exp(-eta * tt)[:, None]
    tail_var = eta * np.trapezoid(wt * dc, tt, axis=0) + math.exp(-eta * Tp) * dc[-1]
    hi_end = hi[-1] - R[-1]
    lo_end = lo[-1] + R[-1]
    shift = np.asarray(w_m, dtype=float) / eta**2
    upper = inner_hi + math.exp(-eta * Tc) * hi_end + tail_var - shift
    lower = inner_lo + math.exp(-eta * Tc) * lo_end + tail_var - shift
    empty = np.asarray([restriction.peak(Tc) > gait.zmp_box / 2 + 1e-12] * 2)
    return FeasibilityRegion(lower=lower, upper=upper, empty=empty)


# ---------------------------------------------------------------------- Props. 1 and 2
#: ``"paper"``: Eqs. (22)-(23) as printed; ``"exact"``: the sufficient condition for the
#: QP as posed (``docs/theorem_derivation.md``, Eq. (A12)).
BOUND_FORMS = ("paper", "exact")


def mu_max(gait: GaitParams, v_max: float, form: str = "paper") -> float:
    """Bound on the tail mismatch mu (proof of Prop. 1).

    ``"paper"``: ``mu^max = e^{-eta T_p} (1 - e^{-eta delta}) / eta * v_z^max`` as printed.
    ``"exact"``: the shifted tail of t_k and the tail of t_{k+1} (box-centre velocities of
    samples ``C .. P-1``) differ only in the velocity entering at sample ``P - 1``, so
    ``mu^max = e^{-eta (T_p - delta)} (1 - e^{-eta delta}) / eta * v_z^max``, the printed
    bound times ``e^{eta delta}`` (Eq. (A9) of ``docs/theorem_derivation.md``).
    """
    eta, d = gait.eta, gait.delta
    if form == "paper":
        return math.exp(-eta * gait.preview_horizon) * (1 - math.exp(-eta * d)) / eta * v_max
    if form == "exact":
        return (math.exp(-eta * (gait.preview_horizon - d)) * (1 - math.exp(-eta * d)) / eta
                * v_max)
    raise ParameterError(f"form must be one of {BOUND_FORMS}, got {form!r}")


def gamma_max(gait: GaitParams, delta_max: float, proposition: int) -> float:
    """Bound on gamma (proofs of Props. 1-2).

    Prop. 1: ``Delta e^{eta delta} / eta^2``, Eq. (22). Prop. 2: ``Delta (e^{eta delta} -
    1) / eta^2``, Eq. (23); the proof of Prop. 2 prints an extra factor ``e^{eta delta}``,
    but ``(1/eta) int_{t_k}^{t_{k+1}} e^{eta (t_{k+1} - tau)} Delta^max dtau`` has none.
    """
    eta, d = gait.eta, gait.delta
    if proposition == 1:
        return delta_max * math.exp(eta * d) / eta**2
    if proposition == 2:
        return delta_max * (math.exp(eta * d) - 1) / eta**2
    raise ParameterError(f"proposition must be 1 or 2, got {proposition!r}")


@dataclass(frozen=True)
class RestrictionBounds:
    """Bounds on the slope r of the linear restriction, Eq. (22) or (23).

    Attributes
    ----------
    r_min, r_max : float
        Left and right sides of (22)/(23) (m/s); ``r_max = d / (2 T_c)`` is Eq. (20).
    satisfiable : bool
        ``r_min <= r_max``.
    delta_max_tolerable : float
        Largest Delta^max for which (22)/(23) can hold, from ``r_min = r_max`` (remark
        after Prop. 2).
    mu_max, gamma_max, beta_per_r : float
        The bounds used and beta / r (s, :func:`beta_per_unit_slope`).
    proposition : int
        1 or 2.
    form : str
        One of :data:`BOUND_FORMS`.
    """

    r_min: float
    r_max: float
    satisfiable: bool
    delta_max_tolerable: float
    mu_max: float
    proposition: int
    gamma_max: float
    beta_per_r: float
    form: str = "paper"

    def as_dict(self) -> dict[str, float | bool | int]:
        return {
            "r_min": self.r_min,
            "r_max": self.r_max,
            "satisfiable": self.satisfiable,
            "delta_max_tolerable": self.delta_max_tolerable,
            "mu_max": self.mu_max,
            "proposition": self.proposition,
        }


def beta_per_unit_slope(gait: GaitParams, form: str = "paper") -> float:
    """beta / r for the linear restriction (19).

    ``"paper"``: ``delta (1 - e^{-eta T_c})`` as printed in the proof of Prop. 1.
    ``"exact"``: for the QP as posed (ZMP constrained at ``t_k + i delta``, i = 1..C, and
    the ZMP at t_k a state of (4)/(16)), ``delta (1 - e^{-eta (T_c - delta)}) (1 - e^{-eta
    delta}) / (eta delta)`` (Eq. (A8) of ``docs/theorem_derivation.md``): the proof's own
    integral over ``[t_{k+1}, t_{k+C}]`` times the share of x_u the samples after t_{k+1}
    can still move once ``x_z^{k+1}`` is fixed (0.8753 with the paper's values). It is
    :func:`beta_sampled` of ``R(t) = t``.
    """
    eta, d, Tc = gait.eta, gait.delta, gait.control_horizon
    if form == "paper":
        return d * (1 - math.exp(-eta * Tc))
    if form == "exact":
        return d * (1 - math.exp(-eta * (Tc - d))) * (1 - math.exp(-eta * d)) / (eta * d)
    raise ParameterError(f"form must be one of {BOUND_FORMS}, got {form!r}")


def beta_sampled(gait: GaitParams, restriction: Restriction) -> float:
    """beta of the proof for the sampled QP and any restriction R, Eq. (A7) of
    ``docs/theorem_derivation.md``: ``sum_{i=1}^{C-1} (1 - e^{-eta delta})^2 / (eta delta)
    e^{-(i-1) eta delta} (R((i+1) delta) - R(i delta))``, the gain of the region's edge at
    t_{k+1} over the shifted plan of t_k (``r * beta_per_unit_slope(gait, "exact")`` for
    ``R(t) = r t``).
    """
    eta, d, C = gait.eta, gait.delta, gait.C
    a = math.exp(-eta * d)
    i = np.arange(1, C)
    R = np.asarray(restriction(d * np.arange(1, C + 1)), dtype=float)
    weights = (1 - a) ** 2 / (eta * d) * a ** (i - 1)
    return float(weights @ np.diff(R))


def _plan_speed(gait: GaitParams) -> float:
    """v_z^max of the generated plan: its largest box-centre speed (m/s)."""
    return float(FootstepPlan.generate(gait).max_centre_speed().max())


def restriction_slope_bounds(
    gait: GaitParams, delta_max: float, proposition: int = 1, v_max: float | None = None,
    form: str = "paper",
) -> RestrictionBounds:
    """Prop. 1 (Eq. 22) or Prop. 2 (Eq. 23) bounds on r for the linear restriction (19).

    ``r_min = (gamma^max + mu^max) / (delta (1 - e^{-eta T_c}))``, ``r_max = d / (2 T_c)``;
    ``v_max`` (the tail's largest ZMP velocity) defaults to the plan's largest box-centre
    speed. ``form="exact"`` (Eq. (A12) of ``docs/theorem_derivation.md``) takes beta / r
    and mu^max of that form; gamma^max is the same in both.
    """
    if v_max is None:
        v_max = _plan_speed(gait)
    beta_per_r = beta_per_unit_slope(gait, form)
    mu = mu_max(gait, v_max, form)
    g = gamma_max(gait, delta_max, proposition)
    # C = 1 with the exact form: no sample after t_{k+1}, a restriction gains nothing
    r_min = (g + mu) / beta_per_r if beta_per_r > 0 else math.inf
    r_max = gait.zmp_box / (2 * gait.control_horizon)
    per_delta = g / delta_max if delta_max > 0 else gamma_max(gait, 1.0, proposition)
    tol = max((r_max * beta_per_r - mu) / per_delta, 0.0)
    return RestrictionBounds(r_min=r_min, r_max=r_max, satisfiable=r_min <= r_max,
                             delta_max_tolerable=tol, mu_max=mu, proposition=proposition,
                             gamma_max=g, beta_per_r=beta_per_r, form=form)


@dataclass(frozen=True)
class RestrictionMargin:
    """Sufficient condition (24) ``beta >= gamma^max + mu^max`` for any restriction."""

    beta: float
    gamma_max: float
    mu_max: float
    satisfied: bool
    respects_17: bool
    delta_max_tolerable: float


def restriction_margin(
    gait: GaitParams, restriction: Restriction, delta_max: float, proposition: int = 1,
    v_max: float | None = None, form: str = "paper",
) -> RestrictionMargin:
    """Check the proof's inequality (24) numerically for a general restriction R(t).

    ``form="paper"``: beta is the proof's integral (:meth:`Restriction.beta`), mu^max as
    printed; ``"exact"``: :func:`beta_sampled` and the exact mu^max (Eq. (A12)). The
    tolerable Delta^max has ``beta = gamma^max + mu^max``; Eq. (17) is ``respects_17``.
    """
    if v_max is None:
        v_max = _plan_speed(gait)
    if form == "exact":
        beta = beta_sampled(gait, restriction)
    elif form == "paper":
        beta = restriction.beta(gait.eta, gait.delta, gait.control_horizon)
    else:
        raise ParameterError(f"form must be one of {BOUND_FORMS}, got {form!r}")
    mu = mu_max(gait, v_max, form)
    g = gamma_max(gait, delta_max, proposition)
    per = gamma_max(gait, 1.0, proposition)
    return RestrictionMargin(
        beta=beta, gamma_max=g, mu_max=mu, satisfied=beta >= g + mu,
        respects_17=restriction.peak(gait.control_horizon) <= gait.zmp_box / 2 + 1e-12,
        delta_max_tolerable=max((beta - mu) / per, 0.0),
    )


def linear_restriction_from_proposition(
    gait: GaitParams, delta_max: float, proposition: int = 1, form: str = "paper"
) -> LinearRestriction:
    """The linear restriction with r = r_min of Eq. (22)/(23) (the paper's choice)."""
    return LinearRestriction(
        restriction_slope_bounds(gait, delta_max, proposition, form=form).r_min)


def feasibility_region_at(
    gait: GaitParams, plan, t: float, zmp, w_m=(0.0, 0.0),
    restriction: Restriction | None = None,
) -> FeasibilityRegion:
    """Feasibility region (8) / robust region (21) at time t for the current ZMP ``zmp``
    (2,), mid-range ``w_m`` (2,) and a restriction (None: nominal), from the plan."""
    builder = HorizonBuilder(gait, plan, restriction)
    return feasibility_region(builder, builder.at(t), np.asarray(zmp, dtype=float),
                              np.asarray(w_m, dtype=float))

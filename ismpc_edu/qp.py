"""Assembly of the IS-MPC quadratic program at time t_k (Sect. II-B and III-B/C).

Decision variables: the ZMP velocities ``Xdot_z^k = (xdot_z^k .. xdot_z^{k+C-1})``.
Cost ``||Xdot_z^k||^2``. Constraints, on one axis:

* (robust) stability constraint, Eq. (15) (Eq. (7) when ``w_m = 0``)::

      sum_{i=0}^{C-1} e^{-i eta delta} xdot_z^{k+i}
          = - sum_{i=C}^{P-1} e^{-i eta delta} xdot~_z^{k+i}
            + eta / (1 - e^{-eta delta}) (x_u^k - x_z^k + w_m^k / eta^2)

* (restricted) ZMP constraint, Eq. (18) (Eq. (5) when R = 0), **sampled** at the
  prediction grid ``t_k + i delta``, ``i = 1..C``::

      x_z^m(t_k + i delta) + R(i delta) <= x_z^k + delta sum_{j<i} xdot_z^{k+j}
                                       <= x_z^M(t_k + i delta) - R(i delta)

  The current ZMP ``x_z^k`` is part of the state and is not constrained (footnote 3:
  the bound at t_k is never restricted). Between samples the predicted ZMP is linear
  and so are the bounds except where a phase changes inside the interval; with the
  paper's timing (multiples of 0.1 s) and a 100 Hz controller that happens in at most
  one interval per prediction and the closed loop measures the resulting violation
  (``max_zmp_violation``), which is how this sampling choice is documented and checked.

Everything per axis is vectorised over the two axes: arrays have a trailing axis of 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .footsteps import FootstepPlan
from .params import GaitParams
from .restriction import NoRestriction, Restriction


@dataclass(frozen=True)
class HorizonMatrices:
    """Time-invariant data of the QP for given (eta, delta, C, P).

    Attributes
    ----------
    weights : (C,) ndarray
        ``e^{-i eta delta}``, i = 0..C-1: left side of Eq. (7)/(15).
    tail_weights : (P-C,) ndarray
        ``e^{-i eta delta}``, i = C..P-1: weights of the anticipative tail.
    gain : float
        ``eta / (1 - e^{-eta delta})`` of Eq. (7)/(15).
    integrator : (C, C) ndarray
        ``delta * tril(ones)``: maps velocities to ZMP displacements at samples 1..C.
    zmp_weights : (C,) ndarray
        Weights of the ZMP samples z_1..z_C in the left side of (7)/(15) written in
        positions: ``(e^{-(i-1) eta delta} - e^{-i eta delta}) / delta``, last
        ``e^{-(C-1) eta delta} / delta``.
    """

    eta: float
    delta: float
    C: int
    P: int
    weights: np.ndarray
    tail_weights: np.ndarray
    gain: float
    integrator: np.ndarray
    zmp_weights: np.ndarray

    @classmethod
    def build(cls, gait: GaitParams) -> HorizonMatrices:
        eta, delta, C, P = gait.eta, gait.delta, gait.C, gait.P
        i = np.arange(P)
        e = np.exp(-i * eta * delta)
        a = e[:C]
        zw = np.empty(C)
        zw[:-1] = a[:-1] - a[1:]
        zw[-1] = a[-1]
        return cls(
            eta=eta, delta=delta, C=C, P=P, weights=e[:C].copy(), tail_weights=e[C:].copy(),
            gain=eta / (1.0 - math.exp(-eta * delta)),
            integrator=delta * np.tril(np.ones((C, C))),
            zmp_weights=zw / delta,
        )


@dataclass
class HorizonData:
    """The QP data that change with t_k, for both axes.

    Attributes
    ----------
    t : float
        Current time t_k.
    lower, upper : (C, 2) ndarray
        Restricted ZMP bounds at samples 1..C (Eq. 18).
    nominal_lower, nominal_upper : (2,) ndarray
        Unrestricted bounds at t_k (Eq. 5), for reporting.
    tail : (2,) ndarray
        ``sum_{i=C}^{P-1} e^{-i eta delta} xdot~_z^{k+i}`` (anticipative tail term).
    tick_lower, tick_upper : (2,) ndarray
        Unrestricted bounds at the next control tick ``t_k + control_dt``.
    box_ok : (2,) bool ndarray
        Whether ``lower <= upper`` at every sample (the restricted box is non-empty).
    lower_by_axis, upper_by_axis : (2, C) ndarray
        ``lower.T`` and ``upper.T``, contiguous per axis (what a solver is given).
    weighted_lower, weighted_upper : (2,) ndarray
        ``zmp_weights @ lower`` and ``zmp_weights @ upper``: with ``z0 / delta``
        subtracted, the range of the left side of (7)/(15) (see
        :func:`stability_lhs_range`).
    crossed : (2,) bool ndarray
        Whether ``lower > upper`` at some sample (R > d/2 there: Eq. (17) violated).
    midpoint_lower_by_axis, midpoint_upper_by_axis : (2, C) ndarray
        The bounds per axis with every crossed sample shrunk to its midpoint (the first
        step of the controller's fallback); equal to ``lower_by_axis``/``upper_by_axis``
        where nothing is crossed.
    midpoint_weighted_lower, midpoint_weighted_upper : (2,) ndarray
        ``zmp_weights`` times those.
    """

    t: float
    lower: np.ndarray
    upper: np.ndarray
    nominal_lower: np.ndarray
    nominal_upper: np.ndarray
    tail: np.ndarray
    tick_lower: np.ndarray
    tick_upper: np.ndarray
    box_ok: np.ndarray
    lower_by_axis: np.ndarray
    upper_by_axis: np.ndarray
    weighted_lower: np.ndarray
    weighted_upper: np.ndarray
    crossed: np.ndarray
    midpoint_lower_by_axis: np.ndarray
    midpoint_upper_by_axis: np.ndarray
    midpoint_weighted_lower: np.ndarray
    midpoint_weighted_upper: np.ndarray


class HorizonBuilder:
    """Builds :class:`HorizonData` from a plan and a restriction, with a cache on the
    controller's tick grid (no per-step Python loops over the horizon)."""

    def __init__(self, gait: GaitParams, plan: FootstepPlan,
                 restriction: Restriction | None = None) -> None:
        self.gait = gait
        self.plan = plan
        self.restriction = restriction or NoRestriction()
        self.mats = HorizonMatrices.build(gait)
        C, P, delta = gait.C, gait.P, gait.delta
        self.R = self.restriction(delta * np.arange(1, C + 1))  # (C,)
        self._offsets = delta * np.arange(P + 1)
        self._half = gait.zmp_box / 2.0
        # cache of box centres on the tick grid, long enough for plan + preview
        dt = gait.control_dt
        n = int(math.ceil((plan.duration + gait.preview_horizon + 1.0) / dt)) + 1
        self._dt = dt
        self._grid_centres = plan.zmp_centre(dt * np.arange(n))  # (n, 2)
        self._stride = gait.ticks_per_sample
        self._n_grid = n
        self._precompute()

    def _precompute(self) -> None:
        """All horizons on the tick grid at once (vectorised), for O(1) :meth:`at`."""
        C, P, s = self.mats.C, self.mats.P, self._stride
        n_ticks = self._n_grid - s * P - 1
        if n_ticks <= 0:
            self._pre = None
            return
        idx = np.arange(n_ticks)[:, None] + s * np.arange(P + 1)[None, :]
        c = self._grid_centres[idx]  # (n_ticks, P+1, 2)
        inner = c[:, 1:C + 1]
        R = self.R[None, :, None]
        vel = np.diff(c[:, C:], axis=1) / self.mats.delta
        tail = np.einsum("i,kij->kj", self.mats.tail_weights, vel)
        lower, upper = inner - self._half + R, inner + self._half - R
        zw = self.mats.zmp_weights
        mid_lo, mid_hi, crossed = _midpoint_shrunk(lower, upper, axis=1)
        self._pre = {
            "lower": lower, "upper": upper, "box_ok": np.all(lower <= upper + 1e-12, axis=1),
            "lower_ax": np.ascontiguousarray(lower.transpose(0, 2, 1)),
            "upper_ax": np.ascontiguousarray(upper.transpose(0, 2, 1)),
            "w_lo": np.einsum("i,kij->kj", zw, lower),
            "w_hi": np.einsum("i,kij->kj", zw, upper),
            "crossed": crossed,
            "mid_lo_ax": np.ascontiguousarray(mid_lo.transpose(0, 2, 1)),
            "mid_hi_ax": np.ascontiguousarray(mid_hi.transpose(0, 2, 1)),
            "mid_w_lo": np.einsum("i,kij->kj", zw, mid_lo),
            "mid_w_hi": np.einsum("i,kij->kj", zw, mid_hi),
            "c0": c[:, 0], "tail": tail, "tick": self._grid_centres[1:n_ticks + 1],
            "nom_lo": c[:, 0] - self._half, "nom_hi": c[:, 0] + self._half,
            "tick_lo": self._grid_centres[1:n_ticks + 1] - self._half,
            "tick_hi": self._grid_centres[1:n_ticks + 1] + self._half,
        }
        self._n_pre = n_ticks

    def centres(self, t: float) -> np.ndarray:
        """Box centres at ``t + i delta``, i = 0..P, shape (P+1, 2)."""
        j = t / self._dt
        jr = int(round(j))
        last = jr + self._stride * self.mats.P
        if abs(j - jr) < 1e-9 and jr >= 0 and last < self._n_grid:
            return self._grid_centres[jr:last + 1:self._stride]
        return self.plan.zmp_centre(t + self._offsets)

    def at(self, t: float) -> HorizonData:
        """QP data at t_k = t."""
        j = t / self._dt
        k = int(round(j))
        if self._pre is not None and abs(j - k) < 1e-9 and 0 <= k < self._n_pre:
            p = self._pre
            return HorizonData(t=t, lower=p["lower"][k], upper=p["upper"][k],
                               nominal_lower=p["nom_lo"][k], nominal_upper=p["nom_hi"][k],
                               tail=p["tail"][k], tick_lower=p["tick_lo"][k],
                               tick_upper=p["tick_hi"][k], box_ok=p["box_ok"][k],
                               lower_by_axis=p["lower_ax"][k], upper_by_axis=p["upper_ax"][k],
                               weighted_lower=p["w_lo"][k], weighted_upper=p["w_hi"][k],
                               crossed=p["crossed"][k],
                               midpoint_lower_by_axis=p["mid_lo_ax"][k],
                               midpoint_upper_by_axis=p["mid_hi_ax"][k],
                               midpoint_weighted_lower=p["mid_w_lo"][k],
                               midpoint_weighted_upper=p["mid_w_hi"][k])
        c = self.centres(t)
        C = self.mats.C
        inner = c[1:C + 1]
        R = self.R[:, None]
        vel = np.diff(c[C:], axis=0) / self.mats.delta  # (P-C, 2): tail velocities
        tail = self.mats.tail_weights @ vel
        # box centre at the next control tick: linear in time within [c[0], c[1]] unless a
        # phase changes inside the first interval; evaluate it exactly
        c_tick = self._centre_at(t + self._dt)
        lower, upper = inner - self._half + R, inner + self._half - R
        mid_lo, mid_hi, crossed = _midpoint_shrunk(lower, upper, axis=0)
        zw = self.mats.zmp_weights
        return HorizonData(
            t=t,
            lower=lower,
            upper=upper,
            box_ok=np.all(lower <= upper + 1e-12, axis=0),
            nominal_lower=c[0] - self._half,
            nominal_upper=c[0] + self._half,
            tail=tail,
            tick_lower=c_tick - self._half,
            tick_upper=c_tick + self._half,
            lower_by_axis=np.ascontiguousarray(lower.T),
            upper_by_axis=np.ascontiguousarray(upper.T),
            weighted_lower=zw @ lower,
            weighted_upper=zw @ upper,
            crossed=crossed,
            midpoint_lower_by_axis=np.ascontiguousarray(mid_lo.T),
            midpoint_upper_by_axis=np.ascontiguousarray(mid_hi.T),
            midpoint_weighted_lower=zw @ mid_lo,
            midpoint_weighted_upper=zw @ mid_hi,
        )

    def _centre_at(self, t: float) -> np.ndarray:
        j = t / self._dt
        jr = int(round(j))
        if abs(j - jr) < 1e-9 and 0 <= jr < self._n_grid:
            return self._grid_centres[jr]
        return self.plan.zmp_centre(t)


def _midpoint_shrunk(lower: np.ndarray, upper: np.ndarray, axis: int):
    """Bounds with every crossed sample (``lower > upper``, Eq. (17) violated) shrunk to
    its midpoint: the smallest per-sample relaxation, the same as saturating R at d/2.
    Returns ``(lower, upper, crossed_anywhere)``; ``axis`` is the samples' axis."""
    crossed = lower > upper
    mid = 0.5 * (lower + upper)
    return (np.where(crossed, mid, lower), np.where(crossed, mid, upper),
            crossed.any(axis=axis))


def stability_rhs(mats: HorizonMatrices, x_u, x_z, w_m, tail) -> np.ndarray:
    """Right-hand side of the stability constraint: Eq. (15) (Eq. (7) for ``w_m = 0``)."""
    return -np.asarray(tail) + mats.gain * (
        np.asarray(x_u) - np.asarray(x_z) + np.asarray(w_m) / mats.eta**2
    )


def stability_lhs_range(mats: HorizonMatrices, z0, lower, upper) -> tuple[np.ndarray, np.ndarray]:
    """Range ``[b_min, b_max]`` of the left side of (7)/(15) over ZMP trajectories that
    start at ``z0`` and satisfy the sampled (restricted) ZMP constraint.

    With ``z_i`` the ZMP at sample i, ``sum_i e^{-i eta delta} (z_{i+1} - z_i) / delta``
    has positive weights on ``z_1..z_C``, so its extremes are attained at the bounds.
    The QP is feasible iff ``lower <= upper`` and ``b_min <= b <= b_max``.
    """
    w = mats.zmp_weights
    z0 = np.asarray(z0)
    b_min = w @ lower - z0 / mats.delta
    b_max = w @ upper - z0 / mats.delta
    return b_min, b_max

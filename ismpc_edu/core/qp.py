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

  The current ZMP ``x_z^k`` is a state, not constrained (footnote 3: the bound at t_k is
  never restricted). Between samples the predicted ZMP and the bounds are linear except
  where a phase changes inside an interval (at most one per prediction with the paper's
  timing); the closed loop measures what that lets through (``max_zmp_violation``).

Arrays have a trailing axis of 2 (x, y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.params import GaitParams
from ismpc_edu.core.restriction import NoRestriction, Restriction


@dataclass(frozen=True)
class HorizonMatrices:
    """Time-invariant data of the QP for given (eta, delta, C, P).

    Attributes
    ----------
    weights, tail_weights : (C,), (P-C,) ndarray
        ``e^{-i eta delta}`` for i = 0..C-1 (left side of (7)/(15)) and i = C..P-1 (tail).
    gain : float
        ``eta / (1 - e^{-eta delta})`` of Eq. (7)/(15).
    integrator : (C, C) ndarray
        ``delta * tril(ones)``: ZMP velocities to displacements at samples 1..C.
    zmp_weights : (C,) ndarray
        The left side of (7)/(15) in the ZMP samples z_1..z_C:
        ``(e^{-(i-1) eta delta} - e^{-i eta delta}) / delta``, last ``e^{-(C-1) eta delta} /
        delta``.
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


class AxisHorizon(NamedTuple):
    """The scalars of one axis's horizon at t_k (each described in :class:`HorizonData`)."""

    tail: float
    weighted_lower: float
    weighted_upper: float
    tick_lower: float
    tick_upper: float
    box_ok: float
    crossed: float
    midpoint_weighted_lower: float
    midpoint_weighted_upper: float
    nominal_lower: float
    nominal_upper: float
    first_lower: float
    first_upper: float


#: Per-axis scalars of a horizon, packed in this order (:class:`AxisHorizon`).
HORIZON_SCALARS = AxisHorizon._fields
_BOOL_SCALARS = ("box_ok", "crossed")
#: Ticks per block of horizons that :class:`HorizonBuilder` computes at once (a 5 s
#: closed loop at 100 Hz needs 4 of the 12 blocks of the default 11.8 s plan).
HORIZON_BLOCK = 128


class HorizonData:
    """The QP data that change with t_k, for both axes: a read-only view of tick ``k`` of
    a store of horizons computed together (:meth:`HorizonBuilder.at`).

    Attributes
    ----------
    t : float
        Current time t_k.
    lower, upper : (C, 2) ndarray
        Restricted ZMP bounds at samples 1..C (Eq. 18); ``lower_by_axis``,
        ``upper_by_axis``: the same (2, C), contiguous per axis (what a solver is given).
    nominal_lower, nominal_upper : (2,) ndarray
        Unrestricted bounds at t_k (Eq. 5), for reporting.
    tail : (2,) ndarray
        ``sum_{i=C}^{P-1} e^{-i eta delta} xdot~_z^{k+i}`` (anticipative tail term).
    tick_lower, tick_upper : (2,) ndarray
        Unrestricted bounds at the next control tick ``t_k + control_dt``.
    box_ok, crossed : (2,) bool ndarray
        ``lower <= upper`` at every sample; ``lower > upper`` at some (Eq. (17) violated).
    weighted_lower, weighted_upper : (2,) ndarray
        ``zmp_weights @ lower``, ``zmp_weights @ upper``: minus ``z0 / delta``, the range
        of the left side of (7)/(15) (:func:`stability_lhs_range`).
    midpoint_lower_by_axis, midpoint_upper_by_axis : (2, C) ndarray
        The bounds with every crossed sample shrunk to its midpoint (the fallback's first
        step); ``midpoint_weighted_lower``, ``midpoint_weighted_upper``: weighted as above.
    first_lower, first_upper : (2,) ndarray
        ``lower[0]``, ``upper[0]``.

    Notes
    -----
    The readable controller reads :meth:`axis`, the latency-tuned one
    :meth:`axis_scalars`; other scalars are :meth:`scalar` by name. Nothing is copied.
    """

    __slots__ = ("t", "_store", "_k")

    def __init__(self, t: float, store: dict[str, np.ndarray], k: int) -> None:
        self.t = t
        self._store = store
        self._k = k

    def axis_scalars(self) -> list[list[float]]:
        """``[[x-axis scalars], [y-axis scalars]]`` in the order :data:`HORIZON_SCALARS`
        (booleans as 0.0/1.0)."""
        return self._store["scalars"][self._k].tolist()

    @property
    def lower(self) -> np.ndarray:
        return self._store["lower_by_axis"][self._k].T

    @property
    def upper(self) -> np.ndarray:
        return self._store["upper_by_axis"][self._k].T

    def __repr__(self) -> str:
        return f"HorizonData(t={self.t!r})"

    def axis(self, j: int) -> AxisHorizon:
        """The scalars of axis ``j`` (0: x, 1: y), by name."""
        return AxisHorizon(*self._store["scalars"][self._k][j].tolist())

    def scalar(self, name: str) -> np.ndarray:
        """(2,) values of the scalar ``name`` (a field of :class:`AxisHorizon`) on both
        axes; booleans for ``box_ok`` and ``crossed``."""
        value = self._store["scalars"][self._k][:, HORIZON_SCALARS.index(name)]
        return value.astype(bool) if name in _BOOL_SCALARS else value.copy()

    @property
    def tail(self) -> np.ndarray:
        return self.scalar("tail")

    @property
    def box_ok(self) -> np.ndarray:
        return self.scalar("box_ok")

    @property
    def crossed(self) -> np.ndarray:
        return self.scalar("crossed")

    @property
    def nominal_lower(self) -> np.ndarray:
        return self.scalar("nominal_lower")

    @property
    def nominal_upper(self) -> np.ndarray:
        return self.scalar("nominal_upper")

    @property
    def lower_by_axis(self) -> np.ndarray:
        return self._store["lower_by_axis"][self._k]

    @property
    def upper_by_axis(self) -> np.ndarray:
        return self._store["upper_by_axis"][self._k]

    @property
    def midpoint_lower_by_axis(self) -> np.ndarray:
        return self._store["midpoint_lower_by_axis"][self._k]

    @property
    def midpoint_upper_by_axis(self) -> np.ndarray:
        return self._store["midpoint_upper_by_axis"][self._k]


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
        self._stride = s = gait.ticks_per_sample
        self._n_grid = n
        # horizons on the tick grid, computed vectorised in blocks of HORIZON_BLOCK ticks
        # when first asked for (_block): O(1) at(), and a run over part of the plan
        # computes only that part (with the same numbers)
        self._n_pre = max(n - s * P - 1, 0)
        self._offsets_grid = s * np.arange(P + 1)[None, :]
        self._blocks: dict[int, dict[str, np.ndarray]] = {}

    def _block(self, b: int) -> dict[str, np.ndarray]:
        """The store of ticks ``b * HORIZON_BLOCK`` .. (computed once)."""
        store = self._blocks.get(b)
        if store is None:
            lo = b * HORIZON_BLOCK
            hi = min(lo + HORIZON_BLOCK, self._n_pre)
            idx = np.arange(lo, hi)[:, None] + self._offsets_grid
            store = self._store(self._grid_centres[idx], self._grid_centres[lo + 1:hi + 1])
            self._blocks[b] = store
        return store

    def _store(self, c: np.ndarray, c_tick: np.ndarray) -> dict[str, np.ndarray]:
        """Horizon data for m horizons at once: box centres ``c`` (m, P+1, 2) at
        ``t_k + i delta`` and ``c_tick`` (m, 2) at the next control tick."""
        C = self.mats.C
        half = self._half
        inner = c[:, 1:C + 1]
        R = self.R[None, :, None]
        vel = np.diff(c[:, C:], axis=1) / self.mats.delta  # tail velocities
        lower, upper = inner - half + R, inner + half - R  # (m, C, 2), Eq. (18)
        mid_lo, mid_hi, crossed = _midpoint_shrunk(lower, upper)
        zw = self.mats.zmp_weights
        columns = {
            "tail": np.einsum("i,kij->kj", self.mats.tail_weights, vel),
            "weighted_lower": np.einsum("i,kij->kj", zw, lower),
            "weighted_upper": np.einsum("i,kij->kj", zw, upper),
            "tick_lower": c_tick - half,
            "tick_upper": c_tick + half,
            "box_ok": np.all(lower <= upper + 1e-12, axis=1),
            "crossed": crossed,
            "midpoint_weighted_lower": np.einsum("i,kij->kj", zw, mid_lo),
            "midpoint_weighted_upper": np.einsum("i,kij->kj", zw, mid_hi),
            "nominal_lower": c[:, 0] - half,
            "nominal_upper": c[:, 0] + half,
            "first_lower": lower[:, 0],
            "first_upper": upper[:, 0],
        }
        scalars = np.stack([np.asarray(columns[name], dtype=float)
                            for name in HORIZON_SCALARS], axis=-1)  # (m, 2, S)
        per_axis = {"lower_by_axis": lower, "upper_by_axis": upper,
                    "midpoint_lower_by_axis": mid_lo, "midpoint_upper_by_axis": mid_hi}
        store = {name: np.ascontiguousarray(a.transpose(0, 2, 1))
                 for name, a in per_axis.items()}
        store["scalars"] = scalars
        return store

    def centres(self, t: float) -> np.ndarray:
        """Box centres at ``t + i delta``, i = 0..P, shape (P+1, 2)."""
        j = t / self._dt
        jr = int(round(j))
        last = jr + self._stride * self.mats.P
        if abs(j - jr) < 1e-9 and jr >= 0 and last < self._n_grid:
            return self._grid_centres[jr:last + 1:self._stride]
        return self.plan.zmp_centre(t + self._offsets)

    def at(self, t: float) -> HorizonData:
        """QP data at t_k = t (a view of the tick grid when t is on it)."""
        j = t / self._dt
        k = int(round(j))
        if abs(j - k) < 1e-9 and 0 <= k < self._n_pre:
            b, i = divmod(k, HORIZON_BLOCK)
            return HorizonData(t, self._blocks.get(b) or self._block(b), i)
        # off the grid: the box centre at the next control tick is linear in time within
        # [c[0], c[1]] unless a phase changes inside the first interval; evaluate it exactly
        c = self.centres(t)
        c_tick = self._centre_at(t + self._dt)
        return HorizonData(t, self._store(c[None], np.asarray(c_tick)[None]), 0)

    def _centre_at(self, t: float) -> np.ndarray:
        j = t / self._dt
        jr = int(round(j))
        if abs(j - jr) < 1e-9 and 0 <= jr < self._n_grid:
            return self._grid_centres[jr]
        return self.plan.zmp_centre(t)


def _midpoint_shrunk(lower: np.ndarray, upper: np.ndarray):
    """Bounds (m, C, 2) with every crossed sample (``lower > upper``, Eq. (17) violated)
    shrunk to its midpoint: the smallest per-sample relaxation, the same as saturating R
    at d/2. Returns ``(lower, upper, crossed_anywhere)``, the last (m, 2)."""
    crossed = lower > upper
    mid = 0.5 * (lower + upper)
    return (np.where(crossed, mid, lower), np.where(crossed, mid, upper),
            crossed.any(axis=1))


def stability_rhs(mats: HorizonMatrices, x_u, x_z, w_m, tail) -> np.ndarray:
    """Right-hand side of the stability constraint: Eq. (15) (Eq. (7) for ``w_m = 0``)."""
    return -np.asarray(tail) + mats.gain * (
        np.asarray(x_u) - np.asarray(x_z) + np.asarray(w_m) / mats.eta**2
    )


def stability_lhs_range(mats: HorizonMatrices, z0, lower, upper) -> tuple[np.ndarray, np.ndarray]:
    """Range ``[b_min, b_max]`` of the left side of (7)/(15) over ZMP trajectories that
    start at ``z0`` and satisfy the sampled (restricted) ZMP constraint (18).

    In the ZMP samples, ``sum_i e^{-i eta delta} (z_{i+1} - z_i) / delta`` has positive
    weights on ``z_1..z_C``: its extremes are at the bounds. The QP is feasible iff
    ``lower <= upper`` and ``b_min <= b <= b_max``.
    """
    w = mats.zmp_weights
    z0 = np.asarray(z0)
    b_min = w @ lower - z0 / mats.delta
    b_max = w @ upper - z0 / mats.delta
    return b_min, b_max

"""The disturbance class of Eqs. (11)-(12): members, a random generator, membership.

A disturbance ``w(t)`` (an acceleration, m/s^2, acting on the LIP as in Eq. (9)) belongs
to the class with range amplitude ``Delta^max`` and sampling interval ``delta`` if there
are mid-range values ``w_m^k`` with

* ``|w(t) - w_m^k| <= Delta^max`` for ``t`` in ``[t_k, t_{k+1})``  (Eq. 11), and
* ``|w_m^{k+1} - w_m^k| <= Delta^max``  (Eq. 12).

A :class:`Disturbance` gives ``value(t, com)``, w on both axes (a ramp's depends on where
the CoM is), and ``midrange(t)``, the w_m a perfectly informed controller would use. The
scenarios' push, ramps and known-mid-range members are in
:mod:`ismpc_edu.sim.scenario_disturbances`; adversaries in
:mod:`ismpc_edu.studies.adversaries`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.exceptions import check_range


@dataclass
class Disturbance:
    """Base class: zero disturbance on both axes."""

    def value(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        """w(t) on (x, y), m/s^2."""
        return np.zeros(2)

    def midrange(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        """The mid-range w_m of the interval containing t (known to an oracle)."""
        return self.value(t, com)

    @property
    def label(self) -> str:
        return "none"


@dataclass
class RandomClassDisturbance(Disturbance):
    """A random member of the class (11)-(12) on both axes.

    The mid-range performs a random walk with steps uniform in ``[-step, step]``,
    ``step = step_fraction * Delta^max`` (Eq. 12), held on each interval
    ``[k delta, (k+1) delta)``; the deviation ``Delta w`` is uniform in
    ``[-Delta^max, Delta^max]`` held for ``hold`` seconds (Eq. 11). With ``worst_case``
    the deviation is always at ``+-Delta^max`` with the sign of the running mid-range
    change and the mid-range changes by the full ``Delta^max`` (bang-bang).
    """

    delta_max: float = 0.08
    delta: float = 0.05
    duration: float = 10.0
    seed: int = 0
    step_fraction: float = 1.0
    hold: float = 0.01
    start: float = 0.0
    midrange_bound: float = math.inf
    worst_case: bool = False
    axes: tuple[int, ...] = (0, 1)
    _mid: np.ndarray = field(init=False, repr=False)
    _dev: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_range("delta_max", self.delta_max, 0.0, 20.0, unit="m/s^2")
        check_range("step_fraction", self.step_fraction, 0.0, 1.0)
        check_range("hold", self.hold, 1e-4, self.delta, unit="s")
        rng = np.random.default_rng(self.seed)
        n_int = int(math.ceil(self.duration / self.delta)) + 2
        n_dev = int(math.ceil(self.duration / self.hold)) + 2
        step = self.step_fraction * self.delta_max
        if self.worst_case:
            steps = step * rng.choice([-1.0, 1.0], size=(n_int, 2))
        else:
            steps = rng.uniform(-step, step, size=(n_int, 2))
        steps[0] = 0.0
        mid = np.cumsum(steps, axis=0)
        if math.isfinite(self.midrange_bound):
            # reflect into [-bound, bound]; reflection keeps |step| <= Delta^max
            b = self.midrange_bound
            mid = b - np.abs(np.mod(mid + b, 4 * b) - 2 * b) if b > 0 else mid * 0
        if self.worst_case:
            dev = self.delta_max * rng.choice([-1.0, 1.0], size=(n_dev, 2))
        else:
            dev = rng.uniform(-self.delta_max, self.delta_max, size=(n_dev, 2))
        mask = np.zeros(2, dtype=bool)
        mask[list(self.axes)] = True
        self._mid = np.where(mask, mid, 0.0)
        self._dev = np.where(mask, dev, 0.0)

    def midrange(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        if t < self.start:
            return np.zeros(2)
        k = int(math.floor((t - self.start) / self.delta + 1e-9))
        return self._mid[min(k, len(self._mid) - 1)].copy()

    def value(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        if t < self.start:
            return np.zeros(2)
        j = int(math.floor((t - self.start) / self.hold + 1e-9))
        return self.midrange(t) + self._dev[min(j, len(self._dev) - 1)]

    @property
    def label(self) -> str:
        kind = "worst-case" if self.worst_case else "random"
        return f"{kind} class member, Delta^max {self.delta_max:g} m/s^2"


@dataclass(frozen=True)
class MembershipReport:
    """Result of :func:`check_membership`.

    Attributes
    ----------
    member : bool
        The sampled signal satisfies (11) and (12) within ``tol``.
    max_deviation, max_midrange_jump : float
        ``max |w(t) - w_m^k|`` and ``max |w_m^{k+1} - w_m^k|``: the left sides of (11), (12).
    first_violation_time : float or None
        The first sample that breaks (11) or interval start that breaks (12).
    """

    member: bool
    max_deviation: float
    max_midrange_jump: float
    first_violation_time: float | None


def check_membership(
    t: np.ndarray,
    w: np.ndarray,
    delta_max: float,
    delta: float,
    w_m: np.ndarray | None = None,
    tol: float = 1e-9,
) -> MembershipReport:
    """Check that a sampled signal belongs to the class of Eqs. (11)-(12).

    Parameters
    ----------
    t, w : ndarray
        Sample times and values (one axis).
    delta_max, delta : float
        Range amplitude Delta^max and sampling interval delta.
    w_m : ndarray or None
        The mid-range per sample (constant on each interval). If None, the best
        mid-range is used: the midpoint of min and max of w on each interval (which
        minimises the deviation of (11)).
    """
    t = np.asarray(t, dtype=float)
    w = np.asarray(w, dtype=float)
    k = np.floor(t / delta + 1e-9).astype(int)
    ks, inv = np.unique(k, return_inverse=True)
    if w_m is None:
        lo = np.full(ks.size, np.inf)
        hi = np.full(ks.size, -np.inf)
        np.minimum.at(lo, inv, w)
        np.maximum.at(hi, inv, w)
        mids = (lo + hi) / 2
    else:
        w_m = np.asarray(w_m, dtype=float)
        mids = np.zeros(ks.size)
        mids[inv] = w_m
    dev = np.abs(w - mids[inv])
    jumps = np.abs(np.diff(mids))
    consecutive = np.diff(ks) == 1
    jumps = np.where(consecutive, jumps, 0.0)
    bad_dev = np.nonzero(dev > delta_max + tol)[0]
    bad_jump = np.nonzero(jumps > delta_max + tol)[0]
    times = []
    if bad_dev.size:
        times.append(t[bad_dev[0]])
    if bad_jump.size:
        times.append(ks[bad_jump[0] + 1] * delta)
    return MembershipReport(
        member=not times,
        max_deviation=float(dev.max()) if dev.size else 0.0,
        max_midrange_jump=float(jumps.max()) if jumps.size else 0.0,
        first_violation_time=float(min(times)) if times else None,
    )

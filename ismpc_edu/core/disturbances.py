"""The disturbance class of Eqs. (11)-(12) and generators of its members.

A disturbance ``w(t)`` (an acceleration, m/s^2, acting on the LIP as in Eq. (9)) belongs
to the class with range amplitude ``Delta^max`` and sampling interval ``delta`` if there
are mid-range values ``w_m^k`` with

* ``|w(t) - w_m^k| <= Delta^max`` for ``t`` in ``[t_k, t_{k+1})``  (Eq. 11), and
* ``|w_m^{k+1} - w_m^k| <= Delta^max``  (Eq. 12).

Generators return a :class:`Disturbance`: ``value(t, com)`` gives w on both axes (the
ramp disturbance depends on where the CoM is), ``midrange(t)`` the mid-range w_m that a
perfectly informed controller would use.

:class:`MidrangeDisturbance` builds a member from a known mid-range (constant, or a random
walk) plus a deviation within ``+-Delta^max``. Adversaries, class members chosen against
the controller, are in :mod:`ismpc_edu.studies.adversaries`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.exceptions import ParameterError, check_range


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
class ConstantPush(Disturbance):
    """Constant push from ``start`` on: ``w = acceleration`` along ``axis`` (Sect. IV, Sim. 1).

    The paper's lateral push is 3.2 N, i.e. w = 0.71 m/s^2 on its 4.5 kg nominal NAO.
    A positive acceleration on axis 1 pushes towards +y (to the left of the robot),
    i.e. the push comes from the right.
    """

    acceleration: float = 0.71
    start: float = 2.5
    axis: int = 1
    duration: float = math.inf

    def __post_init__(self) -> None:
        check_range("acceleration", self.acceleration, -20.0, 20.0, unit="m/s^2")
        check_range("start", self.start, 0.0, None, unit="s")
        if self.axis not in (0, 1):
            raise ParameterError(f"axis must be 0 (x) or 1 (y), got {self.axis!r}")

    def value(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        w = np.zeros(2)
        if self.start <= t < self.start + self.duration:
            w[self.axis] = self.acceleration
        return w

    @property
    def label(self) -> str:
        return f"push {self.acceleration:g} m/s^2 on {'xy'[self.axis]} from {self.start:g} s"


@dataclass
class RampTerrain(Disturbance):
    """Sequence of ramps along x: ramp j spans ``[edges[j], edges[j+1])`` with slope
    ``slopes_deg[j]``; walking uphill (positive slope) decelerates the CoM:
    ``w_x = -g sin(theta)`` (Sect. IV, Sim. 2: |theta| <= 1.6 deg, so |w| <= 0.28 m/s^2).
    """

    edges: np.ndarray = field(default_factory=lambda: np.array([-10.0, 10.0]))
    slopes_deg: np.ndarray = field(default_factory=lambda: np.array([0.0]))
    gravity: float = 9.81

    def __post_init__(self) -> None:
        self.edges = np.asarray(self.edges, dtype=float)
        self.slopes_deg = np.asarray(self.slopes_deg, dtype=float)
        if self.edges.size != self.slopes_deg.size + 1:
            raise ParameterError("edges must have one more entry than slopes_deg")
        if np.any(np.diff(self.edges) <= 0):
            raise ParameterError("edges must be strictly increasing")
        if np.any(np.abs(self.slopes_deg) >= 45):
            raise ParameterError("slopes_deg must be in (-45, 45) degrees")

    @classmethod
    def random(cls, max_slope_deg: float = 1.6, ramp_length: float = 0.25,
               length: float = 3.0, seed: int = 0, start: float = 0.1) -> RampTerrain:
        """Ramps of random slope uniformly in ``[-max_slope_deg, max_slope_deg]``; flat
        before ``start`` (so the robot starts on flat ground)."""
        check_range("max_slope_deg", max_slope_deg, 0.0, 45.0, high_open=True, unit="deg")
        check_range("ramp_length", ramp_length, 0.01, 100.0, unit="m")
        rng = np.random.default_rng(seed)
        n = int(math.ceil(length / ramp_length))
        edges = np.concatenate([[-10.0], start + ramp_length * np.arange(n + 1), [100.0]])
        slopes = np.concatenate([[0.0], rng.uniform(-max_slope_deg, max_slope_deg, n), [0.0]])
        return cls(edges=edges, slopes_deg=slopes)

    def slope_at(self, x: float) -> float:
        j = int(np.clip(np.searchsorted(self.edges, x, side="right") - 1, 0,
                        self.slopes_deg.size - 1))
        return float(self.slopes_deg[j])

    def value(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        x = 0.0 if com is None else float(com[0])
        return np.array([-self.gravity * math.sin(math.radians(self.slope_at(x))), 0.0])

    def midrange(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        """Unknown slope: the mid-range is 0 (the paper's w_m^i = 0)."""
        return np.zeros(2)

    @property
    def label(self) -> str:
        return f"ramps within +-{np.max(np.abs(self.slopes_deg)):.2g} deg"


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
        Whether the sampled signal satisfies (11) and (12) within ``tol``.
    max_deviation : float
        ``max |w(t) - w_m^k|`` over all samples (Eq. 11's left side).
    max_midrange_jump : float
        ``max |w_m^{k+1} - w_m^k|`` (Eq. 12's left side).
    first_violation_time : float or None
        Time of the first sample that breaks (11) or interval start that breaks (12).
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


# ------------------------------------------------------------ known mid-range (notebooks)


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
    midrange_bound : float
        The varying part of the mid-range is reflected into ``[-bound, bound]`` (keeps a
        long worst-case walk on screen; every jump stays within Delta^max).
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
    midrange_bound: float = math.inf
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
            midrange_bound=self.midrange_bound,
        )

    @property
    def ramp_intervals(self) -> int:
        """Number of intervals delta the onset ramp of ``w_m`` takes (0 for a step)."""
        if self.onset != "ramp" or self.delta_max <= 0 or self.w_m == 0:
            return 0
        return max(int(math.ceil(abs(self.w_m) / self.delta_max - 1e-9)) - 1, 0)

    def push_at(self, t: float) -> float:
        """The constant part ``w_m`` on ``axis`` at t, with its onset ramp (0 before
        ``start``), m/s^2."""
        if t < self.start:
            return 0.0
        if self.onset == "ramp" and self.delta_max > 0:
            k = math.floor((t - self.start) / self.delta + 1e-9)
            return math.copysign(min(abs(self.w_m), (k + 1) * self.delta_max), self.w_m)
        return self.w_m

    # value and midrange are called every tick of a closed loop: the push is added to
    # the member's fresh array on its axis only (the other axis gets 0 + 0 either way),
    # with no array of its own: 500 ticks of both took 1.86-2.03 ms, now 1.41-1.44 ms
    # (notebook 04's 5 s loop: ~18 ms)
    def value(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        w = self._member.value(t, com)
        w[self.axis] = self.push_at(t) + w[self.axis]
        return w

    def midrange_at(self, t: float) -> np.ndarray:
        """The mid-range w_m^k of the interval containing t (both axes)."""
        w = self._member.midrange(t)
        w[self.axis] = self.push_at(t) + w[self.axis]
        return w

    def midrange(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        return self.midrange_at(t)

    @property
    def label(self) -> str:
        kind = "worst-case" if self.worst_case else "random"
        mid = "varying" if self.varying else "constant"
        return (f"{kind} class member, {mid} mid-range {self.w_m:g} m/s^2, "
                f"Delta^max {self.delta_max:g} m/s^2 on {'xy'[self.axis]}")


# --------------------------------------------------------------------------- one run

"""The disturbances the scenarios apply: the paper's push and ramps (Sect. IV), and members
of the class (11)-(12) with a known mid-range (the notebooks' sliders).

Each is a :class:`~ismpc_edu.core.disturbances.Disturbance`; the class itself, its random
members and the membership check are in :mod:`ismpc_edu.core.disturbances`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.disturbances import Disturbance, RandomClassDisturbance
from ismpc_edu.core.exceptions import ParameterError, check_range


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

    # called every tick: the push is added on its axis to the member's fresh array (the
    # other axis gets 0 + 0 either way), allocating no array of its own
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

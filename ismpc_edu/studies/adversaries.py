"""Adversaries: members of the class (11)-(12) chosen *against* the controller.

For the adversarial study of Props. 1-2 (:mod:`ismpc_edu.studies.adversarial_study`):
:class:`GreedyAdversary` (one delta ahead), :class:`RecedingAdversary` (several delta
ahead, simulating the controller's answers) and :class:`FootstepBangBang` (sign flipped at
every change of support); see :func:`make_adversary`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ismpc_edu.core.disturbances import Disturbance
from ismpc_edu.core.exceptions import ParameterError, check_range
from ismpc_edu.core.feasibility import feasibility_region

#
# Members of the class (11)-(12) chosen against the controller. ``w`` is held constant on
# each interval [t_k, t_{k+1}) (the worst case of gamma, Eq. (A10) of
# docs/theorem_derivation.md, is a constant Delta w = +-Delta^max, so holding loses
# nothing) and the mid-range moves by at most Delta^max per interval (Eq. 12), or stays at
# ``w_m0`` with ``proposition=2``. A reactive adversary is driven interval by interval by
# :func:`ismpc_edu.studies.adversarial_study.run_adversary` (MPC re-solved every delta); afterwards
# ``value``/``midrange`` replay what it chose, so :func:`check_membership` applies.


@dataclass
class Adversary(Disturbance):
    """Base of the adversaries: records per interval ``k`` the mid-range ``w_m^k`` and the
    deviation ``Delta w^k`` (both axes) and replays them.

    Parameters
    ----------
    delta_max, delta : float
        Range amplitude Delta^max (m/s^2) and interval delta (s) of the class.
    proposition : int
        1: the mid-range may step by +-Delta^max per interval (Eq. 12, Prop. 1);
        2: it stays at ``w_m0`` (Prop. 2).
    start : float
        No disturbance (and mid-range ``w_m0``) before ``start`` (s).
    axes : tuple of int
        Axes the adversary acts on (0: x, 1: y).
    seed : int
        Breaks ties between equally bad choices (and sets the first signs).
    w_m0 : float
        Initial mid-range on the attacked axes (m/s^2).
    """

    delta_max: float = 0.05
    delta: float = 0.05
    proposition: int = 1
    start: float = 0.5
    axes: tuple[int, ...] = (0, 1)
    seed: int = 0
    w_m0: float = 0.0
    _mid: list = field(init=False, repr=False)
    _dev: list = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_range("delta_max", self.delta_max, 0.0, 20.0, unit="m/s^2")
        check_range("delta", self.delta, 1e-4, 1.0, unit="s")
        check_range("start", self.start, 0.0, None, unit="s")
        check_range("w_m0", self.w_m0, -20.0, 20.0, unit="m/s^2")
        if self.proposition not in (1, 2):
            raise ParameterError(f"proposition must be 1 or 2, got {self.proposition!r}")
        if not set(self.axes) <= {0, 1} or not self.axes:
            raise ParameterError(f"axes must be a non-empty subset of (0, 1), got {self.axes!r}")
        self._mask = np.zeros(2, dtype=bool)
        self._mask[list(self.axes)] = True
        self.reset()

    def reset(self) -> None:
        """Forget the recorded choices (a new run)."""
        self._rng = np.random.default_rng(self.seed)
        self._mid = []
        self._dev = []

    # --- bookkeeping
    def interval(self, t: float) -> int:
        return int(math.floor(t / self.delta + 1e-9))

    def current_midrange(self) -> np.ndarray:
        """``w_m^k`` of the next interval to be decided (what the controller is told)."""
        if not self._mid:
            return np.where(self._mask, self.w_m0, 0.0)
        return self._next_mid.copy()

    def commit(self, deviation: np.ndarray, next_midrange: np.ndarray) -> None:
        """Record ``Delta w^k`` for the current interval and ``w_m^{k+1}``."""
        self._mid.append(self.current_midrange())
        self._dev.append(np.where(self._mask, deviation, 0.0))
        self._next_mid = np.where(self._mask, next_midrange, 0.0)

    def active(self, t: float) -> bool:
        return t >= self.start - 1e-9

    def midrange_options(self, w_m: np.ndarray) -> list[np.ndarray]:
        """Admissible ``w_m^{k+1}`` at the vertices of Eq. (12) (or ``w_m`` for Prop. 2)."""
        if self.proposition == 2:
            return [w_m.copy()]
        return [w_m - self.delta_max, w_m + self.delta_max]

    # --- replay
    def midrange(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        k = self.interval(t)
        if not self._mid or k < 0:
            return self.current_midrange()
        return self._mid[min(k, len(self._mid) - 1)].copy()

    def value(self, t: float, com: np.ndarray | None = None) -> np.ndarray:
        k = self.interval(t)
        if not self._dev or k < 0:
            return self.current_midrange()
        k = min(k, len(self._dev) - 1)
        return self._mid[k] + self._dev[k]

    def decide(self, t: float, state: np.ndarray, w_m: np.ndarray, out, ctrl,
               model) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - abstract
        """``(Delta w^k, w_m^{k+1})`` for the interval starting at ``t``."""
        raise NotImplementedError

    def _pick(self, scores: np.ndarray) -> np.ndarray:
        """Per axis, the index of the smallest score (n_options, 2); ties at random."""
        best = scores.min(axis=0)
        idx = np.empty(2, dtype=int)
        for j in range(2):
            ties = np.nonzero(scores[:, j] <= best[j] + 1e-15)[0]
            idx[j] = ties[self._rng.integers(ties.size)] if ties.size > 1 else ties[0]
        return idx


def next_margins(ctrl, t_next: float, states: np.ndarray, w_m_next: np.ndarray) -> np.ndarray:
    """Margins ``min(x_u^M - x_u, x_u - x_u^m)`` of x_u to the edge of the region (21) at
    ``t_next`` for candidate states ``(n, 3, 2)`` and mid-ranges ``(n, 2)``: ``(n, 2)``."""
    hz = ctrl.builder.at(t_next)
    shift = w_m_next if ctrl.use_midrange else np.zeros_like(w_m_next)
    reg = feasibility_region(ctrl.builder, hz, states[:, 2], shift)
    x_u = states[:, 0] + states[:, 1] / ctrl.mats.eta
    m = np.minimum(reg.upper - x_u, x_u - reg.lower)
    return np.where(reg.empty, -np.inf, m)


@dataclass
class GreedyAdversary(Adversary):
    """One step ahead: knowing the controller's input ``xdot_z^k`` (it is a deterministic
    function of the state it is given), choose ``Delta w^k = +-Delta^max`` and
    ``w_m^{k+1}`` (a vertex of Eq. 12) that minimise the margin of ``x_u^{k+1}`` to the
    edge of the region (21) at ``t_{k+1}``. The margin is affine in both choices on each
    side, so the vertices suffice."""

    def decide(self, t, state, w_m, out, ctrl, model):
        zero = np.zeros(2)
        if not self.active(t):
            return zero, w_m.copy()
        options = [(s * self.delta_max, m) for s in (-1.0, 1.0)
                   for m in self.midrange_options(w_m)]
        states = np.stack([model.step(state, out.zmp_velocity, w_m + dw) for dw, _ in options])
        mids = np.stack([m for _, m in options])
        scores = next_margins(ctrl, t + self.delta, states, mids)
        idx = self._pick(scores)
        cols = np.arange(2)
        dws = np.array([dw for dw, _ in options])
        return dws[idx], mids[idx, cols]

    @property
    def label(self) -> str:
        return f"greedy adversary (Prop. {self.proposition}), Delta^max {self.delta_max:g}"


@dataclass
class RecedingAdversary(Adversary):
    """``lookahead`` intervals ahead: over every sequence of vertex choices (Delta w and,
    for Prop. 1, the mid-range step) of that length, simulating the controller's response
    at each intermediate step, take the first choice of the sequence whose smallest margin
    along the way is the smallest. Both axes are searched at once (they are decoupled:
    the same sequence index is applied to both and the best is picked per axis)."""

    lookahead: int = 3

    def __post_init__(self) -> None:
        check_range("lookahead", self.lookahead, 1, 6)
        super().__post_init__()

    def _options(self, w_m):
        return [(s * self.delta_max, m) for s in (-1.0, 1.0)
                for m in self.midrange_options(w_m)]

    def _worst(self, t, state, w_m, out, ctrl, model, depth):
        """(n_options, 2) smallest margin along the worst continuation of each option."""
        options = self._options(w_m)
        states = np.stack([model.step(state, out.zmp_velocity, w_m + dw) for dw, _ in options])
        mids = np.stack([m for _, m in options])
        t1 = t + self.delta
        scores = next_margins(ctrl, t1, states, mids)
        if depth <= 1:
            return scores
        n_events = len(ctrl.events)
        for i in range(len(options)):
            out1 = ctrl.step(t1, states[i], mids[i])
            del ctrl.events[n_events:]  # a hypothetical step: not a recorded event
            deeper = self._worst(t1, states[i], mids[i], out1, ctrl, model, depth - 1)
            scores[i] = np.minimum(scores[i], deeper.min(axis=0))
        return scores

    def decide(self, t, state, w_m, out, ctrl, model):
        if not self.active(t):
            return np.zeros(2), w_m.copy()
        options = self._options(w_m)
        idx = self._pick(self._worst(t, state, w_m, out, ctrl, model, self.lookahead))
        dws = np.array([dw for dw, _ in options])
        mids = np.stack([m for _, m in options])
        return dws[idx], mids[idx, np.arange(2)]

    @property
    def label(self) -> str:
        return (f"receding-horizon adversary ({self.lookahead} delta ahead, Prop. "
                f"{self.proposition}), Delta^max {self.delta_max:g}")


@dataclass
class FootstepBangBang(Adversary):
    """Bang-bang timed by the footsteps, not reactive: ``Delta w = sigma Delta^max`` and
    (Prop. 1) ``w_m^{k+1} = w_m^k + sigma Delta^max``, where the sign sigma flips at every
    change of support (each start of a double support of ``plan``), ``lag`` intervals
    later; the seed picks the first sign per axis. A pure function of time: it also runs
    in :func:`ismpc_edu.sim.simulate.simulate_lip` at any control rate.

    ``lag`` None: drawn from the seed in ``[0, (T_ss + T_ds) / delta)``.
    """

    plan: Any = None  # a FootstepPlan (required)
    lag: int | None = None
    duration: float = 20.0

    def __post_init__(self) -> None:
        if self.plan is None:
            raise ParameterError("plan must be a FootstepPlan (the footstep timing)")
        super().__post_init__()
        rng = np.random.default_rng(self.seed)
        g = self.plan.gait
        period = max(int(round((g.single_support + g.double_support) / self.delta)), 1)
        lag = int(rng.integers(period)) if self.lag is None else int(self.lag)
        first = rng.choice([-1.0, 1.0], size=2)
        n = int(math.ceil(self.duration / self.delta)) + 2
        t = self.delta * np.arange(n)
        flips = np.array([ph.t_start for ph in self.plan.phases if ph.kind == "ds"])
        count = np.searchsorted(flips + lag * self.delta, t + 1e-9, side="right")
        sign = first[None, :] * np.where(count % 2 == 0, 1.0, -1.0)[:, None]
        on = (t >= self.start - 1e-9)[:, None] & self._mask[None, :]
        dev = np.where(on, sign * self.delta_max, 0.0)
        steps = dev if self.proposition == 1 else np.zeros_like(dev)
        base = np.where(self._mask, self.w_m0, 0.0)
        mid = base + np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)[:-1]])
        self._table = (mid, dev)
        self.lag_used = lag

    def decide(self, t, state, w_m, out, ctrl, model):
        k = self.interval(t)
        mid, dev = self._table
        k = min(k, len(dev) - 2)
        return dev[k].copy(), mid[k + 1].copy()

    def midrange(self, t, com=None):
        mid, _ = self._table
        return mid[min(max(self.interval(t), 0), len(mid) - 1)].copy()

    def value(self, t, com=None):
        mid, dev = self._table
        k = min(max(self.interval(t), 0), len(mid) - 1)
        return mid[k] + dev[k]

    def current_midrange(self) -> np.ndarray:
        mid, _ = self._table
        return mid[min(len(self._mid), len(mid) - 1)].copy()

    @property
    def label(self) -> str:
        return (f"footstep-timed bang-bang (Prop. {self.proposition}, lag {self.lag_used}), "
                f"Delta^max {self.delta_max:g}")


ADVERSARIES = ("greedy", "receding", "footstep")


def make_adversary(kind: str, plan, delta_max: float, delta: float, proposition: int,
                   seed: int = 0, start: float = 0.5, **kw) -> Adversary:
    """One of :data:`ADVERSARIES`, seeded."""
    common = dict(delta_max=delta_max, delta=delta, proposition=proposition, seed=seed,
                  start=start, **kw)
    if kind == "greedy":
        return GreedyAdversary(**common)
    if kind == "receding":
        return RecedingAdversary(**common)
    if kind == "footstep":
        return FootstepBangBang(plan=plan, **common)
    raise ParameterError(f"adversary must be one of {ADVERSARIES}, got {kind!r}")

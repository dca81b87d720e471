"""Footstep plan with constant orientation, its timing, and the ZMP bounds of Eq. (5).

Timeline with initial feet ``L0, R0`` and support feet ``s_0 .. s_N`` (``s_0`` one of
the initial feet): an initial double support ``[0, T_ids)`` moves the ZMP box centre
linearly from the midpoint of ``L0, R0`` to ``s_0`` (the *moving constraint* of [5]); then
for each j a single support on ``s_j`` (``T_ss``) and a double support (``T_ds``) moving
the centre to ``s_{j+1}``; a final double support (``T_fds``) moves it to the midpoint of
``s_{N-1}, s_N``, where it stays. The centre is continuous and piecewise linear
(``np.interp``); the box has the constant size d of Eq. (5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import GaitParams


@dataclass(frozen=True)
class Footstep:
    """A footstep: the centre of its ZMP box / sole on the ground, and which foot."""

    x: float
    y: float
    side: str  # "L" or "R"

    def __post_init__(self) -> None:
        if self.side not in ("L", "R"):
            raise ParameterError(f"side must be 'L' or 'R', got {self.side!r}")


@dataclass(frozen=True)
class Phase:
    """One phase, ``kind`` ``"ss"`` or ``"ds"``, on ``[t_start, t_end)``: ``support`` indexes
    ``FootstepPlan.supports`` (in a double support the foot left, ``target`` the next;
    ``-1``: the initial/final midpoint)."""

    kind: str
    t_start: float
    t_end: float
    support: int
    target: int


class FootstepPlan:
    """A footstep plan and its ZMP-constraint timeline.

    Parameters
    ----------
    initial_left, initial_right : Footstep
        Where the feet are at t = 0.
    supports : list of Footstep
        Support feet s_0 .. s_N in order; consecutive ones must alternate sides and
        ``s_0`` must be one of the initial feet.
    gait : GaitParams
        Timing (single/double support, initial/final double support) and box size d.
    """

    def __init__(
        self,
        initial_left: Footstep,
        initial_right: Footstep,
        supports: list[Footstep],
        gait: GaitParams,
    ) -> None:
        if not supports:
            raise ParameterError("supports must hold at least one footstep")
        for a, b in zip(supports[:-1], supports[1:], strict=True):
            if a.side == b.side:
                raise ParameterError("supports must alternate sides (L, R, L, ...)")
        first = initial_left if supports[0].side == "L" else initial_right
        if abs(first.x - supports[0].x) > 1e-12 or abs(first.y - supports[0].y) > 1e-12:
            raise ParameterError("supports[0] must be the initial foot of the same side")
        self.initial_left = initial_left
        self.initial_right = initial_right
        self.supports = list(supports)
        self.gait = gait
        self._build_timeline()

    # ------------------------------------------------------------------ construction
    @classmethod
    def generate(cls, gait: GaitParams, first_support: str = "R") -> FootstepPlan:
        """Straight walk: ``gait.n_steps`` steps of ``step_length``, feet ``step_width``
        apart; the last step brings the feet side by side."""
        half = gait.step_width / 2.0
        left = Footstep(0.0, half, "L")
        right = Footstep(0.0, -half, "R")
        supports = [right if first_support == "R" else left]
        side = supports[0].side
        for j in range(1, gait.n_steps + 1):
            side = "L" if side == "R" else "R"
            x = gait.step_length * min(j, gait.n_steps - 1) if gait.n_steps > 1 else 0.0
            supports.append(Footstep(x, half if side == "L" else -half, side))
        return cls(left, right, supports, gait)

    @classmethod
    def from_list(
        cls, steps: list[tuple[float, float, str]], gait: GaitParams
    ) -> FootstepPlan:
        """Plan from ``[(x, y, side), ...]``: the first two entries are the initial feet
        (one L, one R), the rest are the footsteps in order; the first support is the
        initial foot of the side opposite to the first footstep."""
        if len(steps) < 3:
            raise ParameterError("steps needs the two initial feet and at least one footstep")
        feet = [Footstep(*s) for s in steps]
        init = {feet[0].side: feet[0], feet[1].side: feet[1]}
        if set(init) != {"L", "R"}:
            raise ParameterError("the first two steps must be one 'L' and one 'R' foot")
        nxt = feet[2]
        first = init["L" if nxt.side == "R" else "R"]
        return cls(init["L"], init["R"], [first, *feet[2:]], gait)

    def _build_timeline(self) -> None:
        g = self.gait
        mid0 = np.array(
            [(self.initial_left.x + self.initial_right.x) / 2,
             (self.initial_left.y + self.initial_right.y) / 2]
        )
        times = [0.0]
        centres = [mid0]
        phases: list[Phase] = []
        t = g.initial_double_support
        times.append(t)
        centres.append(np.array([self.supports[0].x, self.supports[0].y]))
        phases.append(Phase("ds", 0.0, t, -1, 0))
        n = len(self.supports)
        for j, s in enumerate(self.supports):
            p = np.array([s.x, s.y])
            t_end = t + g.single_support
            phases.append(Phase("ss", t, t_end, j, j))
            times.append(t_end)
            centres.append(p)
            t = t_end
            if j + 1 < n:
                t_end = t + g.double_support
                nxt = self.supports[j + 1]
                phases.append(Phase("ds", t, t_end, j, j + 1))
                times.append(t_end)
                centres.append(np.array([nxt.x, nxt.y]))
                t = t_end
        last = self.supports[-1]
        other = self.supports[-2] if n > 1 else (
            self.initial_left if last.side == "R" else self.initial_right
        )
        mid_end = np.array([(last.x + other.x) / 2, (last.y + other.y) / 2])
        t_end = t + g.final_double_support
        phases.append(Phase("ds", t, t_end, n - 1, -1))
        times.append(t_end)
        centres.append(mid_end)
        self.breakpoints = np.array(times)
        self.centre_points = np.vstack(centres)  # (n_break, 2)
        self.phases = phases
        self.duration = float(t_end)

    # ------------------------------------------------------------------ evaluation
    def zmp_centre(self, t) -> np.ndarray:
        """Centre of the ZMP box at time(s) t; shape ``t.shape + (2,)`` for (x, y)."""
        t = np.asarray(t, dtype=float)
        cx = np.interp(t, self.breakpoints, self.centre_points[:, 0])
        cy = np.interp(t, self.breakpoints, self.centre_points[:, 1])
        return np.stack([cx, cy], axis=-1)

    def zmp_bounds(self, t) -> tuple[np.ndarray, np.ndarray]:
        """ZMP bounds ``(x_z^m, x_z^M)`` of Eq. (5), each of shape ``t.shape + (2,)``."""
        c = self.zmp_centre(t)
        h = self.gait.zmp_box / 2.0
        return c - h, c + h

    def zmp_velocity_tail(self, t_k: float, C: int, P: int, delta: float) -> np.ndarray:
        """Anticipative tail (Sect. II-B): the conjectured ZMP velocities ``i = C .. P-1``,
        (P - C, 2), slopes of the box centre over ``[t_k + i delta, t_k + (i+1) delta]``."""
        tau = t_k + delta * np.arange(C, P + 1)
        c = self.zmp_centre(tau)
        return np.diff(c, axis=0) / delta

    def max_centre_speed(self) -> np.ndarray:
        """Largest ZMP-box-centre speed of the plan per axis, (2,): v_z^max of the tail,
        used by mu^max in the proof of Prop. 1."""
        dt = np.diff(self.breakpoints)
        dc = np.abs(np.diff(self.centre_points, axis=0))
        keep = dt > 0
        return (dc[keep] / dt[keep, None]).max(axis=0)

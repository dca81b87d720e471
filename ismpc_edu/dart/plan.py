"""The footstep plan as the full-body walker needs it: feet poses and swing timing.

This is the walker's own small description (so the DART side can be used and tested without
the IS-MPC core); :mod:`ismpc_edu.dart.simulate_dart` builds one from the core's plan.

Timing convention: an initial double support ``[0, t_start)``; then step ``j`` (0-based)
swings foot ``steps[j].side`` over ``[t_lift_j, t_land_j)`` (single support on the other
foot), followed by a double support until the next lift-off.  With the regular timing
``t_lift_j = t_start + j (t_ss + t_ds)`` and ``t_land_j = t_lift_j + t_ss``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.dart.geometry import Pose, rpy_matrix

__all__ = ["Footstep", "WalkPlan", "PhaseInfo"]


@dataclass(frozen=True)
class Footstep:
    """A foot placement: side, sole-frame origin (world), yaw and terrain pitch/roll.

    Attributes
    ----------
    side : str
        ``"L"`` or ``"R"``.
    position : tuple of float
        ``(x, y, z)`` of the sole frame origin (the ankle projection on the sole), m.
    yaw, pitch, roll : float
        Sole orientation, rad (``pitch``/``roll`` follow the terrain; 0 on flat ground).
    """

    side: str
    position: tuple[float, float, float]
    yaw: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0

    def __post_init__(self) -> None:
        if self.side not in ("L", "R"):
            raise ParameterError(f"side must be 'L' or 'R', got {self.side!r}")
        if len(self.position) != 3:
            raise ParameterError(f"position must be (x, y, z) (3 numbers), got {self.position!r}")

    @property
    def pose(self) -> Pose:
        """The sole-frame pose."""
        return Pose(np.asarray(self.position, dtype=float),
                    rpy_matrix(self.roll, self.pitch, self.yaw))


@dataclass(frozen=True)
class PhaseInfo:
    """Gait phase at one instant.

    Attributes
    ----------
    step : int
        Index of the current or last started step (-1 during the initial double support).
    swing : str or None
        Side of the swinging foot, ``None`` in double support.
    t0, t1 : float
        Start and end of the current phase (``t1 = inf`` for the final double support).
    """

    step: int
    swing: str | None
    t0: float
    t1: float


@dataclass(frozen=True)
class WalkPlan:
    """Initial feet, the sequence of steps and the swing timing.

    Attributes
    ----------
    left_start, right_start : Footstep
        Feet at ``t = 0``.
    steps : tuple of Footstep
        Successive foot placements; each moves the foot of its ``side``.
    t_start : float
        Initial double support, s.
    t_ss, t_ds : float
        Single and double support durations, s (paper: 0.3 and 0.2).
    swing_height : float
        Swing apex height, m.
    swing_times : tuple of (float, float), optional
        Explicit ``(t_lift, t_land)`` per step (overrides the regular timing).
    """

    left_start: Footstep
    right_start: Footstep
    steps: tuple[Footstep, ...]
    t_start: float = 1.0
    t_ss: float = 0.3
    t_ds: float = 0.2
    swing_height: float = 0.02
    swing_times: tuple[tuple[float, float], ...] | None = None
    _times: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.left_start.side != "L" or self.right_start.side != "R":
            raise ParameterError("left_start must be an 'L' footstep and right_start an 'R' one, "
                                 f"got left_start.side={self.left_start.side!r}, "
                                 f"right_start.side={self.right_start.side!r}")
        if self.swing_times is not None:
            times = np.array(self.swing_times, dtype=float).reshape(-1, 2)
            if len(times) != len(self.steps):
                raise ParameterError(f"swing_times must hold one (t_lift, t_land) per step "
                                     f"({len(self.steps)} steps), got {len(times)} pairs")
        else:
            j = np.arange(len(self.steps))
            lift = self.t_start + j * (self.t_ss + self.t_ds)
            times = np.column_stack([lift, lift + self.t_ss])
        bad = np.flatnonzero((times[:, 1] <= times[:, 0])
                             | np.r_[False, times[1:, 0] < times[:-1, 1]])
        if len(bad):
            i = int(bad[0])
            raise ParameterError(
                "swing intervals (t_lift, t_land) must have t_land > t_lift and not overlap "
                "the previous one (set by swing_times, or t_start, t_ss, t_ds), got step "
                f"{i}: {tuple(float(t) for t in times[i])}"
                + (f" after {tuple(float(t) for t in times[i - 1])}" if i else ""))
        object.__setattr__(self, "_times", times)

    @classmethod
    def straight(cls, n_steps: int, step_length: float, step_width: float = 0.10,
                 first: str = "L", last_step_closes: bool = True, **kw) -> WalkPlan:
        """A straight walk along ``+x`` from feet side by side.

        Step ``j`` puts its foot ``(j + 1) * step_length`` ahead of the start (the first
        step is a half stride); with ``last_step_closes`` the final step brings the feet
        side by side again.
        """
        half = step_width / 2.0
        left0 = Footstep("L", (0.0, half, 0.0))
        right0 = Footstep("R", (0.0, -half, 0.0))
        steps = []
        side = first
        for j in range(n_steps):
            x = (j + 1) * step_length
            if last_step_closes and j == n_steps - 1:
                x = j * step_length
            steps.append(Footstep(side, (x, half if side == "L" else -half, 0.0)))
            side = "R" if side == "L" else "L"
        return cls(left0, right0, tuple(steps), **kw)

    def on_terrain(self, terrain) -> WalkPlan:
        """The same plan with every footstep's ``z`` and ``pitch`` set by the terrain.

        ``terrain.sole_placement(x)`` gives the height of the sole frame and the slope
        angle of the sole at a footstep's ``x`` (e.g.
        :meth:`ismpc_edu.dart.world.RampTerrain.sole_placement`).
        """
        def put(f: Footstep) -> Footstep:
            x, y, _ = f.position
            z, angle = terrain.sole_placement(x)
            return replace(f, position=(x, y, float(z)), pitch=-float(angle))

        return replace(self, left_start=put(self.left_start), right_start=put(self.right_start),
                       steps=tuple(put(s) for s in self.steps))

    @property
    def times(self) -> np.ndarray:
        """``(n_steps, 2)`` array of ``(t_lift, t_land)``."""
        return self._times

    @property
    def duration(self) -> float:
        """Time of the last touch-down plus one double support."""
        return float(self._times[-1, 1] + self.t_ds) if len(self.steps) else self.t_start

    def phase(self, t: float) -> PhaseInfo:
        """The gait phase at time ``t``."""
        tm = self._times
        j = int(np.searchsorted(tm[:, 0], t, side="right")) - 1 if len(tm) else -1
        if j < 0:
            t1 = float(tm[0, 0]) if len(tm) else np.inf
            return PhaseInfo(-1, None, 0.0, t1)
        if t < tm[j, 1]:
            return PhaseInfo(j, self.steps[j].side, float(tm[j, 0]), float(tm[j, 1]))
        t1 = float(tm[j + 1, 0]) if j + 1 < len(tm) else np.inf
        return PhaseInfo(j, None, float(tm[j, 1]), t1)

    def feet_before(self, j: int) -> tuple[Footstep, Footstep]:
        """Left and right footsteps in place before step ``j`` lifts off."""
        left, right = self.left_start, self.right_start
        for s in self.steps[:max(j, 0)]:
            if s.side == "L":
                left = s
            else:
                right = s
        return left, right

    def steps_completed(self, t: float) -> int:
        """Number of steps whose touch-down time is ``<= t``."""
        return int(np.sum(self._times[:, 1] <= t)) if len(self.steps) else 0

    def zmp_reference(self, t: np.ndarray) -> np.ndarray:
        """A simple ZMP reference for demos: midpoint of the feet at the start, on the
        support foot in single support, moving linearly between the feet in double support,
        back to the feet midpoint after the last step.  Shape ``(len(t), 2)``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        knots_t: list[float] = [0.0]
        l0, r0 = self.left_start.position, self.right_start.position
        mid0 = 0.5 * (np.array(l0[:2]) + np.array(r0[:2]))
        knots_p: list[np.ndarray] = [mid0]
        for j, (t_l, t_d) in enumerate(self._times):
            left, right = self.feet_before(j)
            support = right if self.steps[j].side == "L" else left
            knots_t += [float(t_l), float(t_d)]
            knots_p += [np.array(support.position[:2])] * 2
        lf, rf = self.feet_before(len(self.steps))
        end = 0.5 * (np.array(lf.position[:2]) + np.array(rf.position[:2]))
        knots_t.append(float(self._times[-1, 1] + self.t_ds) if len(self.steps) else 1.0)
        knots_p.append(end)
        if len(self.steps) and self.t_start > 0:
            # hold the midpoint for the first part of the initial double support
            knots_t.insert(1, 0.5 * float(self._times[0, 0]))
            knots_p.insert(1, mid0)
        kt, kp = np.array(knots_t), np.array(knots_p)
        return np.column_stack([np.interp(t, kt, kp[:, 0]), np.interp(t, kt, kp[:, 1])])

"""The support-sole frame in which the controller's LIP is written (see
:mod:`ismpc_edu.dart.blind_walker`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ismpc_edu.dart.geometry import rot_y

__all__ = ["SupportFrame", "sole_pitch"]


def sole_pitch(rotation: np.ndarray) -> float:
    """Slope angle (rad, positive uphill along +x) of a sole whose rotation is given."""
    r = np.asarray(rotation)
    return float(math.atan2(r[2, 0], r[0, 0]))


@dataclass
class SupportFrame:
    """The frame of the support sole, in which the controller's LIP is written.

    Attributes
    ----------
    origin : (3,) ndarray
        World position of the support sole frame.
    anchor : (2,) ndarray
        Planned ``(x, y)`` of that sole frame (plan coordinates of ``origin``).
    pitch : float
        Frame pitch ``theta`` (rad, positive uphill along +x).
    """

    origin: np.ndarray
    anchor: np.ndarray
    pitch: float = 0.0

    @property
    def rotation(self) -> np.ndarray:
        """World-from-frame rotation, ``rot_y(-theta)``."""
        return rot_y(-self.pitch)

    def to_plan(self, p_world) -> np.ndarray:
        """Plan coordinates (3,) of a world point."""
        q = self.rotation.T @ (np.asarray(p_world, dtype=float) - self.origin)
        q[:2] += self.anchor
        return q

    def to_world(self, p_plan) -> np.ndarray:
        """World point of plan coordinates (3,)."""
        q = np.array(p_plan, dtype=float)
        q[:2] -= self.anchor
        return self.origin + self.rotation @ q

    def vector_to_plan(self, v_world) -> np.ndarray:
        return self.rotation.T @ np.asarray(v_world, dtype=float)

    def vector_to_world(self, v_plan) -> np.ndarray:
        return self.rotation @ np.asarray(v_plan, dtype=float)

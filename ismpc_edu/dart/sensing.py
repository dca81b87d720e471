"""Sensor noise on what the robot measures: CoM position and velocity, ZMP.

DART gives the exact CoM (``Skeleton.getCOM``) and its velocity; a real NAO estimates them
from joint encoders and an IMU, and measures the ZMP with four force-sensing resistors per
foot.  :class:`SensorNoise` adds seeded white Gaussian noise, by default

=====================  ===========  ====================================================
measurement            std          why this much
=====================  ===========  ====================================================
CoM position           0.5 mm       encoder kinematics with a mass model (a few mm of
                                    bias on a real robot, not modelled: white only)
CoM velocity           5 mm/s       finite differences of encoders at 100 Hz, filtered
ZMP                    3 mm         FSR centre of pressure on a 0.14 x 0.078 m sole
=====================  ===========  ====================================================

``SensorNoise.clean()`` (all zeros) is the noiseless mode.  The noise is drawn from
``numpy.random.default_rng(seed)``: a run is reproducible for a given seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ismpc_edu.exceptions import check_range

__all__ = ["SensorNoise", "NoisySensors"]


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the measurement noise (see the module docstring).

    Attributes
    ----------
    com : float
        CoM position noise std per axis, m.
    com_velocity : float
        CoM velocity noise std per axis, m/s.
    zmp : float
        ZMP noise std per horizontal axis, m.
    """

    com: float = 5e-4
    com_velocity: float = 5e-3
    zmp: float = 3e-3

    def __post_init__(self) -> None:
        check_range("com", self.com, 0.0, 0.05, unit="m")
        check_range("com_velocity", self.com_velocity, 0.0, 1.0, unit="m/s")
        check_range("zmp", self.zmp, 0.0, 0.05, unit="m")

    @classmethod
    def clean(cls) -> SensorNoise:
        """No noise."""
        return cls(0.0, 0.0, 0.0)


class NoisySensors:
    """Adds :class:`SensorNoise` to exact measurements, from a seeded generator."""

    def __init__(self, noise: SensorNoise, seed: int = 0) -> None:
        self.noise = noise
        self.rng = np.random.default_rng(seed)

    def measure(self, com: np.ndarray, com_velocity: np.ndarray, zmp: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Noisy copies (3,) of the CoM, its velocity (all three axes) and the ZMP (x, y)."""
        n = self.noise
        e = self.rng.standard_normal(8)
        c = np.asarray(com, dtype=float) + n.com * e[0:3]
        v = np.asarray(com_velocity, dtype=float) + n.com_velocity * e[3:6]
        z = np.array(zmp, dtype=float)
        z[:2] += n.zmp * e[6:8]
        return c, v, z

"""Sensor noise on what the robot measures: CoM position and velocity, ZMP, and for the
observer's whole-body correction (:mod:`ismpc_edu.dart.centroidal`) the normal contact
force and the centroidal angular momentum.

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
normal contact force   0.5 N        sum of the FSRs, about 1 % of the NAO's weight (51 N)
angular momentum       1e-3 kg m²/s ``A_G(q) qdot`` from encoder velocities, about 5 % of
                                    the swing's (std 0.021 kg m²/s on the DART ramps)
=====================  ===========  ====================================================

``SensorNoise.clean()`` (all zeros) is the noiseless mode.  The noise is drawn from
``numpy.random.default_rng(seed)`` (the force and momentum from a second stream,
``default_rng([seed, 1])``, so that adding them leaves the CoM and ZMP noise of a seed as
it was): a run is reproducible for a given seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.exceptions import check_range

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
    normal_force : float
        Normal contact force noise std, N.
    angular_momentum : float
        Centroidal angular momentum noise std per axis, kg m^2/s.
    """

    com: float = 5e-4
    com_velocity: float = 5e-3
    zmp: float = 3e-3
    normal_force: float = 0.5
    angular_momentum: float = 1e-3

    def __post_init__(self) -> None:
        check_range("com", self.com, 0.0, 0.05, unit="m")
        check_range("com_velocity", self.com_velocity, 0.0, 1.0, unit="m/s")
        check_range("zmp", self.zmp, 0.0, 0.05, unit="m")
        check_range("normal_force", self.normal_force, 0.0, 50.0, unit="N")
        check_range("angular_momentum", self.angular_momentum, 0.0, 1.0, unit="kg m^2/s")

    @classmethod
    def clean(cls) -> SensorNoise:
        """No noise."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0)


class NoisySensors:
    """Adds :class:`SensorNoise` to exact measurements, from a seeded generator."""

    def __init__(self, noise: SensorNoise, seed: int = 0) -> None:
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.rng_momentum = np.random.default_rng([seed, 1])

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

    def measure_momentum(self, normal_force: float, angular_momentum: np.ndarray
                         ) -> tuple[float, np.ndarray]:
        """Noisy copies of the normal contact force (N) and the angular momentum (3,)."""
        n = self.noise
        e = self.rng_momentum.standard_normal(4)
        return (float(normal_force) + n.normal_force * e[0],
                np.asarray(angular_momentum, dtype=float) + n.angular_momentum * e[1:4])

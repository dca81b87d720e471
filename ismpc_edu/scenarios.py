"""The paper's scenarios (Sect. IV) and companions, as plain configuration.

=========  =================================================================  ==========
scenario   disturbance                                                        w_m source
=========  =================================================================  ==========
none       w = 0                                                              zero
push       lateral constant push w = 0.71 m/s^2 from t = 2.5 s (Sim. 1),     observer
           Delta^max = 0.08 m/s^2, r from Prop. 1 (Eq. 22)
ramps      sagittal w = -g sin(theta), ramps with |theta| <= 1.6 deg         zero
           (Sim. 2), Delta^max = 0.28 m/s^2, r from Prop. 2 (Eq. 23)
random     a random member of the class (11)-(12), Delta^max = 0.08,         oracle
           mid-range known to the controller (the paper's assumption)
=========  =================================================================  ==========
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .disturbances import ConstantPush, Disturbance, RampTerrain, RandomClassDisturbance
from .exceptions import ParameterError, check_range
from .params import GaitParams, RobustParams

SCENARIOS = ("none", "push", "ramps", "random")
CONTROLLERS = ("nominal", "robust")
MIDRANGE_SOURCES = ("observer", "oracle", "zero")


@dataclass(frozen=True)
class ScenarioOptions:
    """The scenario's own knobs (not gait or robust parameters): every field is sweepable.

    Attributes
    ----------
    push_acceleration : float
        Magnitude of the lateral push as a LIP disturbance ``w`` (m/s^2), in [0, 10];
        Sim. 1 uses 0.71 m/s^2 (3.2 N on the paper's NAO).
    push_start : float
        Onset of the push (s), in [0, 600].
    max_slope_deg : float
        Largest ramp slope (deg), in [0, 10]; Sim. 2 uses 1.6 deg.
    """

    push_acceleration: float = 0.71
    push_start: float = 2.5
    max_slope_deg: float = 1.6

    #: allowed closed ranges, by field (used by validation and the sweep specs)
    RANGES = {"push_acceleration": (0.0, 10.0), "push_start": (0.0, 600.0),
              "max_slope_deg": (0.0, 10.0)}

    def __post_init__(self) -> None:
        for f in fields(self):
            lo, hi = self.RANGES[f.name]
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or not lo <= v <= hi:
                raise ParameterError(f"{f.name} must be in [{lo:g}, {hi:g}], got {v!r}")


@dataclass
class Scenario:
    """A disturbance, the robust parameters that go with it, and where w_m comes from."""

    name: str
    disturbance: Disturbance
    robust: RobustParams
    midrange_source: str
    push_start: float | None = None


def make_scenario(name: str, gait: GaitParams, seed: int = 0, duration: float = 10.0,
                  options: ScenarioOptions | None = None) -> Scenario:
    """Build a scenario of :data:`SCENARIOS` for the given gait parameters.

    ``options`` holds the scenario's own knobs (:class:`ScenarioOptions`, defaults: the
    paper's values).
    """
    check_range("duration", duration, 0.01, 600.0, unit="s")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) \
            or not 0 <= seed <= 2**32 - 1:
        raise ParameterError(f"seed must be an integer in [0, 4294967295], got {seed!r}")
    opts = options or ScenarioOptions()
    push_acceleration, push_start = opts.push_acceleration, opts.push_start
    max_slope_deg = opts.max_slope_deg
    if name == "none":
        return Scenario(name, Disturbance(), RobustParams(delta_max=0.0, restriction="none"),
                        "zero")
    if name == "push":
        return Scenario(
            name, ConstantPush(acceleration=push_acceleration, start=push_start, axis=1),
            RobustParams(delta_max=0.08, restriction="linear", proposition=1), "observer",
            push_start=push_start,
        )
    if name == "ramps":
        terrain = RampTerrain.random(max_slope_deg=max_slope_deg, ramp_length=0.25,
                                     length=max(3.0, gait.step_length * gait.n_steps + 1.0),
                                     seed=seed, start=0.1)
        return Scenario(
            name, terrain, RobustParams(delta_max=0.28, restriction="linear", proposition=2),
            "zero",
        )
    if name == "random":
        dist = RandomClassDisturbance(delta_max=0.08, delta=gait.delta, duration=duration,
                                      seed=seed, start=gait.initial_double_support)
        return Scenario(
            name, dist, RobustParams(delta_max=0.08, restriction="linear", proposition=1),
            "oracle",
        )
    raise ParameterError(f"scenario must be one of {SCENARIOS}, got {name!r}")

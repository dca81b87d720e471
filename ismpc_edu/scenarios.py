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

from dataclasses import dataclass

from .disturbances import ConstantPush, Disturbance, RampTerrain, RandomClassDisturbance
from .exceptions import ParameterError
from .params import GaitParams, RobustParams

SCENARIOS = ("none", "push", "ramps", "random")
CONTROLLERS = ("nominal", "robust")
MIDRANGE_SOURCES = ("observer", "oracle", "zero")


@dataclass
class Scenario:
    """A disturbance, the robust parameters that go with it, and where w_m comes from."""

    name: str
    disturbance: Disturbance
    robust: RobustParams
    midrange_source: str
    push_start: float | None = None


def make_scenario(name: str, gait: GaitParams, seed: int = 0, duration: float = 10.0,
                  push_acceleration: float = 0.71, push_start: float = 2.5,
                  max_slope_deg: float = 1.6) -> Scenario:
    """Build a scenario of :data:`SCENARIOS` for the given gait parameters."""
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

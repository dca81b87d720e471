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

from ismpc_edu.core.disturbances import Disturbance, RandomClassDisturbance
from ismpc_edu.core.exceptions import ParameterError, check_range
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.sim.scenario_disturbances import ConstantPush, RampTerrain

SCENARIOS = ("none", "push", "ramps", "random")
CONTROLLERS = ("nominal", "robust")
MIDRANGE_SOURCES = ("observer", "oracle", "zero")
#: Where the push acts on the DART NAO (see :data:`ismpc_edu.dart.walker.PUSH_POINTS`).
PUSH_POINTS = ("com", "torso_com", "pelvis")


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
    push_point : str
        DART plant: where the push acts, one of :data:`PUSH_POINTS` (the whole-body CoM,
        the torso's own CoM, the pelvis).
    push_phase : float or None
        DART and LIP: if set, the push starts at this phase (in [0, 1)) of the first step
        cycle (lift-off to lift-off, ``single_support + double_support``) that begins at or
        after ``push_start``: 0 = lift-off, 0.3 = mid single support, 0.8 = mid double
        support with the paper's timing.  ``None``: at ``push_start`` exactly.
    ramp_length : float
        Length of each ramp (m), in [0.05, 5].
    min_slope_deg : float
        Smallest ramp slope magnitude (deg), in [0, 10].  0 (default): slopes uniform in
        ``[-max_slope_deg, max_slope_deg]``.  Above 0: magnitudes uniform in
        ``[min_slope_deg, max_slope_deg]`` with alternating signs (a zigzag course that
        meets both signs within two ramps; :data:`DART_DEFAULTS` uses 1.5 deg).
    """

    push_acceleration: float = 0.71
    push_start: float = 2.5
    max_slope_deg: float = 1.6
    push_point: str = "com"
    push_phase: float | None = None
    ramp_length: float = 0.25
    min_slope_deg: float = 0.0

    #: allowed closed ranges (or choices), by field (used by validation and the sweeps)
    RANGES = {"push_acceleration": (0.0, 10.0), "push_start": (0.0, 600.0),
              "max_slope_deg": (0.0, 10.0), "push_point": PUSH_POINTS,
              "push_phase": (0.0, 0.999), "ramp_length": (0.05, 5.0),
              "min_slope_deg": (0.0, 10.0)}
    #: fields that may be None
    OPTIONAL = ("push_phase",)

    def __post_init__(self) -> None:
        for f in fields(self):
            allowed = self.RANGES[f.name]
            v = getattr(self, f.name)
            if v is None and f.name in self.OPTIONAL:
                continue
            if all(isinstance(a, str) for a in allowed):
                if v not in allowed:
                    raise ParameterError(f"{f.name} must be one of {allowed}, got {v!r}")
                continue
            lo, hi = allowed
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or not lo <= v <= hi:
                raise ParameterError(f"{f.name} must be in [{lo:g}, {hi:g}], got {v!r}")
        if self.min_slope_deg > self.max_slope_deg:
            raise ParameterError(f"min_slope_deg must be in [0, max_slope_deg="
                                 f"{self.max_slope_deg:g}], got {self.min_slope_deg!r}")

    def onset(self, gait: GaitParams) -> float:
        """The push onset (s): ``push_start``, or the ``push_phase`` of the first step cycle
        beginning at or after it."""
        if self.push_phase is None:
            return float(self.push_start)
        cycle = gait.single_support + gait.double_support
        k = max(math.ceil((self.push_start - gait.initial_double_support) / cycle - 1e-9), 0)
        return float(gait.initial_double_support + (k + self.push_phase) * cycle)


#: The DART plant's default scenario knobs: the paper's values, with a ramps course that
#: meets slopes of both signs with |theta| >= 1.5 deg within a 10 s walk (0.2 m ramps).
DART_DEFAULTS = ScenarioOptions(ramp_length=0.2, min_slope_deg=1.5)


def ramp_course(options: ScenarioOptions, length: float, seed: int = 0,
                start: float = 0.1) -> RampTerrain:
    """The ramps of ``options`` (see :class:`ScenarioOptions`), flat before ``start``."""
    if options.min_slope_deg <= 0.0:
        return RampTerrain.random(max_slope_deg=options.max_slope_deg,
                                  ramp_length=options.ramp_length, length=length, seed=seed,
                                  start=start)
    rng = np.random.default_rng(seed)
    n = int(math.ceil(length / options.ramp_length))
    mags = rng.uniform(options.min_slope_deg, options.max_slope_deg, n)
    first = rng.choice([-1.0, 1.0])
    signs = first * (-1.0) ** np.arange(n)
    edges = np.concatenate([[-10.0], start + options.ramp_length * np.arange(n + 1), [100.0]])
    return RampTerrain(edges=edges, slopes_deg=np.concatenate([[0.0], signs * mags, [0.0]]))


@dataclass
class Scenario:
    """A disturbance, the robust parameters that go with it, and where w_m comes from."""

    name: str
    disturbance: Disturbance
    robust: RobustParams
    midrange_source: str
    push_start: float | None = None
    push_point: str = "com"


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
    push_acceleration, push_start = opts.push_acceleration, opts.onset(gait)
    if name == "none":
        return Scenario(name, Disturbance(), RobustParams(delta_max=0.0, restriction="none"),
                        "zero")
    if name == "push":
        return Scenario(
            name, ConstantPush(acceleration=push_acceleration, start=push_start, axis=1),
            RobustParams(delta_max=0.08, restriction="linear", proposition=1), "observer",
            push_start=push_start, push_point=opts.push_point,
        )
    if name == "ramps":
        terrain = ramp_course(opts, max(3.0, gait.step_length * gait.n_steps + 1.0), seed)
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

"""Gait and controller parameters, their validation, and presets.

Every field is checked in ``__post_init__``; a bad value raises
:class:`~ismpc_edu.core.exceptions.ParameterError` naming the field and its allowed range, or
the relation between two fields that failed, naming both (``control_dt <= delta``,
``delta <= T_c <= T_p``, ``d <= sole_length``, horizons integer multiples of ``delta``).
Named overrides (``--set``, with the paper's symbols) are in :mod:`ismpc_edu.sim.overrides`.

Presets
-------
``paper``
    The values of Sect. IV of the paper: NAO with CoM height 0.33 m, square ZMP
    constraint of side d = 0.05 m, single/double support 0.3/0.2 s, delta = 0.05 s,
    T_c = 1 s, T_p = 2 s, controller at 100 Hz.  Step length and width are not given in
    the paper; we use 0.06 m and 0.10 m (NAO's hips are 0.10 m apart).
``nao_dart``
    Values consistent with the project's DART NAO model (``robots/nao``): with straight
    legs its CoM is only ~0.298 m above the soles, so 0.33 m is unreachable; we walk
    with bent knees at 0.26 m.
``certified``
    ``nao_dart`` re-solved every ``delta = control_dt = 0.01`` s with T_c = 0.15 s
    (C = 15), T_p = 1.15 s: with the loop options of
    :func:`ismpc_edu.dart.certification.certified_dart_options`, Eq. (20) and the exact
    lower bounds of (22)/(23) hold for the band of disturbance measured in DART
    (``ismpc_edu.dart.certification``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ismpc_edu.core.exceptions import ParameterError, check_range

GRAVITY = 9.81


def _relation(ok: bool, message: str) -> None:
    """Raise :class:`ParameterError` with ``message`` (naming both fields) unless ``ok``."""
    if not ok:
        raise ParameterError(message)


@dataclass(frozen=True)
class GaitParams:
    """Parameters of the LIP, the footstep plan timing and the IS-MPC horizons.

    Attributes
    ----------
    com_height : float
        Constant CoM height z_c of the LIP (m), Eq. (1).
    gravity : float
        Gravity acceleration g (m/s^2).
    zmp_box : float
        Side d of the square ZMP constraint (m), Eq. (5).
    single_support, double_support : float
        Phase durations (s).
    initial_double_support : float
        Duration of the first double support, in which the ZMP box moves from between the
        feet to the first support foot (s). It must be long enough for the first QPs to be
        feasible: see :func:`ismpc_edu.core.feasibility.minimum_initial_double_support`.
    final_double_support : float
        Duration of the last double support, ending between the feet (s).
    delta : float
        Sampling interval of the prediction grid (s).
    control_horizon, preview_horizon : float
        T_c = C delta and T_p = P delta (s). Both must be integer multiples of delta.
    control_dt : float
        Period at which the controller runs (s); 0.01 s (100 Hz) in the paper.
    step_length, step_width : float
        Generated plan: forward displacement per step, lateral distance between the feet
        centres (m).
    n_steps : int
        Number of steps of the generated plan.
    sole_length, sole_width : float
        The real sole rectangle (m), centred on the footstep, used to judge whether the
        ZMP left the real foot (not only the ZMP constraint box).
    divergence_threshold : float
        Internal stability criterion: a run is internally stable if
        ``max |x_u - x_z| <= divergence_threshold`` on both axes (m).
    """

    com_height: float = 0.33
    gravity: float = GRAVITY
    zmp_box: float = 0.05
    single_support: float = 0.3
    double_support: float = 0.2
    initial_double_support: float = 1.0
    final_double_support: float = 0.5
    delta: float = 0.05
    control_horizon: float = 1.0
    preview_horizon: float = 2.0
    control_dt: float = 0.01
    step_length: float = 0.06
    step_width: float = 0.10
    n_steps: int = 20
    sole_length: float = 0.14
    sole_width: float = 0.078
    divergence_threshold: float = 0.25

    def __post_init__(self) -> None:
        # each field alone: its own range ...
        check_range("com_height", self.com_height, 0.05, 3.0, unit="m")
        check_range("gravity", self.gravity, 0.0, 30.0, low_open=True, unit="m/s^2")
        check_range("zmp_box", self.zmp_box, 0.0, 0.5, low_open=True, unit="m")
        check_range("single_support", self.single_support, 0.05, 5.0, unit="s")
        check_range("double_support", self.double_support, 0.0, 5.0, unit="s")
        check_range("initial_double_support", self.initial_double_support, 0.05, 10.0, unit="s")
        check_range("final_double_support", self.final_double_support, 0.05, 10.0, unit="s")
        check_range("delta", self.delta, 0.001, 0.5, unit="s")
        check_range("control_horizon", self.control_horizon, 0.0, 10.0, low_open=True,
                    unit="s")
        check_range("preview_horizon", self.preview_horizon, 0.0, 20.0, low_open=True,
                    unit="s")
        check_range("control_dt", self.control_dt, 0.0005, 0.5, unit="s")
        check_range("step_length", self.step_length, -0.3, 0.3, unit="m")
        check_range("step_width", self.step_width, 0.0, 0.5, unit="m")
        check_range("n_steps", self.n_steps, 0, 1000)
        if int(self.n_steps) != self.n_steps:
            raise ParameterError(f"n_steps must be an integer in [0, 1000], got {self.n_steps!r}")
        check_range("sole_length", self.sole_length, 0.0, 1.0, low_open=True, unit="m")
        check_range("sole_width", self.sole_width, 0.0, 1.0, low_open=True, unit="m")
        check_range("divergence_threshold", self.divergence_threshold, 0.0, 100.0,
                    low_open=True, unit="m")
        # ... then the relations between fields: each message names both sides
        _relation(self.delta <= self.control_horizon,
                  f"control_horizon (T_c) = {self.control_horizon:g} s must be >= delta = "
                  f"{self.delta:g} s (at least one prediction sample)")
        _relation(self.control_horizon <= self.preview_horizon,
                  f"preview_horizon (T_p) = {self.preview_horizon:g} s must be >= "
                  f"control_horizon (T_c) = {self.control_horizon:g} s")
        _relation(self.control_dt <= self.delta,
                  f"control_dt = {self.control_dt:g} s must be <= delta = {self.delta:g} s "
                  "(the controller runs at least once per prediction sample)")
        for side, value in (("sole_length", self.sole_length),
                            ("sole_width", self.sole_width)):
            _relation(self.zmp_box <= value,
                      f"zmp_box (d) = {self.zmp_box:g} m must be <= {side} = {value:g} m "
                      "(the ZMP constraint box lies inside the real sole)")
        for name, value in (("control_horizon", self.control_horizon),
                            ("preview_horizon", self.preview_horizon)):
            n = value / self.delta
            _relation(abs(n - round(n)) <= 1e-6,
                      f"{name} must be an integer multiple of delta: {name} = {value:g} s, "
                      f"delta = {self.delta:g} s (ratio {n:.6g})")
        n = self.delta / self.control_dt
        _relation(abs(n - round(n)) <= 1e-6,
                  f"control_dt must divide delta exactly: control_dt = {self.control_dt:g} s, "
                  f"delta = {self.delta:g} s (ratio {n:.6g})")

    # Derived quantities -------------------------------------------------------------
    @property
    def eta(self) -> float:
        """LIP natural frequency eta = sqrt(g / z_c) (1/s), Eq. (1)."""
        return math.sqrt(self.gravity / self.com_height)

    @property
    def C(self) -> int:  # noqa: N802 - the paper's symbol
        """Number of samples in the control horizon, T_c = C delta."""
        return int(round(self.control_horizon / self.delta))

    @property
    def P(self) -> int:  # noqa: N802 - the paper's symbol
        """Number of samples in the preview horizon, T_p = P delta."""
        return int(round(self.preview_horizon / self.delta))

    @property
    def ticks_per_sample(self) -> int:
        """Controller ticks per prediction sample, delta / control_dt."""
        return int(round(self.delta / self.control_dt))

    def replace(self, **changes: Any) -> GaitParams:
        """Return a copy with fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


RESTRICTION_KINDS = ("none", "linear", "saturated", "exponential")


@dataclass(frozen=True)
class RobustParams:
    """Parameters of the robust IS-MPC of Sect. III.

    Attributes
    ----------
    delta_max : float
        Range amplitude Delta^max of the disturbance, Eq. (11) (m/s^2).
    restriction : str
        Restriction function kind: ``"none"``, ``"linear"`` (Eq. 19), ``"saturated"``
        (linear up to ``saturation`` then constant) or ``"exponential"``
        (``saturation * (1 - exp(-t / time_constant))``).
    r : float or None
        Slope of the linear/saturated restriction (m/s). ``None`` takes the lower bound
        of Prop. 1 (``proposition=1``) or Prop. 2 (``proposition=2``).
    saturation : float or None
        Saturation level of the saturated/exponential restriction (m); ``None`` means d/2.
    time_constant : float
        Time constant of the exponential restriction (s).
    proposition : int
        1 (time-varying mid-range, Eq. 22) or 2 (constant mid-range, Eq. 23): which bound
        sets ``r`` when ``r`` is None.
    robust_stability : bool
        Use the robust stability constraint (15) with w_m; otherwise (7).
    bound_form : str
        ``"paper"`` (Eqs. 22-23 as printed) or ``"exact"`` (see
        :func:`ismpc_edu.core.feasibility.beta_per_unit_slope`): how r is computed when None.
    """

    delta_max: float = 0.0
    restriction: str = "linear"
    r: float | None = None
    saturation: float | None = None
    time_constant: float = 0.2
    proposition: int = 1
    robust_stability: bool = True
    bound_form: str = "paper"

    def __post_init__(self) -> None:
        if not isinstance(self.bound_form, str) or self.bound_form not in ("paper", "exact"):
            raise ParameterError(
                f"bound_form must be 'paper' or 'exact', got {self.bound_form!r}")
        check_range("delta_max", self.delta_max, 0.0, 20.0, unit="m/s^2")
        if not isinstance(self.restriction, str) or self.restriction not in RESTRICTION_KINDS:
            raise ParameterError(
                f"restriction must be one of {RESTRICTION_KINDS}, got {self.restriction!r}"
            )
        if self.r is not None:
            check_range("r", self.r, 0.0, 10.0, unit="m/s")
        if self.saturation is not None:
            check_range("saturation", self.saturation, 0.0, 0.25, unit="m")
        check_range("time_constant", self.time_constant, 0.0, 10.0, low_open=True, unit="s")
        if isinstance(self.proposition, bool) or self.proposition not in (1, 2):
            raise ParameterError(f"proposition must be 1 or 2, got {self.proposition!r}")
        if not isinstance(self.robust_stability, (bool, np.bool_)):
            raise ParameterError(
                f"robust_stability must be a boolean (True or False), got "
                f"{self.robust_stability!r}")

    def replace(self, **changes: Any) -> RobustParams:
        """Return a copy with fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class Preset:
    """A named set of gait parameters plus a short description."""

    name: str
    gait: GaitParams
    description: str = ""
    extra: dict[str, float] = field(default_factory=dict)


PRESETS: dict[str, Preset] = {
    "paper": Preset(
        "paper",
        GaitParams(),
        "Sect. IV of the paper: z_c 0.33 m, d 0.05 m, SS 0.3 s, DS 0.2 s, delta 0.05 s, "
        "T_c 1 s, T_p 2 s, 100 Hz.",
    ),
    "nao_dart": Preset(
        "nao_dart",
        GaitParams(com_height=0.26, step_length=0.04, step_width=0.10),
        "Consistent with robots/nao: CoM at 0.26 m with bent knees (0.298 m with straight "
        "legs), shorter steps; other values as in the paper.",
    ),
    # ismpc_edu.dart.certification: the controller re-solved every delta (the recursion of
    # Props. 1-2 is proven only then), T_c with the largest tolerable band whose first
    # QP is feasible; r from the band measured in DART (share/certification_measured.json)
    "certified": Preset(
        "certified",
        GaitParams(com_height=0.26, step_length=0.04, step_width=0.10, delta=0.01,
                   control_horizon=0.15, preview_horizon=1.15, control_dt=0.01),
        "nao_dart with delta = control_dt = 0.01 s (100 Hz), T_c 0.15 s (C = 15), "
        "T_p 1.15 s; with the certified loop options (w_m rate-limited, blend 0.02) "
        "Eq. (20) and the exact Props. 1-2 hold for the band measured in DART; use "
        "ismpc_edu.dart.certification.certified_robust for r.",
    ),
    # ismpc_edu.dart.certification.one_gait_robust: one gait for nominal and robust
    "one_gait": Preset(
        "one_gait",
        GaitParams(com_height=0.26, step_length=0.04, step_width=0.10, delta=0.01,
                   control_horizon=0.45, preview_horizon=1.45, control_dt=0.01),
        "nao_dart with delta = control_dt = 0.01 s, T_c 0.45 s (the shortest on the "
        "0.05 s grid with nominal IS-MPC feasible undisturbed on the exact LIP), T_p "
        "1.45 s; use ismpc_edu.dart.certification.one_gait_robust for r.",
    ),
}


def preset(name: str) -> GaitParams:
    """Return the gait parameters of a named preset (see module docstring)."""
    if name not in PRESETS:
        raise ParameterError(f"preset must be one of {sorted(PRESETS)}, got {name!r}")
    return PRESETS[name].gait

"""Gait and controller parameters, their validation, and presets (Sect. IV).

Every field is checked in ``__post_init__``; a bad value raises
:class:`~ismpc_edu.core.exceptions.ParameterError` naming the field and its range, or the
two fields whose relation failed (``control_dt <= delta <= T_c <= T_p``, ``d <=`` sole,
horizons integer multiples of ``delta``). ``--set`` names: :mod:`ismpc_edu.sim.overrides`.
The presets (:data:`PRESETS`) say what they are in their descriptions; the paper gives no
step length and width, ``paper`` uses 0.06 m and 0.10 m (NAO's hips are 0.10 m apart).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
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
    com_height, gravity : float
        Constant CoM height z_c of the LIP (m) and g (m/s^2), Eq. (1).
    zmp_box : float
        Side d of the square ZMP constraint (m), Eq. (5).
    single_support, double_support : float
        Phase durations (s).
    initial_double_support, final_double_support : float
        The first double support, moving the ZMP box from between the feet to the first
        support foot (long enough for the first QPs to be feasible:
        :func:`ismpc_edu.sim.simulate.minimum_initial_double_support`), and the last (s).
    delta : float
        Sampling interval of the prediction grid (s).
    control_horizon, preview_horizon : float
        T_c = C delta and T_p = P delta (s), integer multiples of delta.
    control_dt : float
        Period of the controller (s); 0.01 s (100 Hz) in the paper.
    step_length, step_width, n_steps : float, float, int
        The generated plan: forward step, lateral distance of the feet centres (m), steps.
    sole_length, sole_width : float
        The real sole rectangle (m) centred on the footstep, to judge whether the ZMP left
        the real foot.
    divergence_threshold : float
        A run is internally stable if ``max |x_u - x_z| <= divergence_threshold`` (m).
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
        One of :data:`RESTRICTION_KINDS` (:mod:`ismpc_edu.core.restriction`; linear: Eq. 19).
    r : float or None
        Slope of the linear/saturated restriction (m/s); None: the lower bound of
        ``proposition`` 1 (time-varying mid-range, Eq. 22) or 2 (constant, Eq. 23), in the
        ``bound_form`` ``"paper"`` (as printed) or ``"exact"``.
    proposition, bound_form : int, str
        Which bound sets r when it is None (above).
    saturation, time_constant : float or None, float
        Of the saturated/exponential restriction (m, None: d/2; s).
    robust_stability : bool
        Use the robust stability constraint (15) with w_m; otherwise (7).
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
    # re-solved every delta: the recursion of Props. 1-2 is proven only then; T_c: the one
    # with the largest tolerable band whose first QP is feasible (dart.certification)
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
    """Return the gait parameters of a named preset (one of :data:`PRESETS`)."""
    if name not in PRESETS:
        raise ParameterError(f"preset must be one of {sorted(PRESETS)}, got {name!r}")
    return PRESETS[name].gait

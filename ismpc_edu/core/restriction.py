"""Restriction functions R(t) for the restricted ZMP constraint, Eqs. (17)-(19).

A restriction function is non-decreasing on ``[0, T_c]`` with ``|R(t)| <= d/2``
(Eq. 17) and ``R(0) = 0`` (footnote 3: the bound at the current time is not restricted).
The restricted ZMP constraint (18) is ``x_z^m(t) + R(t - t_k) <= x_z(t) <= x_z^M(t) -
R(t - t_k)`` for ``t`` in ``[t_k, t_{k+C}]``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.exceptions import ParameterError


class RestrictionWarning(UserWarning):
    """A restriction function violates Eq. (17) (the restricted box becomes empty)."""


@dataclass(frozen=True)
class Restriction:
    """Base class: ``R(t)``. Subclasses implement :meth:`__call__`."""

    def __call__(self, t) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def name(self) -> str:
        return type(self).__name__

    def peak(self, control_horizon: float) -> float:
        """max of R over [0, T_c] (R is non-decreasing, so R(T_c))."""
        return float(self(np.array([control_horizon]))[0])

    def check(self, zmp_box: float, control_horizon: float, *, strict: bool = False) -> float:
        """Check Eq. (17), ``R(t) <= d/2`` on ``[0, T_c]``, and monotonicity; returns the
        peak. If (17) fails: :class:`ParameterError` when ``strict``, else a
        :class:`RestrictionWarning` (the QP is infeasible where the bounds cross)."""
        t = np.linspace(0.0, control_horizon, 201)
        values = self(t)
        if abs(float(values[0])) > 1e-12:
            raise ParameterError(f"{self.name}: R(0) must be 0 (footnote 3), got {values[0]:g}")
        if np.any(np.diff(values) < -1e-12):
            warnings.warn(f"{self.name} is not non-decreasing on [0, T_c]", RestrictionWarning,
                          stacklevel=2)
        peak = float(np.max(np.abs(values)))
        if peak > zmp_box / 2 + 1e-12:
            msg = (
                f"{self.name}: max R(t) on [0, T_c={control_horizon:g}] is {peak:.4g} m > "
                f"d/2 = {zmp_box / 2:.4g} m, violating Eq. (17): the restricted ZMP box is "
                f"empty from t = {self.crossing_time(zmp_box, control_horizon):.3g} s on"
            )
            if strict:
                raise ParameterError(msg)
            warnings.warn(msg, RestrictionWarning, stacklevel=2)
        return peak

    def crossing_time(self, zmp_box: float, control_horizon: float) -> float:
        """First t in [0, T_c] with R(t) > d/2 (inf if none)."""
        t = np.linspace(0.0, control_horizon, 2001)
        over = np.nonzero(self(t) > zmp_box / 2)[0]
        return float(t[over[0]]) if over.size else math.inf

    def weighted_integral(self, eta: float, control_horizon: float, n: int = 4001) -> float:
        """``eta * int_0^{T_c} e^{-eta tau} R(tau) d tau``: the shrinkage (m) of the robust
        feasibility region (21), with the factor eta that (21) as printed lacks
        (:mod:`ismpc_edu.core.feasibility`)."""
        tau = np.linspace(0.0, control_horizon, n)
        return float(eta * np.trapezoid(np.exp(-eta * tau) * self(tau), tau))

    def beta(self, eta: float, delta: float, control_horizon: float, n: int = 4001) -> float:
        """beta of the proof of Prop. 1, Eq. (24), numerically:
        ``eta * int_{delta}^{T_c} e^{-eta (s - delta)} (R(s) - R(s - delta)) ds`` (times from
        t_k); for the linear restriction see :meth:`LinearRestriction.beta_paper`."""
        s = np.linspace(delta, control_horizon, n)
        integrand = np.exp(-eta * (s - delta)) * (self(s) - self(s - delta))
        return float(eta * np.trapezoid(integrand, s))


@dataclass(frozen=True)
class NoRestriction(Restriction):
    """R(t) = 0: the nominal ZMP constraint (5)."""

    def __call__(self, t) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))


@dataclass(frozen=True)
class LinearRestriction(Restriction):
    """Linear restriction R(t) = r t, Eq. (19); Eq. (20) ``r <= d / (2 T_c)`` ensures (17)."""

    r: float

    def __post_init__(self) -> None:
        if not (self.r >= 0 and math.isfinite(self.r)):
            raise ParameterError(f"r must be in [0, inf) m/s, got {self.r!r}")

    def __call__(self, t) -> np.ndarray:
        return self.r * np.maximum(np.asarray(t, dtype=float), 0.0)

    def beta_paper(self, eta: float, delta: float, control_horizon: float) -> float:
        """beta as printed in the proof of Prop. 1: ``r delta (1 - e^{-eta T_c})``."""
        return self.r * delta * (1.0 - math.exp(-eta * control_horizon))

    def beta_exact(self, eta: float, delta: float, control_horizon: float) -> float:
        """beta integrated exactly over [delta, T_c]: ``r delta (1 - e^{-eta (T_c-delta)})``."""
        return self.r * delta * (1.0 - math.exp(-eta * (control_horizon - delta)))


@dataclass(frozen=True)
class SaturatedLinearRestriction(Restriction):
    """Saturated linear restriction ``R(t) = min(r t, R_sat)`` (named in Sect. III-D)."""

    r: float
    saturation: float

    def __post_init__(self) -> None:
        if not (self.r >= 0 and math.isfinite(self.r)):
            raise ParameterError(f"r must be in [0, inf) m/s, got {self.r!r}")
        if not (self.saturation >= 0):
            raise ParameterError(f"saturation must be in [0, d/2] m, got {self.saturation!r}")

    def __call__(self, t) -> np.ndarray:
        return np.minimum(self.r * np.maximum(np.asarray(t, dtype=float), 0.0), self.saturation)


@dataclass(frozen=True)
class ExponentialRestriction(Restriction):
    """Exponential restriction ``R(t) = R_sat (1 - exp(-t / tau))`` (named in Sect. III-D)."""

    saturation: float
    time_constant: float

    def __post_init__(self) -> None:
        if not (self.saturation >= 0):
            raise ParameterError(f"saturation must be in [0, d/2] m, got {self.saturation!r}")
        if not (self.time_constant > 0):
            raise ParameterError(
                f"time_constant must be in (0, inf) s, got {self.time_constant!r}"
            )

    def __call__(self, t) -> np.ndarray:
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        return self.saturation * (1.0 - np.exp(-t / self.time_constant))


def make_restriction(kind: str, *, r: float | None, saturation: float | None,
                     time_constant: float, zmp_box: float) -> Restriction:
    """Build a restriction from :class:`~ismpc_edu.core.params.RobustParams`-style fields."""
    sat = zmp_box / 2 if saturation is None else saturation
    if kind == "none":
        return NoRestriction()
    if r is None and kind in ("linear", "saturated"):
        raise ParameterError(f"r must be given for a {kind} restriction")
    if kind == "linear":
        return LinearRestriction(float(r))  # type: ignore[arg-type]
    if kind == "saturated":
        return SaturatedLinearRestriction(float(r), sat)  # type: ignore[arg-type]
    if kind == "exponential":
        return ExponentialRestriction(sat, time_constant)
    raise ParameterError(
        f"restriction must be one of ('none', 'linear', 'saturated', 'exponential'), got {kind!r}"
    )

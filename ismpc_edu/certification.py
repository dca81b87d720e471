"""A certified configuration: parameters for which Eq. (20) and the exact Props. 1-2 hold
for both of the paper's disturbances, and the map of where they can.

The two disturbances of Sect. IV are the push (Delta^max = 0.08 m/s^2, time-varying
mid-range from the observer: Prop. 1, Eq. (22)) and the ramps (Delta^max = 0.28 m/s^2,
constant mid-range 0: Prop. 2, Eq. (23)).  A linear restriction of slope ``r`` certifies
recursive feasibility for both if

    r_min^(22)(0.08) <= r,   r_min^(23)(0.28) <= r,   r <= d / (2 T_c)  (Eq. 20),

with the lower bounds of :func:`ismpc_edu.feasibility.restriction_slope_bounds` in their
``form="exact"`` (the recursion for the QP as posed, see its docstring).  The bounds
depend on ``eta`` (the CoM height), the sampling interval ``delta``, the control horizon
``T_c = C delta``, the preview ``T_p`` (tail mismatch) and ``d``.

:func:`satisfiability_map` evaluates the conditions over a grid of ``(T_c, delta,
Delta^max)``; :func:`certified_gait` picks, for the NAO of the DART plant (``nao_dart``
preset, ``z_c = 0.26`` m, ``d = 0.05`` m), the longest control horizon for which one ``r``
satisfies both (with the largest margin ``d/(2T_c) - r`` among equals), and
:func:`certified_robust` the robust parameters of a scenario under it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .feasibility import restriction_slope_bounds
from .params import GaitParams, RobustParams

__all__ = ["PAPER_DISTURBANCES", "CertificationRow", "certify", "satisfiability_map",
           "certified_gait", "certified_robust"]

#: (name, Delta^max (m/s^2), proposition) of the paper's two disturbances (Sect. IV)
PAPER_DISTURBANCES = (("push", 0.08, 1), ("ramps", 0.28, 2))


@dataclass(frozen=True)
class CertificationRow:
    """Conditions (20), (22) and (23) at one setting.

    Attributes
    ----------
    control_horizon, delta, delta_max_push, delta_max_ramps : float
        The setting (s, s, m/s^2, m/s^2).
    r_min_push, r_min_ramps, r_max : float
        Exact lower bounds of Eq. (22) (push) and Eq. (23) (ramps), and Eq. (20), m/s.
    push_ok, ramps_ok, both_ok : bool
        ``r_min <= r_max`` for each, and for both with one ``r``.
    r : float
        The slope that certifies both (``max(r_min_push, r_min_ramps)``), NaN if none.
    """

    control_horizon: float
    delta: float
    delta_max_push: float
    delta_max_ramps: float
    r_min_push: float
    r_min_ramps: float
    r_max: float
    push_ok: bool
    ramps_ok: bool
    both_ok: bool
    r: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def certify(gait: GaitParams, delta_max_push: float = 0.08, delta_max_ramps: float = 0.28,
            form: str = "exact") -> CertificationRow:
    """Check Eqs. (20), (22) and (23) (``form`` of the lower bounds) for ``gait``."""
    push = restriction_slope_bounds(gait, delta_max_push, 1, form=form)
    ramps = restriction_slope_bounds(gait, delta_max_ramps, 2, form=form)
    r = max(push.r_min, ramps.r_min)
    both = r <= push.r_max
    return CertificationRow(
        control_horizon=gait.control_horizon, delta=gait.delta,
        delta_max_push=delta_max_push, delta_max_ramps=delta_max_ramps,
        r_min_push=push.r_min, r_min_ramps=ramps.r_min, r_max=push.r_max,
        push_ok=push.satisfiable, ramps_ok=ramps.satisfiable, both_ok=both,
        r=r if both else float("nan"))


def _with(gait: GaitParams, control_horizon: float, delta: float) -> GaitParams | None:
    """``gait`` with ``T_c`` and ``delta`` (the preview keeps ``T_p - T_c``; the control
    period divides ``delta``); None if that is not a valid setting."""
    dt = min(gait.control_dt, delta)
    try:
        return gait.replace(delta=delta, control_horizon=control_horizon,
                            preview_horizon=round(control_horizon
                                                  + (gait.preview_horizon
                                                     - gait.control_horizon), 10),
                            control_dt=dt)
    except Exception:  # noqa: BLE001 - not a multiple of delta: no such setting
        return None


def satisfiability_map(gait: GaitParams, control_horizons=None, deltas=(0.02, 0.025, 0.05,
                       0.1), delta_max_values=(0.04, 0.08, 0.16, 0.28),
                       form: str = "exact") -> list[dict]:
    """Where Eq. (20) and the exact (22)/(23) can hold, over ``(T_c, delta, Delta^max)``.

    For each setting the row holds the two lower bounds with ``Delta^max`` for both
    disturbances (``delta_max_push = delta_max_ramps = Delta^max``) and the flags; ``d``
    is ``gait.zmp_box``.  Settings that are not valid gaits (``T_c`` not a multiple of
    ``delta``) are left out.
    """
    if control_horizons is None:
        control_horizons = np.round(np.arange(0.2, 1.01, 0.05), 10)
    rows = []
    for tc in control_horizons:
        for de in deltas:
            g = _with(gait, float(tc), float(de))
            if g is None:
                continue
            for dm in delta_max_values:
                row = certify(g, dm, dm, form=form).as_dict()
                row["delta_max"] = float(dm)
                rows.append(row)
    return rows


def certified_gait(gait: GaitParams | None = None, deltas=(0.05, 0.025, 0.1),
                   form: str = "exact") -> tuple[GaitParams, CertificationRow]:
    """The certified setting for the paper's disturbances (module docstring).

    Among ``T_c`` in 0.2-1.0 s (multiples of ``delta``) and the given ``delta``, the
    longest ``T_c`` for which one ``r`` satisfies (20), (22) and (23) exactly; among equal
    ``T_c``, the largest margin ``d/(2T_c) - r``.  Raises ``ValueError`` if none does.
    """
    from .params import preset

    base = gait or preset("nao_dart")
    best = None
    for de in deltas:
        for tc in np.round(np.arange(0.2, 1.001, de), 10):
            g = _with(base, float(tc), float(de))
            if g is None:
                continue
            row = certify(g, form=form)
            if not row.both_ok:
                continue
            key = (row.control_horizon, row.r_max - row.r)
            if best is None or key > best[0]:
                best = (key, g, row)
    if best is None:
        raise ValueError("no (T_c, delta) satisfies Eqs. (20), (22) and (23) for both "
                         "disturbances: see satisfiability_map")
    return best[1], best[2]


def certified_robust(scenario: str, gait: GaitParams) -> RobustParams:
    """Robust parameters of ``scenario`` under a certified gait: the paper's Delta^max and
    proposition, ``r`` the slope that certifies both disturbances (exact bounds)."""
    row = certify(gait)
    from .scenarios import make_scenario

    rp = make_scenario(scenario, gait).robust
    if rp.restriction == "none" or not row.both_ok:
        return rp.replace(bound_form="exact")
    return rp.replace(r=float(row.r), bound_form="exact")

"""Why a QP of the DART closed loop was infeasible: the margin of x_u, term by term.

At tick ``k`` the QP is feasible iff ``x_u^k`` lies in the robust region (21) (exact
form, :func:`~ismpc_edu.core.feasibility.feasibility_region`). Write the **margin** on the upper
side ``m^U_k = x_u^M - x_u^k`` and on the lower side ``m^L_k = x_u^k - x_u^m``; the QP is
infeasible on a side where the margin is negative, by ``-m`` (the *deficit*, m).

Between two ticks the state IS-MPC is fed goes through four stages, and the margin change
``m_k - m_{k-1}`` splits exactly into one term per stage (each evaluated on the region of
tick ``k``; they sum to the change to round-off, see :attr:`InfeasibilityCause.terms`):

``model``
    ``m(A_k, w_m^{k-1}) - m_{k-1}``: ``A_k`` is the prediction model's own successor,
    Eq. (16) from the fed state of ``k-1`` with its first ZMP velocity and ``w_m^{k-1}``.
    This is the recursion of Props. 1-2: with the controller re-solved every ``delta``
    and (A11) of ``docs/theorem_derivation.md`` met, ``m(A_k) >= 0`` whenever the QP of
    ``k-1`` was feasible (Eq. (A6), ``gamma = 0``). A negative ``m(A_k)`` after a
    feasible tick is cause (f): the recursion itself fails, e.g. at ``control_dt <
    delta``, where no sufficient condition is proven (last section of that note).
``reference``
    ``m(N_k, w_m^{k-1}) - m(A_k, w_m^{k-1})``: ``N_k`` is the state the loop carries to
    the next tick (the whole-body reference). With ``wholebody="admittance"`` it
    integrates the LIP with ``w_hat`` rather than ``w_m`` (zero for the push, where
    ``w_m = w_hat`` unless rate-limited; on the ramps ``w_m = 0``): a disturbance
    ``w_hat - w_m`` acting on the model.
``kick``
    ``m(s_k, w_m^{k-1}) - m(N_k, w_m^{k-1})``: the measurement correction (the blend pulls
    ``N_k`` towards the noisy measured CoM, CoM velocity and ZMP; cause (a)). A kick
    ``dx_u`` over one tick equals a constant disturbance over that tick of
    ``w_eq = eta^2 dx_u / (e^{eta dt} - 1)`` (integrate Eq. (10) over ``dt`` with ``w``
    held: ``dx_u = w (e^{eta dt} - 1) / eta^2``), which is how :func:`seen_disturbance`
    converts it. When the support frame moved between the ticks (a new support sole,
    which lands where the walker put it), the kick is counted as cause ``frame`` (e).
``midrange``
    ``m_k - m(s_k, w_m^{k-1}) = -+(w_m^k - w_m^{k-1}) / eta^2``: the change of ``w_m``
    (cause (b)); Props. 1-2 allow ``|w_m^{k+1} - w_m^k| <= Delta^max`` (Eq. (12)) per
    ``delta`` (Prop. 1) or none (Prop. 2).

An *onset* event is an infeasible tick whose previous tick was feasible on that axis; its
``cause`` is the term that lost the most margin (``first_qp`` at ``k = 0``: cause (d)).
The later ticks of a run of infeasible ticks are ``carried``: the fallback state could not
come back into the region (their terms are recorded too). ``|w - w_m| > Delta^max`` (the
true disturbance outside the band of Eq. (11), cause (c)) is recorded per event: the true
``w`` reaches the controller only through the kick, so it is a flag, not a term.
:meth:`InfeasibilityReport.summary` also counts the onsets by letter: (a) kick, (b)
midrange, (d) first QP, (e) frame, (f) model or reference (neither is a disturbance of the
class: the recursion itself, or the loop carrying a state the QP did not plan).

Measured on the DART runs: ``robots/README.md``, "Certified configuration".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ismpc_edu.core.qp import HorizonBuilder, stability_lhs_range

__all__ = ["TERMS", "CAUSES", "InfeasibilityCause", "InfeasibilityReport", "diagnose",
           "margins", "seen_disturbance"]

#: The stages of the margin change, in order (module docstring).
TERMS = ("model", "reference", "kick", "midrange")
#: Causes an onset event can have: a term, ``frame`` (a kick at a support change) or
#: ``first_qp``.
CAUSES = ("first_qp", "model", "reference", "kick", "frame", "midrange")
_LETTER = {"midrange": "b", "kick": "a", "first_qp": "d", "frame": "e", "model": "f",
           "reference": "f"}


@dataclass(frozen=True)
class InfeasibilityCause:
    """One infeasible QP (tick and axis) and what lost the margin.

    Attributes
    ----------
    t : float
        Tick time, s.
    axis : str
        ``"x"`` or ``"y"``.
    side : str
        ``"upper"`` or ``"lower"``: the side of the region (21) that x_u crossed.
    deficit : float
        How far x_u was outside the region, m.
    onset : bool
        The previous tick was feasible on this axis.
    cause : str
        One of :data:`CAUSES` (``"carried"`` if not an onset).
    margin_before : float
        Margin on that side at the previous tick, m (NaN at ``k = 0``).
    terms : dict
        Margin change of each stage of :data:`TERMS`, m (negative: lost).
    w_band : float
        ``|w - w_m|`` on that axis at the tick, m/s^2.
    outside_band : bool
        ``w_band > Delta^max`` (cause (c)).
    frame_changed : bool
        The support frame moved between the previous tick and this one.
    """

    t: float
    axis: str
    side: str
    deficit: float
    onset: bool
    cause: str
    margin_before: float
    terms: dict = field(default_factory=dict)
    w_band: float = 0.0
    outside_band: bool = False
    frame_changed: bool = False

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["terms"] = {k: round(v, 9) for k, v in self.terms.items()}
        return d


@dataclass(frozen=True)
class InfeasibilityReport:
    """All infeasible QPs of a run with their causes.

    Attributes
    ----------
    events : tuple of InfeasibilityCause
    delta_max : float
        The ``Delta^max`` the controller was given, m/s^2.
    """

    events: tuple
    delta_max: float

    @property
    def onsets(self) -> list[InfeasibilityCause]:
        return [e for e in self.events if e.onset]

    def counts(self) -> dict[str, int]:
        """Onset events per cause, and ``carried`` for the others."""
        out = dict.fromkeys((*CAUSES, "carried"), 0)
        for e in self.events:
            out[e.cause] += 1  # "carried" when not an onset
        return out

    def summary(self) -> dict:
        """A small JSON-ready digest: counts, the losses of the onsets (m, max and sum per
        term), the largest deficit and the share of events outside the band."""
        if not self.events:
            return {"events": 0, "delta_max": self.delta_max}
        on = self.onsets
        loss = {t: [max(-e.terms.get(t, 0.0), 0.0) for e in on] for t in TERMS}
        return {
            "events": len(self.events),
            "onsets": len(on),
            "by_cause": {k: v for k, v in self.counts().items() if v},
            "by_cause_letter": _letters(self.counts()),
            "max_deficit_m": max((e.deficit for e in self.events), default=0.0),
            "onset_loss_max_m": {t: max(v, default=0.0) for t, v in loss.items()},
            "onset_loss_sum_m": {t: float(sum(v)) for t, v in loss.items()},
            "outside_band": sum(e.outside_band for e in self.events),
            "delta_max": self.delta_max,
        }


def _letters(counts: dict[str, int]) -> dict[str, int]:
    out: dict[str, int] = {}
    for k, v in counts.items():
        if v and k in _LETTER:
            out[_LETTER[k]] = out.get(_LETTER[k], 0) + v
    return out


def margins(builder: HorizonBuilder, t: float, states: np.ndarray, w_m: np.ndarray
            ) -> np.ndarray:
    """Upper and lower margins (2 sides, 2 axes) of ``states`` (n, 3, 2) with mid-ranges
    ``w_m`` (n, 2) on the exact region (21) of the QP at ``t`` (one horizon for all)."""
    hz = builder.at(t)
    mats = builder.mats
    states = np.asarray(states, dtype=float)
    z0 = states[:, 2]  # (n, 2)
    # feasibility_region for every state at once (the same operations, elementwise)
    b_min, b_max = stability_lhs_range(mats, z0, hz.lower, hz.upper)
    shift = np.asarray(w_m, dtype=float) / mats.eta**2
    tail = hz.tail
    upper = z0 + (b_max + tail) / mats.gain - shift
    lower = z0 + (b_min + tail) / mats.gain - shift
    xu = states[:, 0] + states[:, 1] / mats.eta
    return np.stack([upper - xu, xu - lower], axis=1)


def _midrange(result, controller) -> np.ndarray:
    """The w_m the QPs used: the recorded one, or 0 for nominal IS-MPC (Eq. (7))."""
    return result.w_m if controller.use_midrange else np.zeros_like(result.w_m)


def _stage_margins(result, builder: HorizonBuilder, k: int, wm: np.ndarray,
                   prev: np.ndarray | None = None) -> np.ndarray:
    """Margins (5 stages, 2 sides, 2 axes) at tick k: previous fed state (on the region of
    k-1), model successor, carried state, fed state with w_m^{k-1}, fed state with w_m^k.

    ``prev``, when given, is the first stage (the last stage of tick k-1)."""
    ex = result.extra
    fed = ex["mpc_state"]
    if prev is None:
        prev = margins(builder, float(result.t[k - 1]), fed[k - 1:k], wm[k - 1:k])[0]
    st = np.stack([ex["model_next"][k - 1], ex["next_state"][k - 1], fed[k], fed[k]])
    ws = np.stack([wm[k - 1], wm[k - 1], wm[k - 1], wm[k]])
    return np.concatenate([prev[None], margins(builder, float(result.t[k]), st, ws)])


def diagnose(result, controller) -> InfeasibilityReport:
    """The :class:`InfeasibilityReport` of a DART run (``result`` of
    :class:`~ismpc_edu.dart.closed_loop.DartClosedLoop`, ``controller`` its
    :class:`~ismpc_edu.core.ismpc.ISMPC`)."""
    builder = controller.builder
    ex = result.extra
    origin = ex.get("frame_origin")
    feas = result.feasible
    wm = _midrange(result, controller)
    dm = float(controller.robust.delta_max) if controller.robust is not None else 0.0
    events = []
    last_now: dict[int, np.ndarray] = {}  # tick -> margins of its fed state (its last stage)
    for k in np.flatnonzero(~feas.all(axis=1)):
        if k > 0:
            stages = _stage_margins(result, builder, k, wm, last_now.pop(k - 1, None))
            now = stages[-1]  # the fed state with w_m^k on the region of tick k
        else:
            stages = None
            now = margins(builder, float(result.t[k]), ex["mpc_state"][k:k + 1],
                          wm[k:k + 1])[0]
        last_now[k] = now
        moved = bool(k > 0 and origin is not None
                     and np.any(origin[k] != origin[k - 1]))
        for j in np.flatnonzero(~feas[k]):
            side = 0 if now[0, j] < now[1, j] else 1
            onset = bool(k == 0 or feas[k - 1, j])
            if stages is None:
                terms, before, cause = {}, math.nan, "first_qp"
            else:
                m = stages[:, side, j]
                terms = dict(zip(TERMS, np.diff(m).tolist(), strict=True))
                before = float(m[0])
                cause = min(terms, key=terms.get)
                if cause == "kick" and moved:
                    cause = "frame"
            band = float(abs(result.w[k, j] - wm[k, j]))
            events.append(InfeasibilityCause(
                t=float(result.t[k]), axis="xy"[j], side=("upper", "lower")[side],
                deficit=float(-now[side, j]), onset=onset,
                cause=cause if onset else "carried", margin_before=before, terms=terms,
                w_band=band, outside_band=band > dm, frame_changed=moved))
    return InfeasibilityReport(events=tuple(events), delta_max=dm)


def seen_disturbance(result, controller) -> dict[str, np.ndarray]:
    """What the controller saw between consecutive ticks, as the disturbance class
    (11)-(12) counts it, at every tick ``k >= 1`` after a feasible one, both axes.

    Returns
    -------
    dict with (n, 2) arrays
        ``band``: the worst-side margin lost by the reference and kick stages, expressed as
        the constant disturbance over one tick that loses it, ``eta^2 loss / (e^{eta dt}
        - 1)`` (m/s^2; the part Eq. (11) bounds by ``Delta^max``);
        ``jump``: ``|w_m^k - w_m^{k-1}|`` (m/s^2; Eq. (12));
        ``model``: the margin of the model's own successor ``m(A_k)`` (m, worst side;
        negative: the recursion itself failed, cause (f)).
    """
    builder = controller.builder
    eta, dt = builder.mats.eta, result.gait.control_dt
    per = (math.exp(eta * dt) - 1) / eta**2
    n = result.t.size
    band = np.full((n, 2), np.nan)
    model = np.full((n, 2), np.nan)
    ok = result.feasible
    wm = _midrange(result, controller)
    for k in range(1, n):
        if not np.all(np.isfinite(result.extra["mpc_state"][k])):
            continue
        m = _stage_margins(result, builder, k, wm)
        loss = -(m[3] - m[1])  # reference + kick, per side and axis
        for j in (0, 1):
            if ok[k - 1, j]:
                band[k, j] = max(loss[0, j], loss[1, j], 0.0) / per
                model[k, j] = min(m[1, 0, j], m[1, 1, j])
    jump = np.full((n, 2), np.nan)
    jump[1:] = np.abs(np.diff(wm, axis=0))
    return {"band": band, "jump": jump, "model": model}

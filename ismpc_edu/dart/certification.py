"""A certified configuration: parameters for which Eq. (20) and the exact Props. 1-2 hold
for the disturbance the DART loop actually injects, and the map of where they can.

Three facts fix the design (measured with :mod:`ismpc_edu.dart.infeasibility`):

1. **The theorem needs the controller re-solved every delta.** The recursion (A6) of
   ``docs/theorem_derivation.md`` shifts the plan by one sample; at ``control_dt < delta``
   no sufficient condition is proven. The certified gait has ``control_dt = delta``
   (0.01 s: the paper's 100 Hz), T_c = 0.15 s (:func:`select_certified_gait`).
2. **Props. 1-2 hold for a fixed class (11)-(12).** Between two ticks the margin of x_u
   loses (i) the change of ``w_m`` (cause (b), Eq. (12)) and (ii) what the loop adds to
   the model's own successor (the reference and the measurement kick, causes (a)/(f)).
   With ``w_m = w_hat`` the observer's estimate moves by 0.10 m/s^2 per tick (median) and
   up to 0.45 (the paper's Delta^max is 0.08 per *delta*): every onset of the earlier
   certified preset was such a jump. So ``w_m`` is **rate-limited**: it moves towards
   ``w_hat`` by at most :data:`MIDRANGE_RATE` per tick (``DartOptions.midrange_rate``,
   1 m/s^3), and the whole-body reference integrates that ``w_m`` (not ``w_hat``,
   ``DartOptions.reference_w``).
3. **Delta^max must bound what the controller sees.** With a jump bound ``eps`` separate
   from the band ``Delta`` (``|w - w_m| <= Delta``), the bound on gamma (A10) becomes

       gamma^max = eps / eta^2 + Delta (e^{eta delta} - 1) / eta^2

   (``eps = Delta``: Prop. 1, Eq. (22); ``eps = 0``: Prop. 2, Eq. (23)), and
   ``r_min = (gamma^max + mu^max) / beta_per_r`` in the exact form (A12). The band the
   loop injects is measured by :func:`ismpc_edu.dart.infeasibility.seen_disturbance`
   (margin lost per tick by the reference and the kick, as the constant disturbance over
   one tick that loses it) over push and ramps runs, seeds 0-2
   (:func:`measure`, committed in ``share/certification_measured.json``). The rule:
   ``Delta = max(paper's Delta^max, MARGIN x measured max)``, ``MARGIN = 1.2``.

The blend gain of the measurement correction is 0.02 per tick (time constant 0.5 s): with
the default 0.1 the sensor noise alone puts kicks of up to 0.55 m/s^2 equivalent into the
fed state, above the largest band any NAO setting tolerates (0.61 m/s^2 at T_c = 0.1 s,
delta = 0.01 s, see :func:`satisfiability_map`).

This certificate is *empirical* in one place: the band is the largest one measured (times
the margin), not a proven bound on the robot; everything else is the exact recursion.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ismpc_edu.core.feasibility import beta_per_unit_slope, mu_max, restriction_slope_bounds
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.sim.safe_files import write_json

__all__ = ["PAPER_DISTURBANCES", "MIDRANGE_RATE", "BLEND_GAIN", "MARGIN", "R_FRACTION",
           "CertificationRow", "certify", "gamma_split", "r_min_split",
           "MeasuredCertificate", "certify_measured", "satisfiability_map",
           "certified_gait", "certified_robust", "certified_dart_options", "measure",
           "load_measured", "MEASURED_PATH", "first_qp_feasible", "select_certified_gait",
           "one_gait_robust", "one_gait_dart_options",
           "nominal_infeasible_by_horizon"]

#: (name, Delta^max (m/s^2), proposition) of the paper's two disturbances (Sect. IV)
PAPER_DISTURBANCES = (("push", 0.08, 1), ("ramps", 0.28, 2))
#: Largest change of w_m per second (m/s^3); per tick it is ``MIDRANGE_RATE * control_dt``.
MIDRANGE_RATE = 1.0
#: Blend gain of the certified loop on (x_c, xdot_c, x_z), per tick.
BLEND_GAIN = 0.02
#: Safety factor on the largest measured band.
MARGIN = 1.2
#: The slope used, as a fraction of Eq. (20)'s ``d / (2 T_c)``: the largest restriction
#: gain beta (A8) with 3 % to spare; the certificate asks ``r_min <= r``.
R_FRACTION = 0.97
#: The committed measurement of :func:`measure`.
MEASURED_PATH = Path(__file__).resolve().parents[1] / "share" / "certification_measured.json"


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
    control_rate_ok : bool
        ``control_dt == delta``: the recursion of Props. 1-2 is proven only then
        (``both_ok`` requires it).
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
    control_rate_ok: bool = True

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def _rate_ok(gait: GaitParams) -> bool:
    return abs(gait.control_dt - gait.delta) <= 1e-12


def certify(gait: GaitParams, delta_max_push: float = 0.08, delta_max_ramps: float = 0.28,
            form: str = "exact") -> CertificationRow:
    """Check Eqs. (20), (22) and (23) (``form`` of the lower bounds) for ``gait``, with
    the paper's classes (Prop. 1 for the push, Prop. 2 for the ramps)."""
    push = restriction_slope_bounds(gait, delta_max_push, 1, form=form)
    ramps = restriction_slope_bounds(gait, delta_max_ramps, 2, form=form)
    r = max(push.r_min, ramps.r_min)
    rate = _rate_ok(gait)
    both = r <= push.r_max and rate
    return CertificationRow(
        control_horizon=gait.control_horizon, delta=gait.delta,
        delta_max_push=delta_max_push, delta_max_ramps=delta_max_ramps,
        r_min_push=push.r_min, r_min_ramps=ramps.r_min, r_max=push.r_max,
        push_ok=push.satisfiable, ramps_ok=ramps.satisfiable, both_ok=both,
        r=r if both else float("nan"), control_rate_ok=rate)


def gamma_split(gait: GaitParams, band: float, jump: float) -> float:
    """Bound on gamma of (A5) for ``|w - w_m| <= band`` and ``|w_m^{k+1} - w_m^k| <=
    jump``: ``jump / eta^2 + band (e^{eta delta} - 1) / eta^2`` (Eq. (A10) with the two
    bounds apart; ``jump = band`` is Prop. 1's, ``jump = 0`` Prop. 2's)."""
    eta = gait.eta
    return jump / eta**2 + band * (math.exp(eta * gait.delta) - 1) / eta**2


def r_min_split(gait: GaitParams, band: float, jump: float, v_max: float | None = None
                ) -> float:
    """Exact lower bound on r (A12) with :func:`gamma_split`, m/s."""
    if v_max is None:
        from ismpc_edu.core.footsteps import FootstepPlan

        v_max = float(FootstepPlan.generate(gait).max_centre_speed().max())
    beta = beta_per_unit_slope(gait, "exact")
    return ((gamma_split(gait, band, jump) + mu_max(gait, v_max, "exact")) / beta
            if beta > 0 else math.inf)


def first_qp_feasible(gait: GaitParams, r: float) -> bool:
    """The first QP (the loop's initial state: CoM and ZMP on the first box centre, at
    rest) is feasible with the linear restriction of slope r (the theorem's t_0
    hypothesis; cause (d) of :mod:`ismpc_edu.dart.infeasibility`)."""
    from ismpc_edu.core.footsteps import FootstepPlan
    from ismpc_edu.core.ismpc import ISMPC
    from ismpc_edu.core.restriction import LinearRestriction

    plan = FootstepPlan.generate(gait)
    c0 = plan.zmp_centre(0.0)
    ctrl = ISMPC(gait, plan, RobustParams(delta_max=0.0, r=r),
                 restriction=LinearRestriction(r))
    return bool(ctrl.step(0.0, np.array([c0, [0.0, 0.0], c0]), (0.0, 0.0)).feasible.all())


@dataclass(frozen=True)
class MeasuredCertificate:
    """The certificate for the band the loop was measured to inject.

    Attributes
    ----------
    band_push, band_ramps : float
        Largest measured band (m/s^2) of the runs.
    delta_push, delta_ramps : float
        The Delta used: ``max(paper's, MARGIN x measured)``.
    jump : float
        The w_m jump bound per tick (rate limit; 0 on the ramps, where w_m = 0).
    r_min_push, r_min_ramps, r_max, r : float
        Exact (A12) bounds with :func:`gamma_split`, Eq. (20), and the slope used
        (:data:`R_FRACTION` of ``r_max``).
    control_rate_ok, first_qp_ok, holds : bool
        ``control_dt == delta``; the first QP is feasible with r; everything holds.
    """

    band_push: float
    band_ramps: float
    delta_push: float
    delta_ramps: float
    jump: float
    r_min_push: float
    r_min_ramps: float
    r_max: float
    r: float
    control_rate_ok: bool
    first_qp_ok: bool
    holds: bool

    def as_dict(self) -> dict:
        return dict(self.__dict__)

    def rows(self) -> list[dict[str, str]]:
        """The certificate as a short table for a notebook: quantity, push, ramps."""
        def yes(ok: bool) -> str:
            return "yes" if ok else "no"

        return [
            {"quantity": "largest measured band [m/s²]", "push": f"{self.band_push:.3f}",
             "ramps": f"{self.band_ramps:.3f}"},
            {"quantity": "Δmax used [m/s²]", "push": f"{self.delta_push:.3f}",
             "ramps": f"{self.delta_ramps:.3f}"},
            {"quantity": "r_min, exact (A12) [m/s]", "push": f"{self.r_min_push:.4f}",
             "ramps": f"{self.r_min_ramps:.4f}"},
            {"quantity": "r used / r_max (20) [m/s]", "push": f"{self.r:.4f} / {self.r_max:.4f}",
             "ramps": f"{self.r:.4f} / {self.r_max:.4f}"},
            {"quantity": "QP re-solved every δ; first QP feasible",
             "push": f"{yes(self.control_rate_ok)}; {yes(self.first_qp_ok)}", "ramps": "same"},
            {"quantity": "certificate holds", "push": yes(self.holds), "ramps": yes(self.holds)},
        ]


def certify_measured(gait: GaitParams, band_push: float, band_ramps: float,
                     rate: float = MIDRANGE_RATE, margin: float = MARGIN
                     ) -> MeasuredCertificate:
    """Eq. (20) and the exact (A12) with the measured bands (module docstring)."""
    dp = max(PAPER_DISTURBANCES[0][1], margin * band_push)
    dr = max(PAPER_DISTURBANCES[1][1], margin * band_ramps)
    jump = rate * gait.control_dt
    rp, rr = r_min_split(gait, dp, jump), r_min_split(gait, dr, 0.0)
    r_max = gait.zmp_box / (2 * gait.control_horizon)
    r = R_FRACTION * r_max
    rate_ok = _rate_ok(gait)
    first = first_qp_feasible(gait, r)
    return MeasuredCertificate(
        band_push=band_push, band_ramps=band_ramps, delta_push=dp, delta_ramps=dr,
        jump=jump, r_min_push=rp, r_min_ramps=rr, r_max=r_max, r=r,
        control_rate_ok=rate_ok, first_qp_ok=first,
        holds=bool(max(rp, rr) <= r and rate_ok and first))


def _with(gait: GaitParams, control_horizon: float, delta: float) -> GaitParams | None:
    """``gait`` with ``T_c`` and ``delta`` (the preview keeps ``T_p - T_c``), the
    controller re-solved every ``delta``; None if that is not a valid setting."""
    try:
        return gait.replace(delta=delta, control_horizon=control_horizon,
                            preview_horizon=round(control_horizon
                                                  + (gait.preview_horizon
                                                     - gait.control_horizon), 10),
                            control_dt=delta)
    except Exception:  # noqa: BLE001 - not a multiple of delta: no such setting
        return None


def satisfiability_map(gait: GaitParams, control_horizons=None, deltas=(0.01, 0.02, 0.025,
                       0.05, 0.1), delta_max_values=(0.04, 0.08, 0.16, 0.28, 0.45, 0.6),
                       rate: float = MIDRANGE_RATE, form: str = "exact") -> list[dict]:
    """Where Eq. (20) and the exact (22)/(23) can hold, over ``(T_c, delta, Delta^max)``,
    with the controller re-solved every delta (``control_dt = delta``).

    Each row holds, for ``Delta^max`` as both disturbances' band: the lower bounds of
    Prop. 1 as printed (``r_min_push``, jump = Delta), of the rate-limited mid-range
    (``r_min_push_limited``, jump = ``rate x delta``) and of Prop. 2 (``r_min_ramps``),
    ``r_max`` (Eq. (20)) and the flags; ``band_tolerable`` is the largest band for which
    (A12) can hold with jump 0 (ramps) and ``band_tolerable_limited`` with the rate
    limit. Settings that are not valid gaits are left out.
    """
    if control_horizons is None:
        control_horizons = np.round(np.arange(0.1, 1.01, 0.05), 10)
    rows = []
    for tc in control_horizons:
        for de in deltas:
            g = _with(gait, float(tc), float(de))
            if g is None:
                continue
            beta = beta_per_unit_slope(g, form)
            from ismpc_edu.core.footsteps import FootstepPlan

            v = float(FootstepPlan.generate(g).max_centre_speed().max())
            budget = g.zmp_box / (2 * g.control_horizon) * beta - mu_max(g, v, form)
            per = gamma_split(g, 1.0, 0.0)
            jump = rate * de
            for dm in delta_max_values:
                row = certify(g, dm, dm, form=form).as_dict()
                row["delta_max"] = float(dm)
                row["r_min_push_limited"] = r_min_split(g, dm, jump, v)
                row["push_limited_ok"] = row["r_min_push_limited"] <= row["r_max"]
                row["band_tolerable"] = max(budget / per, 0.0)
                row["band_tolerable_limited"] = max((budget - jump / g.eta**2) / per, 0.0)
                rows.append(row)
    return rows


def nominal_infeasible_by_horizon(gait: GaitParams | None = None, control_horizons=None,
                                  duration: float = 10.0) -> list[dict]:
    """Infeasible QPs of nominal IS-MPC walking undisturbed on the exact LIP (``--scenario
    none``), per control horizon, the controller re-solved every 0.01 s (``gait``:
    ``nao_dart``; the preview keeps ``T_p - T_c``).  A gait on which nominal IS-MPC cannot
    walk undisturbed says nothing about disturbances: the ``certified`` preset's 0.15 s
    is one, and ``one_gait``'s 0.45 s is the shortest on the 0.05 s grid that is not."""
    from ismpc_edu.core.params import preset
    from ismpc_edu.sim.simulate import run_scenario

    base = gait or preset("nao_dart")
    if control_horizons is None:
        control_horizons = np.round(np.arange(0.1, 1.01, 0.05), 10)
    rows = []
    for tc in control_horizons:
        g = _with(base, float(tc), 0.01)
        if g is None:
            continue
        res = run_scenario("none", "nominal", gait=g, duration=duration)
        rows.append({"control_horizon": float(tc),
                     "infeasible_steps": int(res.summary()["infeasible_steps"])})
    return rows


def load_measured(path: Path | str = MEASURED_PATH) -> dict:
    """The committed measurement of :func:`measure`."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


def select_certified_gait(base: GaitParams | None = None,
                          deltas=(0.01, 0.02, 0.025, 0.05, 0.1)) -> GaitParams:
    """How the ``certified`` preset's (T_c, delta) were chosen: re-solved every delta,
    the setting with the largest tolerable band (:func:`satisfiability_map`,
    ``band_tolerable``) whose first QP is feasible with ``r = R_FRACTION d/(2 T_c)``
    (T_c = 0.1 s, delta = 0.01 s tolerates more, 0.61 m/s^2, but its first QP is not)."""
    from ismpc_edu.core.params import preset

    base = base or preset("nao_dart")
    rows = satisfiability_map(base, deltas=deltas, delta_max_values=(0.08,),
                              control_horizons=np.round(np.arange(0.1, 0.51, 0.05), 10))
    for row in sorted(rows, key=lambda r: -r["band_tolerable"]):
        g = _with(base, row["control_horizon"], row["delta"])
        if first_qp_feasible(g, R_FRACTION * row["r_max"]):
            return g
    raise ValueError("no setting has a feasible first QP")


def certified_gait() -> tuple[GaitParams, MeasuredCertificate]:
    """The ``certified`` preset and its certificate from the committed measurement."""
    from ismpc_edu.core.params import preset

    g = preset("certified")
    m = load_measured()
    return g, certify_measured(g, m["band_push"], m["band_ramps"], m["rate"], m["margin"])


def certified_robust(scenario: str, gait: GaitParams) -> RobustParams:
    """Robust parameters of ``scenario`` under a certified gait: Delta and the
    proposition of the measured certificate, ``r`` the slope that certifies both (exact
    bounds). For a gait other than the preset, the certificate of that gait with the
    committed bands."""
    from ismpc_edu.sim.scenarios import make_scenario

    m = load_measured()
    cert = certify_measured(gait, m["band_push"], m["band_ramps"], m["rate"], m["margin"])
    rp = make_scenario(scenario, gait).robust
    if rp.restriction == "none":
        return rp.replace(bound_form="exact")
    dm = cert.delta_push if rp.proposition == 1 else cert.delta_ramps
    return rp.replace(r=float(cert.r), delta_max=float(dm), bound_form="exact")


def one_gait_robust(scenario: str, gait: GaitParams) -> RobustParams:
    """Robust parameters of ``scenario`` on the ``one_gait`` preset: the paper's
    Delta^max (:data:`PAPER_DISTURBANCES`), the exact bounds and ``r = R_FRACTION d /
    (2 T_c)``, within Eq. (20) (``--scenario none`` takes the push's)."""
    from ismpc_edu.sim.scenarios import make_scenario

    rp = make_scenario("push" if scenario == "none" else scenario, gait).robust
    dm = {n: d for n, d, _ in PAPER_DISTURBANCES}
    return rp.replace(r=R_FRACTION * gait.zmp_box / (2 * gait.control_horizon),
                      delta_max=dm["ramps" if rp.proposition == 2 else "push"],
                      bound_form="exact")


def one_gait_dart_options(midrange_source: str | None = None, feedback: str = "estimate"):
    """The DART loop of the ``one_gait`` preset: the default loop (``feedback``
    ``"estimate"``) with w_m rate-limited to :data:`MIDRANGE_RATE`, as the bounds of
    :func:`one_gait_robust` assume; ``feedback="blend"`` gives the certified loop's blend
    (:data:`BLEND_GAIN`)."""
    import dataclasses

    return dataclasses.replace(certified_dart_options(midrange_source), feedback=feedback)


def certified_dart_options(midrange_source: str | None = None):
    """The DART loop options of the certified configuration: ``feedback="blend"`` with
    gain :data:`BLEND_GAIN`, w_m rate-limited to :data:`MIDRANGE_RATE`, the reference on
    w_m (module docstring).

    The certificate (the band of ``share/certification_measured.json``) was measured with
    this loop; fed the observer's estimate (``feedback="estimate"``, the default of
    :class:`~ismpc_edu.dart.options.DartOptions`) the loop injects a band an order
    of magnitude larger (``python -m ismpc_edu.dart.outcomes``)."""
    from ismpc_edu.core.params import preset
    from ismpc_edu.dart.options import DartOptions

    dt = preset("certified").control_dt
    return DartOptions(midrange_source=midrange_source, feedback="blend",
                       blend_gains=(BLEND_GAIN,) * 3,
                       midrange_rate=MIDRANGE_RATE * dt, reference_w="w_m")


def measure(seeds=(0, 1, 2), ramp_seeds=(0, 1, 2, 3, 4), duration: float = 10.0,
            path: Path | str | None = None) -> dict:
    """Run the certified configuration in DART (robust; push: ``seeds``, ramps: the
    course seeds ``ramp_seeds`` of the map) and
    measure the band and jumps the controller saw
    (:func:`ismpc_edu.dart.infeasibility.seen_disturbance`); write it to ``path``.

    The band depends on r (the loop is closed): it is measured at the r the certificate
    then checks (``r`` recorded), so the certificate is a fixed point.
    """
    from ismpc_edu.core.params import preset
    from ismpc_edu.dart.closed_loop import DartClosedLoop
    from ismpc_edu.dart.infeasibility import seen_disturbance

    g = preset("certified")
    runs = []
    for scenario in ("push", "ramps"):
        rp = certified_robust(scenario, g)
        for seed in (seeds if scenario == "push" else ramp_seeds):
            loop = DartClosedLoop(scenario, "robust", gait=g, robust=rp, duration=duration,
                                  seed=seed, options=certified_dart_options())
            res = loop.run()
            sd = seen_disturbance(res, loop.controller)
            band = sd["band"][np.isfinite(sd["band"])]
            jump = sd["jump"][np.isfinite(sd["jump"])]
            s = res.summary()
            runs.append({"scenario": scenario, "seed": int(seed), "r": float(rp.r),
                         "band_max": float(band.max()),
                         "band_p99": float(np.percentile(band, 99)),
                         "jump_max": float(jump.max()) if jump.size else 0.0,
                         "model_margin_min": float(np.nanmin(sd["model"])),
                         "infeasible_steps": s["infeasible_steps"], "fell": s["fell"],
                         "fall_time": s["fall_time"]})
    out = {"rate": MIDRANGE_RATE, "margin": MARGIN, "blend_gain": BLEND_GAIN,
           "band_push": max(r["band_max"] for r in runs if r["scenario"] == "push"),
           "band_ramps": max(r["band_max"] for r in runs if r["scenario"] == "ramps"),
           "runs": runs}
    if path is not None:
        write_json(path, out)
    return out


if __name__ == "__main__":  # python -m ismpc_edu.dart.certification [--write]
    import sys

    data = measure(path=MEASURED_PATH if "--write" in sys.argv else None)
    print(json.dumps({k: v for k, v in data.items() if k != "runs"}))
    for run in data["runs"]:
        print(run)

"""Every number of Sect. IV recomputed, and the paper's claims put to the test.

``python -m ismpc_edu.studies.paper_check`` prints the Markdown of ``docs/paper_check.md``.
Each :class:`Check` holds the paper's value, ours, and whether they agree.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from ismpc_edu.core.disturbances import check_membership
from ismpc_edu.core.feasibility import (
    beta_per_unit_slope,
    gamma_max,
    mu_max,
    restriction_slope_bounds,
)
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.core.restriction import LinearRestriction

NAO_MASS = 5.1954  # kg, sum of the published link masses (robots/README.md)


@dataclass(frozen=True)
class Check:
    """One number of the paper against the library's."""

    what: str
    paper: str
    ours: str
    agrees: bool
    note: str = ""


def _f(x: float, n: int = 4) -> str:
    return f"{x:.{n}g}"


def section_iv_checks(gait: GaitParams | None = None) -> list[Check]:
    """The numbers of Sect. IV and of the formulas they come from."""
    g = gait or preset("paper")
    eta = g.eta
    out: list[Check] = []
    out.append(Check("eta = sqrt(g / z_c) (Eq. 1), z_c = 0.33 m", "(not printed)",
                     _f(eta, 5) + " 1/s", True))
    b1 = restriction_slope_bounds(g, 0.08, 1)
    out.append(Check("push: r from Eq. (22), Delta^max = 0.08", "0.071", _f(b1.r_min, 4),
                     round(b1.r_min, 3) == 0.071, "mu^max = " + _f(b1.mu_max, 3)))
    out.append(Check("push: r <= d / (2 T_c) (Eq. 20)", "r = 0.071 used",
                     f"r_max = {_f(b1.r_max)}", False,
                     "0.071 > 0.025: the restricted box (18) is empty from t = 0.35 s on, "
                     "so Eq. (17) fails and every QP of the paper's robust run is infeasible"))
    b2 = restriction_slope_bounds(g, 0.28, 2)
    out.append(Check("ramps: r from Eq. (23), Delta^max = 0.28", "0.035", _f(b2.r_min, 4),
                     abs(b2.r_min - 0.035) < 5e-4,
                     "no reading of (22)/(23) with the paper's values gives 0.035; "
                     f"(22) would give {_f(restriction_slope_bounds(g, 0.28, 1).r_min)}"))
    out.append(Check("ramps: r <= d / (2 T_c) (Eq. 20)", "r = 0.035 used",
                     f"r_max = {_f(b2.r_max)}", 0.035 <= b2.r_max,
                     "0.035 > 0.025 as well"))
    out.append(Check("ramps: g sin(1.6 deg)", "0.28 m/s^2",
                     _f(g.gravity * math.sin(math.radians(1.6)), 4) + " m/s^2",
                     abs(g.gravity * math.sin(math.radians(1.6)) - 0.28) < 0.005,
                     "rounded up in the paper"))
    out.append(Check("push: 3.2 N <-> 0.71 m/s^2", "4.5 kg implied",
                     f"{3.2 / 0.71:.3g} kg; NAO H25 V4 weighs {NAO_MASS} kg -> "
                     f"{NAO_MASS * 0.71:.3g} N", False,
                     "we keep the acceleration (0.71 m/s^2) and apply m * a in DART"))
    out.append(Check("tolerable Delta^max (remark after Prop. 2), Eq. (22)", "(not printed)",
                     _f(b1.delta_max_tolerable) + " m/s^2", True,
                     "below the 0.08 of the push scenario"))
    out.append(Check("tolerable Delta^max, Eq. (23)", "(not printed)",
                     _f(b2.delta_max_tolerable) + " m/s^2", True,
                     "below the 0.28 of the ramps scenario"))
    lin = LinearRestriction(0.071)
    out.append(Check("beta for R = r t (proof of Prop. 1)", "r delta (1 - e^{-eta T_c})",
                     "r delta (1 - e^(-eta (T_c - delta))): "
                     f"{_f(lin.beta_exact(eta, g.delta, g.control_horizon))} vs printed "
                     f"{_f(lin.beta_paper(eta, g.delta, g.control_horizon))}",
                     False, "the proof integrates over [t_{k+1}, t_{k+C}]; 0.14 % here, "
                            "8 % at T_c = 0.3 s"))
    gp = gamma_max(g, 0.28, 2)
    out.append(Check("gamma bound, proof of Prop. 2",
                     "Delta e^{eta delta}(e^{eta delta}-1)/eta^2",
                     f"Delta (e^(eta delta) - 1)/eta^2 = {_f(gp)}", False,
                     f"the proof's extra e^(eta delta) = {_f(math.exp(eta * g.delta))} is a "
                     "typo: Eq. (23) and the integral agree with us"))
    # Eq. (24) as printed reads beta <= mu + gamma; Prop. 1's proof needs the restriction
    # term beta to cover gamma^max + mu^max ((22) is that with equality at r_min)
    cover = b1.gamma_max + b1.mu_max
    out.append(Check("Eq. (24): direction of the inequality", "beta <= mu^max + gamma^max",
                     f"beta >= gamma^max + mu^max = {_f(cover)} m (push, Delta^max = 0.08)",
                     False,
                     "reversed in print: Prop. 1 needs the restriction to cover the "
                     "disturbance (beta at least gamma^max + mu^max)"))
    out.append(Check("Eq. (14): symbol of the exponent", "omega",
                     f"eta = {_f(eta, 4)} 1/s", False,
                     "omega is written for eta (the only natural frequency of the LIP)"))
    w = lin.weighted_integral(eta, g.control_horizon)
    out.append(Check("Eq. (21): restriction term", "int e^{-eta(tau-t_k)} R dtau",
                     f"eta * int ... = {_f(w)} m (r = 0.071)", False,
                     f"without eta the term is {_f(w / eta)} m s, not a length: the eta "
                     "of Eq. (8) must multiply it"))
    ex = beta_per_unit_slope(g, "exact") / beta_per_unit_slope(g, "paper")
    out.append(Check("beta / r for the sampled QP with x_z^k as a state (Eq. A8)",
                     "delta (1 - e^{-eta T_c})", f"smaller by {1 / ex:.4g}", False,
                     "x_z^{k+1} is fixed by the extended model (4), so only the later "
                     "samples absorb the disturbance (docs/theorem_derivation.md)"))
    v = 0.5
    mu_ratio = mu_max(g, v, "exact") / mu_max(g, v, "paper")
    out.append(Check("mu^max for the sampled anticipative tail (Eq. A9)",
                     "e^{-eta T_p} (1 - e^{-eta delta}) / eta v_z^max",
                     f"e^(-eta (T_p - delta)) ...: larger by {mu_ratio:.4g}", False,
                     "the velocity that enters the preview at t_{k+1} is weighted by "
                     "e^{-(P-1) eta delta}; at T_p = 1 s this broke the bound by 0.12 mm"))
    e1 = restriction_slope_bounds(g.replace(control_horizon=0.2), 0.05, 2, form="exact")
    p1 = restriction_slope_bounds(g.replace(control_horizon=0.2), 0.05, 2, form="paper")
    out.append(Check("sufficient condition (22)-(23) for the QP as posed (Eq. A12), "
                     "T_c = 0.2 s, Delta^max = 0.05, Prop. 2",
                     f"r >= {p1.r_min:.4f}", f"r >= {e1.r_min:.6f}", False,
                     "tight: the adversaries break r_min (1 - 1e-6) and not r_min (1 + 1e-6)"))
    return out


@dataclass(frozen=True)
class ClaimRun:
    """One closed-loop run of the claim study."""

    scenario: str
    controller: str
    control_dt: float
    control_horizon: float
    r: float | None
    form: str
    infeasible_steps: int
    internally_stable: bool
    zmp_left_foot: bool
    steps_completed: int
    satisfiable: bool
    class_member: bool
    max_midrange_jump: float


def claim_study(duration: float = 10.0) -> list[ClaimRun]:
    """Nominal vs robust with the paper's parameters, and the parameters under which the
    guarantee of Props. 1-2 is observed (MPC re-solved every delta, T_c = 0.2 s, a 2 s
    initial double support, r from the exact form)."""
    from ismpc_edu.sim.simulate import run_scenario

    runs: list[ClaimRun] = []
    paper = preset("paper")
    short = paper.replace(control_horizon=0.2, initial_double_support=2.0)
    cases = [
        (paper, "paper"),
        (short.replace(control_dt=0.05), "paper"),
        (short.replace(control_dt=0.05), "exact"),
        (short, "exact"),
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for scenario, dm, prop in (("push", 0.08, 1), ("ramps", 0.28, 2)):
            for g, form in cases:
                for controller in ("nominal", "robust"):
                    if controller == "nominal" and form == "exact":
                        continue
                    rp = RobustParams(delta_max=dm, proposition=prop, bound_form=form)
                    res = run_scenario(scenario, controller, gait=g, robust=rp,
                                       duration=duration)
                    s = res.summary()
                    sat = restriction_slope_bounds(g, dm, prop, form=form).satisfiable
                    axis = 1 if scenario == "push" else 0
                    mem = check_membership(res.t, res.w[:, axis], dm, g.delta,
                                           w_m=res.w_m[:, axis])
                    runs.append(ClaimRun(
                        scenario, controller, g.control_dt, g.control_horizon,
                        res.extra.get("r"), form, s["infeasible_steps"],
                        s["internally_stable"], s["zmp_left_foot"], s["steps_completed"],
                        sat, mem.member, mem.max_midrange_jump))
    return runs


def worst_case_study(seeds: int = 12, duration: float = 8.0) -> list[dict]:
    """Runs with infeasible QPs out of ``2 * seeds`` (random and worst-case members of the
    class), r from the printed bound vs the exact one, MPC re-solved every delta,
    T_c = 0.2 s, 2 s initial double support, mid-range known (oracle). Weak members: the
    adversaries of :func:`adversary_study` are the real test (notebook 06 shows both)."""
    from ismpc_edu.core.disturbances import RandomClassDisturbance
    from ismpc_edu.core.footsteps import FootstepPlan
    from ismpc_edu.core.ismpc import ISMPC
    from ismpc_edu.sim.simulate import LoopOptions, simulate_lip

    g = preset("paper").replace(control_horizon=0.2, control_dt=0.05,
                                initial_double_support=2.0)
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for prop, dm in ((2, 0.05), (2, 0.28), (1, 0.05)):
            for form in ("paper", "exact"):
                b = restriction_slope_bounds(g, dm, prop, form=form)
                bad = 0
                ticks = 0
                for seed in range(seeds):
                    for worst in (False, True):
                        d = RandomClassDisturbance(
                            delta_max=dm, delta=g.delta, duration=duration, seed=seed,
                            step_fraction=1.0 if prop == 1 else 0.0, worst_case=worst,
                            midrange_bound=0.3)
                        c = ISMPC(g, FootstepPlan.generate(g),
                                  RobustParams(delta_max=dm, r=b.r_min, proposition=prop))
                        r = simulate_lip(g, c, d, LoopOptions(duration=duration,
                                                              midrange_source="oracle"))
                        n = int((~r.feasible.all(axis=1)).sum())
                        bad += n > 0
                        ticks += n
                rows.append({"proposition": prop, "delta_max": dm, "form": form,
                             "r": b.r_min, "satisfiable": b.satisfiable,
                             "runs_with_infeasible_qp": bad, "runs": 2 * seeds,
                             "infeasible_ticks": ticks})
    return rows


def adversary_study(duration: float = 6.0) -> list[dict]:
    """The three adversaries of :mod:`ismpc_edu.studies.adversaries` against r from the printed
    bound and from the exact one (Eq. (A12)), MPC re-solved every delta, in a few cells
    of the theorem grid (:func:`ismpc_edu.studies.adversarial_study.theorem_cell`)."""
    from ismpc_edu.studies.adversarial_study import CellSpec, theorem_cell

    cells = [CellSpec(0.2, 2.0, 0.05, 0.05, 2), CellSpec(0.2, 2.0, 0.05, 0.28, 2),
             CellSpec(0.2, 2.0, 0.05, 0.05, 1), CellSpec(0.2, 1.0, 0.05, 0.05, 2),
             CellSpec(0.4, 1.0, 0.1, 0.02, 1)]
    rows = []
    for c in cells:
        res = theorem_cell(c, duration=duration)
        for form, r in (("paper", res.r_paper), ("exact", res.r_exact)):
            row = {"cell": f"T_c {c.control_horizon}, T_p {c.preview_horizon}, delta "
                           f"{c.delta}, Prop. {c.proposition}, Delta^max {c.delta_max}",
                   "form": form, "r": r}
            for kind in ("greedy", "receding", "footstep"):
                v = res.runs[f"{form}/{kind}"]
                row[kind] = (v["min_margin"], v["infeasible"], v["member"])
            rows.append(row)
    return rows


#: Margins of x_u below this (m) are float64 rounding of a zero margin: their sign and digits
#: depend on the CPU's vector path (seen: -9.76e-18 on one x86_64 machine, -3.47e-18 on
#: another), so the report prints them as 0.
ROUNDOFF_TOL_M = 1e-12


def format_margin(margin: float, tol: float = ROUNDOFF_TOL_M) -> str:
    """A margin of x_u (m) for the report: ``0`` when ``|margin| < tol``, else 3 digits."""
    return "0" if abs(margin) < tol else f"{margin:.2e}"


def markdown(duration: float = 10.0) -> str:
    """The whole report as Markdown."""
    lines = ["# Paper check: Sect. IV recomputed by `ismpc_edu`", "",
             "Generated by `python -m ismpc_edu.studies.paper_check` (do not edit by hand).", "",
             "| quantity | paper | ismpc_edu | agrees | note |", "|---|---|---|---|---|"]
    for c in section_iv_checks():
        lines.append(f"| {c.what} | {c.paper} | {c.ours} | {'yes' if c.agrees else 'NO'} | "
                     f"{c.note} |")
    lines += ["", "## Claims in closed loop (LIP plant, 10 s)", "",
              "`infeasible` counts controller ticks with an infeasible QP; the declared "
              "fallback keeps the loop going (README).", "",
              "| scenario | controller | control dt | T_c | r | r from | (22)/(23) satisfiable | "
              "w in class (11)-(12) | infeasible | internally stable | ZMP left foot | steps |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in claim_study(duration):
        rr = "-" if r.r is None else f"{r.r:.4f}"
        lines.append(f"| {r.scenario} | {r.controller} | {r.control_dt} | {r.control_horizon} | "
                     f"{rr} | {r.form if r.controller == 'robust' else '-'} | "
                     f"{r.satisfiable if r.controller == 'robust' else '-'} | "
                     f"{r.class_member} (max w_m jump {r.max_midrange_jump:.2f}) | "
                     f"{r.infeasible_steps} | {r.internally_stable} | {r.zmp_left_foot} | "
                     f"{r.steps_completed} |")
    lines += ["", "Reading: with the paper's parameters the robust QP is infeasible at every "
              "tick (r violates Eq. 20) yet, under the fallback, the LIP stays internally "
              "stable and the ZMP stays on the real sole, while nominal IS-MPC diverges. "
              "The guarantee itself is observed only where (22)-(23) are satisfiable "
              "(T_c = 0.2 s), with the MPC re-solved every delta as in the proof and with "
              "the exact form of the bound; at 100 Hz on a 0.05 s grid sliding by 0.01 s the "
              "recursion of the proof does not apply and infeasible QPs reappear. The push "
              "(a 0.71 m/s^2 step) is not a member of the class with Delta^max = 0.08: "
              "(12) allows the mid-range to change by 0.08 per delta, the step needs 0.71, "
              "so no proposition covers Sim. 1.", "",
              "## Is the sufficient condition sufficient? The strongest adversaries", "",
              "MPC re-solved every delta, initial double support 2 s, mid-range known to "
              "the controller, adversaries from 0.5 s on, 6 s per run. Each entry: the "
              "smallest margin of x_u to the edge of the region (21) over the run (m; "
              "negative: outside; 0: zero within "
              f"{ROUNDOFF_TOL_M:.0e} m, the float64 rounding) / QPs infeasible (beyond "
              "`FEAS_TOL_XU` = 1e-6 m) / "
              "signal in the class (11)-(12). Derivation: `docs/theorem_derivation.md`; "
              "whole grid: `ismpc-edu theorem`.", "",
              "| cell | r from | r | greedy | receding (3 delta) | footstep bang-bang |",
              "|---|---|---|---|---|---|"]
    for row in adversary_study():
        cells = " | ".join(f"{format_margin(m)} / {n} / {mem}" for m, n, mem in
                           (row[k] for k in ("greedy", "receding", "footstep")))
        lines.append(f"| {row['cell']} | {row['form']} | {row['r']:.6f} | {cells} |")
    lines += ["", "With r from the printed (22)-(23) every adversary drives x_u out of the "
              "region (QPs infeasible, the fallback takes over). With r from the exact "
              "condition (A12) they hold x_u on the edge (margin 0 within the rounding) "
              "and never outside: the condition is "
              "sufficient for the QP as posed and, being reached, tight.", ""]
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    print(markdown())

"""The course at a glance (notebook 00): glossary of symbols, notebook map, objectives.

:data:`GLOSSARY` lists every symbol of the paper that the notebooks use, with its unit,
where it is defined, where it lives in the package, and its value for the ``paper`` and
``nao_dart`` presets, *computed* from the presets (so the table cannot drift from the
code). :data:`NOTEBOOKS` maps the paper's sections and equations to the notebooks, with
learning objectives, an estimated time, and what the main figure should look like.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ismpc_edu.core.params import GaitParams, preset


@dataclass(frozen=True)
class Symbol:
    """One entry of the glossary.

    Attributes
    ----------
    symbol : str
        As written in the notebooks (Unicode).
    meaning : str
    unit : str
        SI unit ("–" for a number).
    defined : str
        Where the paper defines it (equation or section).
    code : str
        Where it lives in ``ismpc_edu``.
    value : callable or None
        ``value(gait) -> str``: its value for a preset (None: a signal, no single value).
    """

    symbol: str
    meaning: str
    unit: str
    defined: str
    code: str
    value: Callable[[GaitParams], str] | None = None


def _v_max(g: GaitParams) -> float:
    from ismpc_edu.core.footsteps import FootstepPlan

    return float(FootstepPlan.generate(g).max_centre_speed().max())


def _mu(g: GaitParams) -> str:
    from ismpc_edu.core.feasibility import mu_max

    return f"{mu_max(g, _v_max(g)):.2e}"


def _gamma(g: GaitParams) -> str:
    from ismpc_edu.core.feasibility import gamma_max

    return f"{gamma_max(g, 0.08, 1):.2e} (Δmax = 0.08, Prop. 1)"


def _beta(g: GaitParams) -> str:
    from ismpc_edu.core.feasibility import beta_per_unit_slope

    return f"{beta_per_unit_slope(g, 'paper'):.4f} · r (linear R, as printed)"


def _r_min(g: GaitParams) -> str:
    from ismpc_edu.core.feasibility import restriction_slope_bounds

    b = restriction_slope_bounds(g, 0.08, 1, _v_max(g))
    return f"r_min = {b.r_min:.4f} (Eq. 22, Δmax = 0.08); r_max = {b.r_max:.4f} (Eq. 20)"


GLOSSARY: tuple[Symbol, ...] = (
    Symbol("x_c, x_z", "CoM and ZMP position (per axis: x forward, y left)", "m", "Eq. (1)",
           "SimulationResult.com / .zmp"),
    Symbol("z_c", "constant CoM height of the LIP", "m", "Eq. (1)", "GaitParams.com_height",
           lambda g: f"{g.com_height:g}"),
    Symbol("η", "LIP natural frequency, √(g / z_c)", "1/s", "Eq. (1)", "GaitParams.eta",
           lambda g: f"{g.eta:.4f}"),
    Symbol("x_u", "divergent component (capture point), x_c + ẋ_c / η", "m", "Eq. (2)",
           "lip.divergent_component, SimulationResult.x_u"),
    Symbol("x_s", "convergent component, x_c − ẋ_c / η", "m", "Eq. (3)",
           "lip.convergent_component"),
    Symbol("ẋ_z", "ZMP velocity: the QP's decision variables (piecewise constant)", "m/s",
           "Eq. (4)", "ISMPC.step(...).zmp_velocity"),
    Symbol("δ", "sampling interval of the prediction (and of the class (12))", "s",
           "Sect. II-B", "GaitParams.delta", lambda g: f"{g.delta:g}"),
    Symbol("T_c", "control horizon (C δ)", "s", "Sect. II-B", "GaitParams.control_horizon",
           lambda g: f"{g.control_horizon:g}"),
    Symbol("T_p", "preview horizon (P δ), with the anticipative tail", "s", "Sect. II-B",
           "GaitParams.preview_horizon", lambda g: f"{g.preview_horizon:g}"),
    Symbol("C", "number of control samples in T_c", "–", "Eq. (7)", "GaitParams.C",
           lambda g: f"{g.C}"),
    Symbol("P", "number of preview samples in T_p", "–", "Eq. (7)", "GaitParams.P",
           lambda g: f"{g.P}"),
    Symbol("d", "side of the square ZMP box around each footstep", "m", "Eq. (5)",
           "GaitParams.zmp_box", lambda g: f"{g.zmp_box:g}"),
    Symbol("w", "disturbance on the CoM acceleration (per unit mass: a push is m w)",
           "m/s²", "Eq. (9)", "Disturbance.value, SimulationResult.w",
           lambda g: "0.71 in Sim. 1 (push); g sin θ on a ramp (Sim. 2)"),
    Symbol("w_m", "mid-range of w over an interval: known, or estimated by the observer",
           "m/s²", "Eq. (11)", "SimulationResult.w_m, observer.DisturbanceObserver",
           lambda g: "= w for a known constant push; the observer's ŵ in DART"),
    Symbol("Δw, Δmax", "deviation of w from w_m, and its bound |Δw| ≤ Δmax", "m/s²",
           "Eqs. (11)-(12)", "RobustParams.delta_max",
           lambda g: "0.08 (Sim. 1), 0.28 (Sim. 2)"),
    Symbol("R(t)", "restriction of the ZMP box inside the control horizon, R(0) = 0, "
                   "R ≤ d/2", "m", "Eqs. (17)-(18)", "restriction.Restriction",
           lambda g: f"r t (Eq. 19), at most d/2 = {g.zmp_box / 2:g} m"),
    Symbol("r", "slope of the linear restriction R(t) = r t", "m/s", "Eqs. (19)-(23)",
           "RobustParams.r, restriction.LinearRestriction", _r_min),
    Symbol("μmax", "bound on the tail mismatch (anticipative tail vs actual plan)", "m",
           "proof of Prop. 1", "feasibility.mu_max", _mu),
    Symbol("γ", "effect of one interval of Δw on x_u; γmax its bound", "m",
           "proofs of Props. 1-2", "feasibility.gamma_max", _gamma),
    Symbol("β", "room the restriction frees in one interval δ", "m", "Eq. (24)",
           "Restriction.beta, feasibility.beta_per_unit_slope", _beta),
)


@dataclass(frozen=True)
class NotebookInfo:
    """One notebook of the course."""

    name: str
    title: str
    paper: str
    objectives: tuple[str, ...]
    minutes: int
    main_figure: str


NOTEBOOKS: tuple[NotebookInfo, ...] = (
    NotebookInfo("00_start_here", "Start here", "whole paper",
                 ("find your way: symbols, units, which notebook covers which equation",),
                 10, "no figure: the glossary table with the values of both presets"),
    NotebookInfo("01_lip_divergent_component", "The LIP and its divergent component",
                 "Sect. II-A, Eqs. (1)-(3)",
                 ("explain why the CoM runs away from a still ZMP",
                  "compute x_u and x_s, and the doubling time ln 2 / η"),
                 30, "the CoM leaving the ZMP exponentially; with the ZMP on x_u(0) the CoM "
                     "comes to rest on it"),
    NotebookInfo("02_nominal_ismpc", "Nominal IS-MPC", "Sect. II-B, Eqs. (4)-(8)",
                 ("write the QP: ZMP box (5), stability constraint (7), anticipative tail",
                  "read the feasibility region (8) and see when it empties",
                  "tell an infeasible QP from a fall (the fallback)"),
                 45, "(a) the predicted ZMP inside its box with the tail; (b)/(d) x_u inside "
                     "the green region; (c) footsteps and the CoM path in the ground plane"),
    NotebookInfo("03_disturbances_robust_stability", "Disturbances and robust stability",
                 "Sect. III-A/B, Eqs. (9)-(16), Fig. 1",
                 ("describe the class (11)-(12) with w_m and Δmax",
                  "derive the robust stability constraint (15)",
                  "predict the lean −w/η² against a constant push"),
                 40, "Fig. 1: w inside its band around w_m; the CoM leaning against the push"),
    NotebookInfo("04_zmp_restriction", "ZMP constraint restriction and Props. 1-2",
                 "Sect. III-C/D, Eqs. (17)-(23), Fig. 2",
                 ("build the restricted box (18) and check (17)/(20)",
                  "compute the robust region (21) and the bounds on r of Props. 1-2",
                  "use the sliders Δmax, r, w_m and read the bound status"),
                 50, "Fig. 2: the box shrinking along the horizon; r_min against Δmax with "
                     "the admissible band; the LIP loop and its 3D view"),
    NotebookInfo("05_propositions_put_to_the_test", "Props. 1-2 put to the test",
                 "Props. 1-2, Eqs. (22)-(24)",
                 ("test a theorem numerically with random and worst-case class members",
                  "see where the printed bound is not sufficient for the QP as posed"),
                 40, "infeasible QPs against r / r_min: zero above the (exact) bound, some "
                     "below it"),
    NotebookInfo("06_paper_check", "Paper check", "Sect. IV",
                 ("recompute every number of the paper and state where it differs",),
                 30, "a table of paper vs recomputed values, agreeing or not"),
    NotebookInfo("07_nao_dart_push", "The NAO in DART under a push", "Sim. 1, Fig. 3",
                 ("compare nominal and robust IS-MPC on a full-body robot",
                  "drive DART from the Δmax, r and push w sliders",
                  "push the robot live and watch the observer's estimate"),
                 45, "Fig. 3: the nominal CoM leaving its ZMP band and the robot falling; the "
                     "robust one leaning against the push (by how much: the notebook "
                     "prints it)"),
    NotebookInfo("08_nao_dart_ramps", "The NAO in DART on ramps", "Sim. 2, Fig. 4",
                 ("model a slope as a disturbance w = −g sin θ",
                  "compare the outcome with the paper's and say why it differs"),
                 30, "Fig. 4: CoM and ZMP along x on the ramps for both controllers"),
    NotebookInfo("09_exercises", "Build it yourself: three multi-step exercises",
                 "Eqs. (15), (17)-(22), Props. 1-2",
                 ("build the restricted ZMP constraint (17)-(20) step by step",
                  "choose r for a given Δmax and verify it against the adversary",
                  "assemble the robust stability constraint (15) and solve the QP with it"),
                 60, "no figure: a scoreboard of the ten steps, each check green with its "
                     "points (19 in all)"),
)


def glossary_rows(gaits: dict[str, GaitParams] | None = None) -> list[dict[str, Any]]:
    """The glossary as rows (``symbol, meaning, unit, defined, code`` and one value column
    per preset)."""
    gaits = gaits or {"paper": preset("paper"), "nao_dart": preset("nao_dart")}
    rows = []
    for s in GLOSSARY:
        row: dict[str, Any] = {"symbol": s.symbol, "meaning": s.meaning, "unit": s.unit,
                               "defined": s.defined, "code": s.code}
        for name, g in gaits.items():
            row[name] = s.value(g) if s.value is not None else "signal"
        rows.append(row)
    return rows


def _table(rows: list[dict[str, Any]], columns: list[str]) -> str:
    head = "".join(f"<th style='text-align:left;padding:4px 8px'>{html.escape(c)}</th>"
                   for c in columns)
    body = "".join(
        "<tr>" + "".join(f"<td style='padding:4px 8px;vertical-align:top'>"
                         f"{html.escape(str(r[c]))}</td>" for c in columns) + "</tr>"
        for r in rows)
    return (f"<table style='border-collapse:collapse;font-size:15px'><thead><tr>{head}"
            f"</tr></thead><tbody>{body}</tbody></table>")


def glossary_html(gaits: dict[str, GaitParams] | None = None) -> str:
    """The glossary as an HTML table."""
    rows = glossary_rows(gaits)
    return _table(rows, list(rows[0]))


def course_map_html() -> str:
    """The notebooks: paper sections, objectives, time and main figure, as an HTML table."""
    rows = [{"notebook": n.name, "paper": n.paper, "you will": "; ".join(n.objectives),
             "time": f"{n.minutes} min", "main figure": n.main_figure} for n in NOTEBOOKS]
    total = sum(n.minutes for n in NOTEBOOKS)
    return _table(rows, list(rows[0])) + (f"<p style='font-size:15px'>Total: about "
                                          f"{total // 60} h {total % 60} min.</p>")


def glossary_widget():
    """The glossary with a choice of presets to show values for (an ipywidget)."""
    import ipywidgets as widgets

    from ismpc_edu.core.params import PRESETS

    pick = widgets.SelectMultiple(options=sorted(PRESETS), value=("nao_dart", "paper"),
                                  description="values for", rows=2,
                                  style={"description_width": "90px"})
    table = widgets.HTML()

    def show(_change: Any = None) -> None:
        names = list(pick.value) or ["paper"]
        table.value = glossary_html({n: preset(n) for n in names})

    pick.observe(show, names="value")
    show()
    return widgets.VBox([pick, table])


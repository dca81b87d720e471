"""Props. 1-2 as a theorem about the QP as posed (docs/theorem_derivation.md).

MPC re-solved every delta, mid-range known to the controller, three adversaries inside
the class (11)-(12). With r from the exact condition (A12): no infeasible QP and no
margin below -(1e-9 m + the noise allowance (A14) measured in the run); with r from the
printed (22)/(23): at least one violation in every cell. The full grid is
``ismpc-edu theorem``.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import (
    beta_per_unit_slope,
    gamma_max,
    mu_max,
    restriction_slope_bounds,
)
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.studies.adversarial_study import (
    MARGIN_TOL,
    QUICK_CELLS,
    CellSpec,
    bisect_r_min,
    control_rate_study,
    margin_rounding,
    noise_allowance,
    run_adversary,
    sweep_verdict,
    theorem_cell,
    theorem_gait,
)
from ismpc_edu.studies.adversaries import ADVERSARIES, make_adversary

DURATION = 4.0  # s per run in CI: two and a half steps after the adversary starts


def _check_cell(cell: CellSpec, duration: float = DURATION):
    res = theorem_cell(cell, duration=duration)
    if not res.satisfiable:
        assert res.r_exact > res.r_max and not res.runs  # reported, not tested
        return res
    assert res.r_exact > res.r_paper  # the printed r is smaller everywhere on the grid
    if not res.initially_feasible:
        # the premise fails (the first QP, at t = 0 before any disturbance, is outside the
        # region: e.g. T_c = 0.2 s, T_p = 1 s, delta = 0.1 s, r_min = 0.97 r_max); the
        # propositions then only forbid feasible -> infeasible transitions
        for kind in ADVERSARIES:
            assert res.runs[f"exact/{kind}"]["breaks"] == 0, (cell, kind)
        return res
    for kind in ADVERSARIES:
        run = res.runs[f"exact/{kind}"]
        assert run["member"], (cell, kind)
        assert run["infeasible"] == 0 and run["breaks"] == 0, (cell, kind, run)
        assert run["violations"] == 0, (cell, kind, run)
        assert run["min_margin"] >= -(MARGIN_TOL + run["max_allowance"]), (cell, kind, run)
        assert res.runs[f"paper/{kind}"]["member"]
    # the adversaries are strong: they bring x_u onto the edge (the condition is tight)
    assert min(res.runs[f"exact/{k}"]["min_margin"] for k in ADVERSARIES) < 1e-6
    # and the printed r is broken by at least one of them
    assert any(res.runs[f"paper/{k}"]["violations"] > 0 for k in ADVERSARIES), cell
    return res


@pytest.mark.parametrize("cell", QUICK_CELLS, ids=lambda c: f"Tc{c.control_horizon}-"
                         f"Tp{c.preview_horizon}-d{c.delta}-D{c.delta_max}-P{c.proposition}")
def test_exact_bound_holds_and_printed_bound_breaks(cell):
    _check_cell(cell)


def test_a_cell_whose_first_qp_is_infeasible_is_reported_not_counted():
    """Found by the property test: here (C = 2, r_min close to d/(2 T_c)) the region at
    t = 0 is 0.1 mm narrower than the walk needs; after the first step x_u is inside and
    stays inside, as the propositions say."""
    cell = CellSpec(0.2, 1.0, 0.1, 0.15, 2)
    res = _check_cell(cell, duration=3.0)
    assert res.satisfiable and not res.initially_feasible
    run = res.runs["exact/greedy"]
    assert run["infeasible"] == 1 and run["breaks"] == 0
    v = sweep_verdict([res])
    assert v["not_initially_feasible"] == 1 and v["exact_runs_failing"] == 0


def test_quick_grid_verdict_counts_unsatisfiable_cells():
    res = [theorem_cell(c, duration=2.5, adversaries=("greedy",)) for c in QUICK_CELLS[-2:]]
    v = sweep_verdict(res)
    assert v["cells"] == 2
    assert v["unsatisfiable"] == sum(not c.satisfiable for c in res) == 1
    assert v["exact_runs_failing"] == 0


@settings(max_examples=15, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(delta=st.sampled_from([0.02, 0.05, 0.1]), tc_steps=st.integers(1, 20),
       tp=st.sampled_from([1.0, 1.5, 2.0, 2.5, 3.0]), delta_max=st.floats(0.005, 0.3),
       proposition=st.sampled_from([1, 2]))
def test_theorem_on_random_cells(delta, tc_steps, tp, delta_max, proposition):
    """Random cells of T_c in [0.1, 0.4] s (a multiple of delta), T_p in [1, 3] s."""
    tc = round(min(max(tc_steps * delta, 0.1), 0.4) / delta) * delta
    _check_cell(CellSpec(tc, tp, delta, delta_max, proposition), duration=3.0)


def test_condition_is_tight_and_the_previous_exact_form_was_not_sufficient():
    """r_min (1 - 1e-6) is broken, r_min (1 + 1e-6) is not; the form that used the printed
    mu^max (the package's "exact" form before (A9)) is broken at T_p = 1 s."""
    g = theorem_gait(0.2, 1.0, 0.05)
    plan = FootstepPlan.generate(g)
    b = restriction_slope_bounds(g, 0.05, 2, form="exact")

    def run(r):
        return run_adversary(g, r, make_adversary("greedy", plan, 0.05, 0.05, 2), 6.0,
                             plan=plan)

    assert run(b.r_min * (1 - 1e-6)).violations > 0
    above = run(b.r_min * (1 + 1e-6))
    assert above.violations == 0 and above.min_margin > 0
    v = float(plan.max_centre_speed().max())
    r_old = (gamma_max(g, 0.05, 2) + mu_max(g, v, "paper")) / beta_per_unit_slope(g, "exact")
    old = run(r_old)
    assert old.infeasible > 0 and old.min_margin < -5e-5  # 0.12 mm outside


def test_noise_is_measured_and_far_below_real_violations():
    g = theorem_gait(0.2, 2.0, 0.05)
    plan = FootstepPlan.generate(g)
    b = restriction_slope_bounds(g, 0.05, 1, form="exact")
    run = run_adversary(g, b.r_min, make_adversary("greedy", plan, 0.05, 0.05, 1), 5.0,
                        plan=plan)
    assert run.violations == 0
    assert abs(run.min_margin) < 1e-12  # x_u held on the edge
    assert run.max_allowance < 1e-12  # DAQP's residuals are at round-off, not at 1e-9
    assert margin_rounding(run) < 1e-14
    printed = restriction_slope_bounds(g, 0.05, 1, form="paper").r_min
    bad = run_adversary(g, printed, make_adversary("greedy", plan, 0.05, 0.05, 1), 5.0,
                        plan=plan)
    assert bad.min_margin < -1e-6  # a real violation: > 1e6 times the noise


def test_noise_allowance_carries_noise_but_not_violations():
    rho, growth, gain = 0.8, 1.3, 20.0
    margin = np.array([[0.0, 0.0], [-1e-16, -1e-3], [-1e-16, -1e-3], [0.0, 0.0]])
    eps = np.array([[1e-16, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    eq = np.zeros_like(eps)
    n = noise_allowance(margin, eps, eq, rho, growth, gain)
    assert n[0].tolist() == [0.0, 0.0]
    assert n[1, 0] == pytest.approx(rho * 1e-16)
    assert n[2, 0] == pytest.approx(growth * 1e-16 * rho)  # noise on the edge grows
    assert n[2, 1] == 0.0 and n[3, 1] == 0.0  # a violation excuses nothing


def test_bisection_against_the_adversary_finds_the_formula():
    g = theorem_gait(0.2, 1.0, 0.05)
    r_formula = restriction_slope_bounds(g, 0.05, 2, form="exact").r_min
    r_emp = bisect_r_min(g, 0.05, 2, duration=4.0, iterations=14)
    assert r_emp == pytest.approx(r_formula, rel=2e-4)
    assert r_emp > restriction_slope_bounds(g, 0.05, 2, form="paper").r_min * 1.2


def test_no_condition_at_a_control_period_shorter_than_delta():
    """At 100 Hz on the 0.05 s grid the recursion does not apply: r from (A12) does not
    prevent infeasible QPs (docs/theorem_derivation.md, last section)."""
    rows = control_rate_study(duration=4.0, seeds=(0,))
    by = {(r["delta_max"], r["proposition"], r["r"] > 0): r for r in rows}
    assert by[(0.0, 2, False)]["infeasible_ticks"][0] > 0  # even undisturbed, r = 0
    assert by[(0.05, 1, True)]["infeasible_ticks"][0] > 0
    assert by[(0.28, 2, True)]["infeasible_ticks"][0] > 0


def test_adversarial_run_needs_the_mpc_resolved_every_delta():
    g = theorem_gait(0.2, 2.0, 0.05).replace(control_dt=0.01)
    adv = make_adversary("greedy", FootstepPlan.generate(g), 0.05, 0.05, 1)
    with pytest.raises(ParameterError, match="control_dt must equal delta"):
        run_adversary(g, 0.1, adv)
    with pytest.raises(ParameterError, match="adversary.delta"):
        run_adversary(theorem_gait(0.2, 2.0, 0.1), 0.1, adv)
    assert math.isfinite(beta_per_unit_slope(g, "exact"))


def test_cli_theorem_quick(capsys, tmp_path):
    import json

    from ismpc_edu.cli.main import main

    out = tmp_path / "grid.json"
    assert main(["theorem", "--quick", "--duration", "2.5", "--lookahead", "1", "--json",
                 "--save", str(out)]) == 0
    verdict = json.loads(capsys.readouterr().out)
    assert verdict["cells"] == len(QUICK_CELLS) and verdict["unsatisfiable"] == 1
    assert verdict["exact_runs_failing"] == 0
    assert verdict["paper_cells_broken"] == verdict["paper_cells"] == len(QUICK_CELLS) - 1
    saved = json.loads(out.read_text())
    assert len(saved["cells"]) == len(QUICK_CELLS)
    assert main(["theorem", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "--duration" in err and "(0.5, 60]" in err


def test_sampled_beta_is_tight_for_an_exponential_restriction():
    """(A7) for a non-linear R: the saturation level of R = R_sat (1 - e^{-t/0.1}) that
    makes beta = gamma^max + mu^max^exact holds against the adversary, 1e-6 less does not."""
    from ismpc_edu.core.feasibility import restriction_margin
    from ismpc_edu.core.restriction import ExponentialRestriction

    g = theorem_gait(0.4, 1.0, 0.05)
    plan = FootstepPlan.generate(g)
    unit = restriction_margin(g, ExponentialRestriction(1.0, 0.1), 0.05, 2, form="exact")
    level = (unit.gamma_max + unit.mu_max) / unit.beta
    assert level < g.zmp_box / 2  # respects (17)

    def run(f):
        return run_adversary(g, ExponentialRestriction(level * f, 0.1),
                             make_adversary("greedy", plan, 0.05, 0.05, 2), 6.0, plan=plan)

    assert run(1 - 1e-6).violations > 0
    above = run(1 + 1e-6)
    assert above.violations == 0 and above.infeasible == 0 and above.min_margin > 0

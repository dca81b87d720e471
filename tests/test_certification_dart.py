"""Issue 9, item 3: why the QPs of the DART loop are infeasible, and the certified
configuration that has none (ismpc_edu.dart.infeasibility, ismpc_edu.dart.certification)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ismpc_edu.cli.main import main
from ismpc_edu.core.feasibility import gamma_max
from ismpc_edu.core.params import RobustParams, preset
from ismpc_edu.dart.certification import (
    MARGIN,
    certified_dart_options,
    certified_gait,
    certified_robust,
    certify,
    certify_measured,
    gamma_split,
    load_measured,
    satisfiability_map,
    select_certified_gait,
)
from ismpc_edu.dart.closed_loop import DartClosedLoop
from ismpc_edu.dart.infeasibility import diagnose, seen_disturbance
from ismpc_edu.dart.options import DartOptions
from ismpc_edu.sim.state_observer import StateObserverParams

pytestmark = pytest.mark.dart


def _earlier_certified_gait():
    """The preset before this design: T_c 0.25 s on the 0.05 s grid, solved at 100 Hz."""
    return preset("nao_dart").replace(control_horizon=0.25, preview_horizon=1.25)


@pytest.fixture(scope="module")
def earlier_push():
    g = _earlier_certified_gait()
    rp = RobustParams(delta_max=0.08, r=0.0951, proposition=1, bound_form="exact")
    # the loop as it was measured for the earlier preset: the LIP-only observer with the
    # earlier disturbance rate (robots/README.md, "Certified configuration")
    opts = DartOptions(observer_model="lip", observer=StateObserverParams(disturbance_rate=3.0),
                       feedback="blend")
    loop = DartClosedLoop("push", "robust", gait=g, robust=rp, duration=10.0, options=opts)
    return loop, loop.run()


def _margin(res, k, j, side):
    fed = res.extra["mpc_state"][k]
    xu = fed[0, j] + fed[1, j] / res.gait.eta
    return (res.region_upper[k, j] - xu) if side == "upper" else (xu - res.region_lower[k, j])


def _check_sums(res, rep, midrange=True):
    """Each event: deficit = -margin, the terms add up to the margin change, the w_m term
    is -+(w_m^k - w_m^{k-1}) / eta^2 (0 for nominal IS-MPC, which has no w_m)."""
    eta2 = res.gait.eta ** 2
    checked = 0
    for e in rep.events:
        k, j = int(round(e.t / res.gait.control_dt)), "xy".index(e.axis)
        now = _margin(res, k, j, e.side)
        assert e.deficit == pytest.approx(-now, abs=1e-12) and now < 0
        if k == 0:
            continue
        before = _margin(res, k - 1, j, e.side)
        assert sum(e.terms.values()) == pytest.approx(now - before, abs=1e-9)
        dw = (res.w_m[k, j] - res.w_m[k - 1, j]) if midrange else 0.0
        assert e.terms["midrange"] == pytest.approx((-dw if e.side == "upper" else dw) / eta2,
                                                    abs=1e-12)
        checked += 1
    assert checked >= 10


def test_diagnosis_splits_the_margin_change_exactly(earlier_push):
    """The four terms of each event add up to the change of x_u's margin between the
    ticks (recomputed here from the region IS-MPC recorded), and the w_m term is exactly
    -+(w_m^k - w_m^{k-1}) / eta^2."""
    loop, res = earlier_push
    rep = diagnose(res, loop.controller)
    assert rep.events and rep.onsets
    _check_sums(res, rep)
    # with w_m = w_hat every onset of this setting is a jump of w_m (cause (b))
    assert {e.cause for e in rep.onsets} == {"midrange"}
    assert rep.summary()["by_cause_letter"] == {"b": len(rep.onsets)}
    # nominal IS-MPC (no w_m in its QP) under the certified gait: same exact split
    g = preset("certified")
    nominal = DartClosedLoop("push", "nominal", gait=g, duration=4.0,
                             options=certified_dart_options())
    res_n = nominal.run()
    _check_sums(res_n, diagnose(res_n, nominal.controller), midrange=False)


def test_the_recursion_fails_at_100_hz_on_the_0_05_s_grid(earlier_push):
    """Cause (f): at control_dt < delta the model's own successor of a feasible QP can
    leave the region (measured: 3 ticks of 10 s, down to -0.29 mm), which Eq. (A6) rules
    out when the QP is re-solved every delta (next test)."""
    loop, res = earlier_push
    assert np.nanmin(seen_disturbance(res, loop.controller)["model"]) < -1e-4


def test_the_certified_loop_counts_its_mid_range_jumps():
    """Re-solved every delta, the certified loop's model successor of a feasible QP stays
    feasible in DART (Eq. (A6) with gamma = 0), and w_m moves by at most the rate limit
    the certificate counts (Eq. (12) with a known jump)."""
    g = preset("certified")
    loop = DartClosedLoop("push", "robust", gait=g, robust=certified_robust("push", g),
                          duration=3.5, options=certified_dart_options())
    res = loop.run()
    sd = seen_disturbance(res, loop.controller)
    assert np.nanmin(sd["model"]) >= -1e-12
    jump = certify_measured(g, 0.0, 0.0).jump
    assert np.nanmax(sd["jump"]) <= jump + 1e-12
    # the push (0.71 m/s^2 from 2.5 s) made the limit bind: w_m ramps, w_hat jumps
    assert np.nanmax(sd["jump"][res.t > 2.5]) == pytest.approx(jump)
    assert np.max(np.abs(np.diff(res.w_hat[:, 1]))) > 5 * jump


def test_certified_preset_walks_with_zero_infeasible_qps(capsys):
    """Done-when item: 0 infeasible QPs in DART, push and ramps (10 s, seed 0)."""
    for scenario in ("push", "ramps"):
        code = main(["simulate", "--plant", "dart", "--scenario", scenario, "--controller",
                     "robust", "--preset", "certified", "--json"])
        out = json.loads(capsys.readouterr().out)
        assert code == 0 and out["infeasible_steps"] == 0 and not out["fell"]
        assert out["steps_completed"] == 18 and out["infeasibility"]["events"] == 0
        assert out["r"] == pytest.approx(certified_gait()[1].r)


def test_the_certificate_holds_for_the_measured_band():
    g, cert = certified_gait()
    m = load_measured()
    assert cert.holds and cert.control_rate_ok and cert.first_qp_ok
    assert max(cert.r_min_push, cert.r_min_ramps) <= cert.r <= cert.r_max
    # Delta bounds what the loop injected: the margin rule over the committed runs
    assert cert.delta_ramps >= MARGIN * max(r["band_max"] for r in m["runs"]
                                            if r["scenario"] == "ramps")
    assert cert.delta_push >= MARGIN * max(r["band_max"] for r in m["runs"]
                                           if r["scenario"] == "push")
    assert all(r["infeasible_steps"] == 0 and r["r"] == pytest.approx(cert.r)
               for r in m["runs"])
    # the same band at 100 Hz on the 0.05 s grid: no certificate (the recursion is unproven)
    assert not certify_measured(_earlier_certified_gait(), m["band_push"],
                                m["band_ramps"]).holds
    # the split bound is Prop. 1's with jump = band and Prop. 2's with no jump
    assert gamma_split(g, 0.3, 0.3) == pytest.approx(gamma_max(g, 0.3, 1))
    assert gamma_split(g, 0.3, 0.0) == pytest.approx(gamma_max(g, 0.3, 2))


def test_the_map_bounds_the_band_any_nao_setting_tolerates():
    """Over T_c 0.1-1 s and delta 0.01-0.1 s (re-solved every delta), no setting tolerates
    a band above 0.62 m/s^2 on d = 0.05 m; the certified one is inside the map and is the
    one the selection rule gives; the paper's T_c = 1 s has no r for (22) or (23)."""
    rows = satisfiability_map(preset("nao_dart"), delta_max_values=(0.08, 0.28))
    assert max(r["band_tolerable"] for r in rows) < 0.62
    assert select_certified_gait() == preset("certified")
    paper = certify(preset("nao_dart"))
    assert not paper.push_ok and not paper.ramps_ok and not paper.control_rate_ok
    g, cert = certified_gait()
    mine = [r for r in rows if r["control_horizon"] == g.control_horizon
            and r["delta"] == g.delta]
    assert mine and mine[0]["band_tolerable"] >= cert.delta_ramps


def test_the_loop_options_of_the_certificate_are_validated():
    from ismpc_edu.core.exceptions import ParameterError
    from ismpc_edu.dart.options import DartOptions

    with pytest.raises(ParameterError, match="midrange_rate"):
        DartOptions(midrange_rate=-0.01)
    with pytest.raises(ParameterError, match="reference_w"):
        DartOptions(reference_w="w")
    opt = certified_dart_options("oracle")
    assert opt.midrange_source == "oracle" and opt.reference_w == "w_m"

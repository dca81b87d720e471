"""Restrictions (17)-(20) and the numbers of Props. 1-2 (Sect. IV), recomputed here
independently from the printed formulas."""

import math
import warnings

import numpy as np
import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import gamma_max, restriction_margin, restriction_slope_bounds
from ismpc_edu.core.params import preset
from ismpc_edu.core.restriction import (
    ExponentialRestriction,
    LinearRestriction,
    RestrictionWarning,
    SaturatedLinearRestriction,
)

ETA = math.sqrt(9.81 / 0.33)
DELTA, TC, TP, D = 0.05, 1.0, 2.0, 0.05


def eq22_lower(delta_max, mu=0.0):
    return (delta_max * math.exp(ETA * DELTA) / ETA**2 + mu) / (DELTA * (1 - math.exp(-ETA * TC)))


def eq23_lower(delta_max, mu=0.0):
    return (delta_max * (math.exp(ETA * DELTA) - 1) / ETA**2 + mu) / (
        DELTA * (1 - math.exp(-ETA * TC)))


def test_push_slope_matches_paper_r_0071():
    b = restriction_slope_bounds(preset("paper"), 0.08, proposition=1)
    assert b.r_min == pytest.approx(eq22_lower(0.08, b.mu_max), rel=1e-9)
    assert round(b.r_min, 3) == 0.071  # the paper's value
    assert b.r_max == pytest.approx(D / (2 * TC))  # Eq. (20)
    assert not b.satisfiable  # 0.071 > 0.025: the paper's r violates (20)


def test_ramps_slope_from_eq23_is_not_the_papers_0035():
    b = restriction_slope_bounds(preset("paper"), 0.28, proposition=2)
    assert b.r_min == pytest.approx(eq23_lower(0.28, b.mu_max), rel=1e-9)
    assert b.r_min == pytest.approx(0.0593, abs=1e-4)
    assert abs(b.r_min - 0.035) > 0.02


def test_tolerable_delta_max_solves_r_min_equal_r_max():
    g = preset("paper")
    for prop in (1, 2):
        b = restriction_slope_bounds(g, 0.08, prop)
        again = restriction_slope_bounds(g, b.delta_max_tolerable, prop)
        assert again.r_min == pytest.approx(again.r_max, rel=1e-9)


def test_mu_max_is_negligible_with_paper_preview():
    b = restriction_slope_bounds(preset("paper"), 0.08, 1)
    v = 0.10 / 0.2  # lateral ZMP speed in double support: feet 0.10 m apart, 0.2 s
    expect = math.exp(-ETA * TP) * (1 - math.exp(-ETA * DELTA)) / ETA * v
    assert b.mu_max == pytest.approx(expect, rel=1e-9)
    assert b.mu_max < 1e-6


def test_prop2_gamma_is_eq23_not_the_proofs_extra_factor():
    g = preset("paper")
    assert gamma_max(g, 1.0, 2) == pytest.approx((math.exp(ETA * DELTA) - 1) / ETA**2)


def test_linear_restriction_checks_eq17():
    with pytest.warns(RestrictionWarning, match="violating Eq. \\(17\\)"):
        LinearRestriction(0.071).check(D, TC)
    with pytest.raises(ParameterError, match="Eq. \\(17\\)"):
        LinearRestriction(0.071).check(D, TC, strict=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert LinearRestriction(0.025).check(D, TC) == pytest.approx(0.025)
    assert LinearRestriction(0.071).crossing_time(D, TC) == pytest.approx(0.025 / 0.071,
                                                                             abs=1e-3)


@pytest.mark.parametrize("peak", [0.0251, 0.03, 0.04, 0.0499])
def test_eq17_threshold_is_half_the_box(peak):
    """Peaks between d/2 and d violate (17) (a threshold of d instead of d/2 would pass
    them); just below d/2 does not."""
    with pytest.raises(ParameterError, match="Eq. \\(17\\)"):
        LinearRestriction(peak / TC).check(D, TC, strict=True)
    with pytest.raises(ParameterError, match="Eq. \\(17\\)"):
        SaturatedLinearRestriction(0.2, peak).check(D, TC, strict=True)
    below = D / 2 - (peak - D / 2)  # mirrored below d/2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert LinearRestriction(below / TC).check(D, TC, strict=True) == pytest.approx(below)


def test_beta_numeric_vs_closed_forms():
    lin = LinearRestriction(0.03)
    exact = lin.beta_exact(ETA, DELTA, TC)
    assert lin.beta(ETA, DELTA, TC) == pytest.approx(exact, rel=1e-5)
    # the paper's closed form integrates over [0, T_c] instead of [delta, T_c]
    assert lin.beta_paper(ETA, DELTA, TC) / exact - 1 == pytest.approx(
        (math.exp(-ETA * (TC - DELTA)) - math.exp(-ETA * TC)) / (1 - math.exp(-ETA * (TC - DELTA))),
        rel=1e-6)


def test_saturated_and_exponential_margins():
    g = preset("paper")
    sat = SaturatedLinearRestriction(0.15, D / 2)
    m = restriction_margin(g, sat, 0.08, 1)
    assert m.respects_17
    assert m.beta < LinearRestriction(0.15).beta(ETA, DELTA, TC)
    ex = ExponentialRestriction(D / 2, 0.2)
    me = restriction_margin(g, ex, 0.08, 1)
    assert me.respects_17 and 0 < me.delta_max_tolerable
    np.testing.assert_allclose(ex(np.array([0.0])), [0.0])


def test_exact_form_terms_for_the_sampled_qp():
    """docs/theorem_derivation.md: mu^max (A9) is the printed one times e^{eta delta};
    beta (A7) of R = r t is r beta_per_unit_slope("exact") (A8); (A12) puts them together."""
    from ismpc_edu.core.feasibility import beta_per_unit_slope, beta_sampled, mu_max

    g = preset("paper").replace(control_horizon=0.2, preview_horizon=1.0)
    assert mu_max(g, 0.5, "exact") == pytest.approx(math.exp(ETA * DELTA) * mu_max(g, 0.5))
    lin = LinearRestriction(0.03)
    a = math.exp(-ETA * DELTA)
    by_hand = 0.03 * (1 - a) / ETA * (1 - a ** (g.C - 1))
    assert beta_sampled(g, lin) == pytest.approx(by_hand, rel=1e-12)
    assert beta_per_unit_slope(g, "exact") * 0.03 == pytest.approx(by_hand, rel=1e-12)
    b = restriction_slope_bounds(g, 0.05, 2, 0.5, form="exact")
    assert b.r_min == pytest.approx((0.05 * (1 / a - 1) / ETA**2 + mu_max(g, 0.5, "exact"))
                                    / ((1 - a) / ETA * (1 - a ** (g.C - 1))), rel=1e-12)
    m = restriction_margin(g, LinearRestriction(b.r_min), 0.05, 2, v_max=0.5, form="exact")
    assert m.beta == pytest.approx(m.gamma_max + m.mu_max, rel=1e-9)
    # C = 1: nothing follows t_{k+1}, no restriction helps
    one = restriction_slope_bounds(g.replace(control_horizon=0.05), 0.05, 2, form="exact")
    assert one.r_min == math.inf and not one.satisfiable
    with pytest.raises(ParameterError, match="form"):
        mu_max(g, 0.5, "exakt")

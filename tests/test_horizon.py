"""Horizon data (qp.HorizonData) against an independent computation from the plan.

The controller unpacks the packed per-tick scalars by position (qp.HORIZON_SCALARS);
every named attribute is checked here, on the precomputed tick grid and off it."""

import numpy as np
import pytest

from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.params import preset
from ismpc_edu.core.qp import HORIZON_BLOCK, HORIZON_SCALARS, HorizonBuilder
from ismpc_edu.core.restriction import LinearRestriction, NoRestriction


def expected(g, plan, restriction, t):
    """Eq. (5)/(18) bounds and the derived terms, straight from the plan (no cache)."""
    C, P, delta, half = g.C, g.P, g.delta, g.zmp_box / 2
    c = plan.zmp_centre(t + delta * np.arange(P + 1))  # (P+1, 2)
    R = restriction(delta * np.arange(1, C + 1))[:, None]
    lower, upper = c[1:C + 1] - half + R, c[1:C + 1] + half - R
    e = np.exp(-np.arange(P) * g.eta * delta)
    zw = np.append(e[:C - 1] - e[1:C], e[C - 1]) / delta
    crossed = lower > upper
    mid = (lower + upper) / 2
    mlo, mhi = np.where(crossed, mid, lower), np.where(crossed, mid, upper)
    c_tick = plan.zmp_centre(t + g.control_dt)
    return {
        "lower": lower, "upper": upper,
        "tail": e[C:] @ (np.diff(c[C:], axis=0) / delta),
        "weighted_lower": zw @ lower, "weighted_upper": zw @ upper,
        "tick_lower": c_tick - half, "tick_upper": c_tick + half,
        "box_ok": (lower <= upper + 1e-12).all(axis=0), "crossed": crossed.any(axis=0),
        "midpoint_weighted_lower": zw @ mlo, "midpoint_weighted_upper": zw @ mhi,
        "midpoint_lower_by_axis": mlo.T, "midpoint_upper_by_axis": mhi.T,
        "lower_by_axis": lower.T, "upper_by_axis": upper.T,
        "nominal_lower": c[0] - half, "nominal_upper": c[0] + half,
        "first_lower": lower[0], "first_upper": upper[0],
    }


@pytest.mark.parametrize("restriction", [NoRestriction(), LinearRestriction(0.02),
                                         LinearRestriction(0.071)])
@pytest.mark.parametrize("t", [0.0, 0.73, 2.95, 2.953])  # the last is off the tick grid
def test_every_attribute_matches_the_plan(restriction, t):
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    hz = HorizonBuilder(g, plan, restriction).at(t)
    want = expected(g, plan, restriction, t)
    for name, value in want.items():
        got = hz.scalar(name) if name in HORIZON_SCALARS else getattr(hz, name)
        assert got.shape == np.shape(value), name
        np.testing.assert_allclose(got, value, atol=1e-12, err_msg=name)
    # the named per-axis view the readable controller reads
    for j in (0, 1):
        axis = hz.axis(j)
        for name in HORIZON_SCALARS:
            assert getattr(axis, name) == pytest.approx(float(np.asarray(want[name])[j]),
                                                        abs=1e-12), name
    # the packed row the fast controller unpacks by position, in the documented order
    rows = hz.axis_scalars()
    for i, name in enumerate(HORIZON_SCALARS):
        np.testing.assert_allclose([rows[0][i], rows[1][i]], np.asarray(want[name], float),
                                   atol=1e-12, err_msg=name)


def test_r_above_half_box_crosses_and_midpoint_is_inside():
    """r = 0.071 > d/(2 Tc): late samples cross (Eq. (17) violated) and the midpoint-
    shrunk box collapses there to the box centre."""
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    hz = HorizonBuilder(g, plan, LinearRestriction(0.071)).at(2.0)
    assert hz.crossed.all() and not hz.box_ok.any()
    lo, hi = hz.midpoint_lower_by_axis, hz.midpoint_upper_by_axis
    assert np.all(lo <= hi + 1e-15)
    assert np.any(np.isclose(lo, hi))


def test_lazily_computed_blocks_match_the_plan_at_their_edges():
    """The builder computes the tick grid in blocks of HORIZON_BLOCK ticks when first
    asked; ticks on both sides of block edges, asked for out of order on one builder,
    match the plan (an off-by-one in the block index or offset would shift a horizon)."""
    g = preset("paper")
    plan = FootstepPlan.generate(g)
    restriction = LinearRestriction(0.02)
    builder = HorizonBuilder(g, plan, restriction)
    last = builder._n_pre - 1
    ticks = [last, HORIZON_BLOCK, HORIZON_BLOCK - 1, 0, 2 * HORIZON_BLOCK + 1, last - 1]
    for k in ticks:
        t = k * g.control_dt
        hz = builder.at(t)
        want = expected(g, plan, restriction, t)
        for name in ("lower", "upper", "tail", "tick_lower", "midpoint_weighted_upper"):
            got = hz.scalar(name) if name in HORIZON_SCALARS else getattr(hz, name)
            np.testing.assert_allclose(got, want[name], atol=1e-12,
                                       err_msg=f"{name} at tick {k}")

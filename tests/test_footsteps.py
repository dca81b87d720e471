import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.params import preset
from ismpc_edu.sim.result import support_polygon


@pytest.fixture
def plan():
    return FootstepPlan.generate(preset("paper"))


def test_box_size_is_constant_d(plan):
    t = np.linspace(0, plan.duration + 1, 2001)
    lo, hi = plan.zmp_bounds(t)
    np.testing.assert_allclose(hi - lo, 0.05)


def test_timeline_matches_phase_durations(plan):
    g = plan.gait
    kinds = [p.kind for p in plan.phases]
    assert kinds[:4] == ["ds", "ss", "ds", "ss"]
    durs = {k: sorted({round(p.t_end - p.t_start, 9) for p in plan.phases[1:-1] if p.kind == k})
            for k in ("ss", "ds")}
    assert durs == {"ss": [g.single_support], "ds": [g.double_support]}
    assert plan.phases[0].t_end == pytest.approx(g.initial_double_support)


def test_single_support_box_centred_on_foot_and_moving_in_double_support(plan):
    ss = plan.phases[3]  # second single support
    foot = plan.supports[ss.support]
    c = plan.zmp_centre(np.linspace(ss.t_start, ss.t_end, 7))
    np.testing.assert_allclose(c, np.tile([foot.x, foot.y], (7, 1)), atol=1e-12)
    ds = plan.phases[2]
    a, b = plan.supports[ds.support], plan.supports[ds.target]
    mid = plan.zmp_centre(0.5 * (ds.t_start + ds.t_end))
    np.testing.assert_allclose(mid, [(a.x + b.x) / 2, (a.y + b.y) / 2], atol=1e-12)


def test_tail_velocity_integrates_to_centre_displacement(plan):
    g = plan.gait
    t_k = 2.33
    v = plan.zmp_velocity_tail(t_k, g.C, g.P, g.delta)
    assert v.shape == (g.P - g.C, 2)
    moved = v.sum(axis=0) * g.delta
    expect = plan.zmp_centre(t_k + g.preview_horizon) - plan.zmp_centre(t_k + g.control_horizon)
    np.testing.assert_allclose(moved, expect, atol=1e-12)


def test_from_list_and_validation():
    g = preset("paper")
    p = FootstepPlan.from_list([(0, 0.05, "L"), (0, -0.05, "R"), (0.05, 0.05, "L"),
                                (0.1, -0.05, "R")], g)
    assert [s.side for s in p.supports] == ["R", "L", "R"]
    with pytest.raises(ParameterError, match="alternate"):
        FootstepPlan.from_list([(0, 0.05, "L"), (0, -0.05, "R"), (0.05, 0.05, "L"),
                                (0.1, 0.05, "L")], g)


@settings(max_examples=25, deadline=None)
@given(t=st.floats(0, 15))
def test_zmp_centre_inside_real_support_polygon(t):
    """The ZMP box centre always lies in the real support polygon (sanity of the plan)."""
    from scipy.spatial import Delaunay

    plan = FootstepPlan.generate(preset("paper"))
    poly = support_polygon(plan, t)
    assert Delaunay(poly).find_simplex(plan.zmp_centre(t)) >= 0

"""Axis limits of the notebook 02 and 03 dashboards that no slider move changes.

A limit change makes the figure pane redraw its whole background and (canvas mode) send
it to the browser again as a PNG, several times the cost of moving the lines. The limits
of these panels are chosen from the sliders' extremes, so moving any slider to either end
of its range leaves ``FigurePane.full_renders`` where it was, and the data drawn stays
inside the limits (nothing of interest is cut off by the fixed frame).
"""

from __future__ import annotations

import numpy as np
import pytest

from ismpc_edu.core.footsteps import FootstepPlan


def _outside(ax) -> list[str]:
    """Labels of the data lines of ``ax`` with a finite point outside its limits."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    out = []
    for ln in ax.get_lines():
        if ln.get_transform() != ax.transData:  # axvline: y in axes coordinates
            continue
        x = np.asarray(ln.get_xdata(), dtype=float)
        y = np.asarray(ln.get_ydata(), dtype=float)
        ok = np.isfinite(x) & np.isfinite(y)
        if not ok.any():
            continue
        if (x[ok].min() < x0 or x[ok].max() > x1 or y[ok].min() < y0
                or y[ok].max() > y1):
            out.append(f"{ax.get_title()[:3]} {ln.get_label()}")
    return out


@pytest.fixture(scope="module")
def nominal():
    from ismpc_edu.widgets.nominal_dashboard import NominalDashboard

    return NominalDashboard(duration=6.0)


def test_nominal_forward_limits_cover_the_fastest_plan(nominal):
    """The x limits of panels (c) and (d) are the fastest plan's ZMP box within the run
    (shortest single and double support), not the default run's reach."""
    d = nominal
    lo, hi = d.forward_limits()
    assert d.axes[1, 0].get_xlim() == pytest.approx((lo, hi))
    assert d.axes[1, 1].get_ylim() == pytest.approx((lo, hi))
    fast = d.base.replace(single_support=d.single_support.min,
                          double_support=d.double_support.min)
    _, box_hi = FootstepPlan.generate(fast).zmp_bounds(np.linspace(0.0, d.duration, 601))
    assert box_hi[:, 0].max() + 0.05 <= hi < box_hi[:, 0].max() + 0.1
    # ... which is farther than the default timing gets: a frame from the default run
    # would have to change when the timing sliders move
    assert np.nanmax(d.last.result.com[:, 0]) < 0.6 * hi


@pytest.mark.parametrize("name", ["control_horizon", "preview_horizon", "single_support",
                                  "double_support", "t_k"])
def test_nominal_slider_ends_keep_the_background(nominal, name):
    d = nominal
    s = getattr(d, name)
    default = s.value
    full = d.pane.full_renders
    try:
        for v in (s.min, s.max):
            s.value = v
            assert d.pane.full_renders == full, f"{name} = {v} redrew the background"
            if d.error is None:  # T_p = 0.2 < T_c is rejected and draws nothing
                for ax in d.axes.ravel():
                    assert _outside(ax) == [], f"{name} = {v}"
    finally:
        s.value = default
    assert d.pane.full_renders == full


def test_nominal_fastest_timing_stays_in_the_frame(nominal):
    """Both timing sliders at their minimum: the most steps in the run, the farthest the
    CoM gets; the walk is still inside panels (c) and (d) and no limit changed."""
    d = nominal
    full = d.pane.full_renders
    reach = np.nanmax(d.last.result.com[:, 0])  # default timing
    try:
        with d.hold():
            d.single_support.value = d.single_support.min
            d.double_support.value = d.double_support.min
        assert d.error is None
        assert np.nanmax(d.last.result.com[:, 0]) > 1.5 * reach  # walked much farther
        assert _outside(d.axes[1, 0]) == [] and _outside(d.axes[1, 1]) == []
        assert d.pane.full_renders == full
    finally:
        with d.hold():
            d.single_support.value = d.base.single_support
            d.double_support.value = d.base.double_support


def test_disturbance_slider_ends_keep_the_background():
    """Delta^max, the seed and w_m at either end of their ranges: panel (a)'s limits (as
    wide as |w_m| + Delta^max can be) do not change and its member stays inside them."""
    from ismpc_edu.widgets.disturbance_dashboard import DisturbanceDashboard

    d = DisturbanceDashboard(duration=6.0)
    full = d.pane.full_renders
    for name in ("delta_max", "seed", "w_m"):
        s = getattr(d, name)
        default = s.value
        for v in (s.min, s.max):
            s.value = v
            assert d.pane.full_renders == full, f"{name} = {v} redrew the background"
            assert _outside(d.axes[0, 0]) == [], f"{name} = {v}"
        s.value = default
    # the widest members: Delta^max at its maximum, varying mid-range, every seed, random
    # and bang-bang; the mid-range walk is kept within the frame and stays in the class
    with d.hold():
        d.delta_max.value = d.delta_max.max
        d.varying.value = True
    for worst in (False, True):
        d.worst_case.value = worst
        for seed in range(d.seed.min, d.seed.max + 1):
            d.seed.value = seed
            assert d.last.membership.member, f"seed {seed}, worst case {worst}"
            assert np.abs(d.last.wm_class).max() <= d.midrange_bound + 1e-12
            assert _outside(d.axes[0, 0]) == [], f"seed {seed}, worst case {worst}"
    assert d.pane.full_renders == full

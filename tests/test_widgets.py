"""Dashboards: move the controls from Python and check what the callbacks computed.

The figures are plain Agg figures here (no ipympl front end); updates must move the
existing artists (no re-creation) and change the rendered pixels.
"""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from ismpc_edu.core.feasibility import restriction_slope_bounds  # noqa: E402
from ismpc_edu.core.params import preset  # noqa: E402


@pytest.fixture(scope="module")
def restriction():
    from ismpc_edu.widgets.restriction_dashboard import RestrictionDashboard

    return RestrictionDashboard(duration=4.0, meshcat_backend="memory")


def _reset(d, **values):
    with d.hold():
        d.kind.value = "linear"
        d.proposition.value = 1
        d.form.value = "paper"
        d.worst_case.value = True
        d.w_m.value = 0.0
        d.t_k.value = 3.0
        d.delta_max.value = 0.02
        d.r.value = 0.018
        for k, v in values.items():
            getattr(d, k).value = v


# ------------------------------------------------------------------ restriction (nb 04)
def test_raising_delta_max_raises_r_min(restriction):
    d = restriction
    _reset(d)
    lo = d.last.bounds.r_min
    d.delta_max.value = 0.1
    hi = d.last.bounds.r_min
    assert hi > lo
    assert hi == pytest.approx(restriction_slope_bounds(d.gait, 0.1, 1).r_min)
    # (22) is affine in Delta^max
    assert hi / lo == pytest.approx((0.1 + 0) / 0.02, rel=1e-3)


def test_proposition_2_bound_is_smaller(restriction):
    d = restriction
    _reset(d, delta_max=0.1)
    r1 = d.last.bounds.r_min
    d.proposition.value = 2
    r2 = d.last.bounds.r_min
    eta, delta = d.gait.eta, d.gait.delta
    assert r2 < r1
    assert r2 / r1 == pytest.approx((math.exp(eta * delta) - 1) / math.exp(eta * delta),
                                    rel=1e-3)


def test_raising_r_shrinks_the_box_and_the_region(restriction):
    d = restriction
    _reset(d, r=0.0)
    box0 = np.diff(d.last.restricted_tk, axis=1).ravel()
    width0 = np.diff(d.last.region_at_tk)[0]
    d.r.value = 0.02
    box1 = np.diff(d.last.restricted_tk, axis=1).ravel()
    width1 = np.diff(d.last.region_at_tk)[0]
    g = d.gait
    np.testing.assert_allclose(box0 - box1, 2 * 0.02 * g.delta * np.arange(1, g.C + 1),
                               atol=1e-12)
    assert width1 < width0 - 1e-4


def test_w_m_shifts_the_region_by_minus_w_m_over_eta2(restriction):
    d = restriction
    _reset(d, proposition=2, w_m=0.5)  # constant mid-range: w_m^k = 0.5 after the onset ramp
    s = d.last
    assert s.w_m_at_tk == pytest.approx(0.5)
    assert s.region_shift == pytest.approx(-0.5 / d.gait.eta**2)
    np.testing.assert_allclose(s.region_at_tk - s.region_at_tk_without_wm,
                               [-0.5 / d.gait.eta**2] * 2, atol=1e-9)


def test_lines_move_in_place_and_pixels_change(restriction):
    d = restriction
    _reset(d)
    artists = (d.c_com, d.c_xu, d.a_rhi, d.b_point)
    n_lines = [len(ax.lines) for ax in d.axes.ravel()]
    y0 = d.c_com.get_ydata().copy()
    rhi0 = d.a_rhi.get_ydata().copy()
    px0 = d.pane.pixels()
    full0 = d.pane.full_renders
    d.delta_max.value = 0.2  # the loop now fails (x_u leaves the region)
    assert (d.c_com, d.c_xu, d.a_rhi, d.b_point) == artists
    assert [len(ax.lines) for ax in d.axes.ravel()] == n_lines
    y1 = d.c_com.get_ydata()
    assert y1.shape != y0.shape or not np.allclose(y1, y0, equal_nan=True)
    assert d.last.infeasible_steps > 0
    d.r.value = 0.03
    assert not np.allclose(d.a_rhi.get_ydata(), rhi0)
    assert np.any(d.pane.pixels() != px0)
    assert d.pane.full_renders - full0 <= 2  # blitted, except when a limit changed


def test_beyond_tolerable_delta_max_the_guarantee_cannot_hold(restriction):
    d = restriction
    _reset(d, delta_max=0.08)
    d.set_r_min.click()
    s = d.last
    assert d.r.value == pytest.approx(s.bounds.r_min)
    assert s.bounds.r_min > s.bounds.r_max
    assert not s.margin.respects_17 and not s.guaranteed
    assert s.infeasible_steps == s.result.t.size  # the restricted box is empty: all QPs
    _reset(d, delta_max=0.02)
    d.set_r_min.click()
    assert d.last.guaranteed and d.last.infeasible_steps == 0


def test_exact_form_raises_r_min(restriction):
    d = restriction
    _reset(d)
    d.set_r_min.click()
    assert d.last.guaranteed
    paper = d.last.bounds.r_min
    d.form.value = "exact"
    assert d.last.bounds.r_min > paper * 1.1
    assert not d.last.guaranteed  # r was set for the printed form


def test_restriction_kinds(restriction):
    d = restriction
    _reset(d)
    for kind, name in (("saturated", "SaturatedLinearRestriction"),
                       ("exponential", "ExponentialRestriction"), ("none", "NoRestriction")):
        d.kind.value = kind
        assert d._ctrl.restriction.name == name
    box = np.diff(d.last.restricted_tk, axis=1).ravel()
    np.testing.assert_allclose(box, d.gait.zmp_box)  # no restriction: full box


def test_hold_makes_one_update(restriction):
    d = restriction
    _reset(d)
    n = d.n_updates
    with d.hold():
        d.delta_max.value = 0.03
        d.r.value = 0.02
        d.w_m.value = 0.1
    assert d.n_updates == n + 1


def test_meshcat_view_follows_t_k(restriction):
    d = restriction
    _reset(d, t_k=2.0)
    scene = d.scene3d
    assert scene.shown_time == pytest.approx(2.0)
    T = scene.scene.state.transform(scene.scene.overlay_path("com", "lip") + "/sphere")
    k = int(round(2.0 / d.gait.control_dt))
    np.testing.assert_allclose(T[:2, 3], d.last.result.com[k], atol=1e-9)
    d.t_k.value = 3.0
    T2 = scene.scene.state.transform(scene.scene.overlay_path("com", "lip") + "/sphere")
    assert not np.allclose(T[:2, 3], T2[:2, 3])


def test_every_slider_move_recomputes_and_is_timed(restriction):
    # speed is measured by `ismpc-edu bench` (bench_widget_update), not asserted here
    d = restriction
    _reset(d)
    r_min, timings = [], []
    for v in (0.01, 0.02, 0.03, 0.04, 0.05):
        d.delta_max.value = v
        r_min.append(d.last.bounds.r_min)
        timings.append(d.timing)
    assert np.all(np.diff(r_min) > 0)  # Eq. (22): r_min grows with Delta^max
    assert len({id(t) for t in timings}) == 5  # one timing record per update
    assert all(t.compute_ms > 0 and t.total_ms == t.compute_ms + t.draw_ms + t.redraw_ms
               for t in timings)


def test_bench_widget_update():
    from ismpc_edu.bench.widgets import bench_widget_update

    out = bench_widget_update(n=4, duration=3.0)
    for key in ("median_ms", "compute_ms", "draw_ms", "blit_ms", "png_ms", "frame_ms",
                "full_render_ms"):
        assert out[key] > 0
    assert out["median_ms"] >= out["compute_ms"]  # per update, total = compute + draw + blit
    assert out["n"] == 4


# ------------------------------------------------------------------ LIP (nb 01)
def test_lip_capture_point_stops_the_com():
    from ismpc_edu.widgets.lip_dashboard import LipDashboard

    d = LipDashboard()
    with d.hold():
        d.x_c0.value, d.xdot_c0.value, d.x_z.value = 0.0, 0.1, 0.0
    assert d.last.final_gap > 1.0  # runs away: e^{eta 1.5} * 18 mm
    assert d.last.x_u[-1] - 0.0 == pytest.approx(d.last.x_u0 * math.exp(d.last.eta * 1.5),
                                                 rel=1e-6)
    d.capture.click()
    assert d.zmp() == pytest.approx(d.last.x_u0)
    assert d.x_z.value == pytest.approx(0.018)  # the slider shows it on its 1 mm step
    assert d.last.final_gap < 1e-4
    # x_s converges to the ZMP whatever it is
    assert abs(d.last.x_s[-1] - d.zmp()) < 1e-3 * abs(d.last.x_s0 - d.zmp()) + 1e-9
    y = d.l_xc.get_ydata().copy()
    d.com_height.value = 0.8  # slower pendulum
    assert d.last.eta == pytest.approx(math.sqrt(9.81 / 0.8))
    assert not np.allclose(d.l_xc.get_ydata(), y)


# ------------------------------------------------------------------ nominal (nb 02)
def test_nominal_horizons():
    from ismpc_edu.widgets.nominal_dashboard import NominalDashboard

    d = NominalDashboard(duration=4.0)
    assert d.last.infeasible_steps == 0 and d.last.gait.C == 20
    assert len(d.a_pred.get_xdata()) == 21
    d.control_horizon.value = 0.5
    assert d.last.gait.C == 10 and len(d.a_pred.get_xdata()) == 11
    assert d.a_tc.get_xdata()[0] == pytest.approx(0.5)
    assert d.last.infeasible_steps > 0  # the box moves a whole step within the horizon
    d.control_horizon.value = 1.0
    d.preview_horizon.value = 0.5  # < T_c: rejected with the parameter's message
    assert d.error is not None and "preview_horizon" in d.error
    assert "preview_horizon" in d.status.value
    d.preview_horizon.value = 2.0
    assert d.error is None
    rhs = d.last.rhs
    d.t_k.value = 3.3
    assert d.last.rhs != rhs


# ------------------------------------------------------------------ disturbance (nb 03)
def test_disturbance_class_and_lean():
    from ismpc_edu.widgets.disturbance_dashboard import DisturbanceDashboard

    d = DisturbanceDashboard(duration=5.0)
    s = d.last
    assert s.membership.member
    assert s.lean_theory == pytest.approx(-0.71 / preset("paper").eta ** 2)
    assert not s.nominal.summary()["internally_stable"]
    assert s.robust.summary()["internally_stable"]
    assert abs(s.lean_robust - s.lean_theory) < 0.005  # leans against the push
    d.worst_case.value = True
    dev = np.abs(d.last.w_class - d.last.wm_class)
    np.testing.assert_allclose(dev, d.delta_max.value, atol=1e-12)  # bang-bang
    d.w_m.value = 0.3
    assert d.last.lean_theory == pytest.approx(-0.3 / preset("paper").eta ** 2)
    assert d.d_r.get_xdata()[0] == pytest.approx(0.3)


# ------------------------------------------------------------------ sweep (nb 05)
def test_sweep_dashboard_counts():
    from ismpc_edu.widgets.sweep_dashboard import SweepDashboard

    d = SweepDashboard(dm_factors=(0.5, 3.0), r_factors=(0.0, 1.0), seeds=1, duration=3.0)
    s = d.run()
    assert s.infeasible.shape == (2, 2, 2, 1)
    assert d.progress.value == d.progress.max == s.n_runs
    np.testing.assert_allclose(s.r[:, 1], s.r_min)
    # with 3x the tolerable Delta^max, r_min > r_max: the box is empty, all QPs infeasible
    assert s.r_min[1] > s.r_max
    assert np.all(s.infeasible[:, 1, 1, 0] == s.ticks[:, 1, 1, 0])
    assert len(d.scatters["worst"].get_offsets()) == 4
    # r factors 0 and 1: rows below and at the bound r_min, none above
    assert {row["position"] for row in s.table()} == {"below", "at"}
    assert "<td>below</td>" in d.table.value and "<td>at</td>" in d.table.value
    assert "<td>above</td>" not in d.table.value


# ------------------------------------------------------------------ paper check (nb 06)
def test_paper_check_explorer():
    from ismpc_edu.widgets.paper_check_dashboard import PaperCheckExplorer

    p = PaperCheckExplorer()
    assert p.last.r_max == pytest.approx(0.025)
    assert p.last.r_push == pytest.approx(0.071, abs=5e-4)
    # at the paper's values nothing differs from the notebook's table: not shown twice
    assert p.changed == [] and "as in the table above" in p.table.value
    assert "<details>" in p.table.value  # the whole table, collapsed
    p.control_horizon.value = 0.35
    assert p.last.r_max == pytest.approx(0.05 / 0.7)
    assert any("Eq. 20" in c.what for c in p.changed)
    assert len(p.changed) < len(p.last.checks)
    p.zmp_box.value = 0.15
    assert p.error is None and p.last.r_max == pytest.approx(0.15 / 0.7)


# ------------------------------------------------------------------ DART (nb 07-08)
@pytest.mark.dart
def test_dart_comparison_push():
    from ismpc_edu.widgets.dart_dashboard import DartComparison

    d = DartComparison("push", duration=4.0, fps=10)
    s = d.run()
    assert d.progress.value == d.progress.max == 200
    assert s.summaries["nominal"]["fell"] and not s.summaries["robust"]["fell"]
    assert s.page_bytes > 100_000 and "<iframe" in d.view3d.value
    assert d.lines["robust"]["com"].get_xdata().size == s.results["robust"].t.size


# ---------------------------------------------------------------- figures for a projector
def test_moving_t_k_reuses_the_closed_loop_and_blits(restriction):
    """t_k alone re-runs no simulation, and a small Delta^max move changes no axis limit:
    both are drawn by blitting, not by a full redraw of the figure."""
    d = restriction
    _reset(d)
    res, full = d.last.result, d.pane.full_renders
    d.t_k.value = 2.0
    assert d.last.result is res  # same closed loop object: not re-simulated
    d.delta_max.value = 0.015  # r_min(0.015) < r = 0.018: the guarantee still holds
    assert d.last.result is not res  # Delta^max re-runs the loop
    assert d.pane.full_renders == full  # ... and neither move needed a full redraw


def test_current_point_colour_matches_its_legend_entry(restriction):
    """The point is green when the guarantee holds and red when not; each colour has its
    legend entry, so the legend never shows a marker of another colour (and flipping the
    guarantee needs no full redraw)."""
    d = restriction
    entries = {t.get_text(): h.get_color() for t, h in
               zip(d.b_legend.get_texts(), d.b_legend.legend_handles, strict=True)}
    holds = entries["current (Δmax, r): guarantee holds"]
    fails = entries["current (Δmax, r): guarantee fails"]
    assert matplotlib.colors.same_color(holds, "#2ca02c")
    assert matplotlib.colors.same_color(fails, "#d62728")
    _reset(d)
    full = d.pane.full_renders
    for r in (0.018, 0.0, 0.018):  # r_min(0.02) = 0.0178
        d.r.value = r
        assert d.last.guaranteed is (r > 0)
        assert matplotlib.colors.same_color(d.b_point.get_color(),
                                            holds if d.last.guaranteed else fails)
    assert d.pane.full_renders == full


def test_infeasible_ticks_stay_off_the_legend_of_panel_c(restriction):
    d = restriction
    _reset(d, r=0.071, delta_max=0.08)  # the paper's r: the restricted box is empty
    assert d.last.infeasible_steps > 0
    ax = d.axes[1, 0]
    d.pane.render_agg()
    box = ax.get_legend().get_window_extent()
    pts = ax.transData.transform(np.column_stack(d.c_bad.get_data()))
    assert len(pts) > 0
    inside = ((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0 - 8)
              & (pts[:, 1] <= box.y1 + 8))
    assert not inside.any()
    # the legend's pixels are put back over the moving lines: the live figure is told
    # the legend's rectangle (the view redraws it from the background after the lines),
    # and the moving lines it gets do run through that rectangle (the t_k line does)
    d.delta_max.value = 0.085
    d.t_k.value = 2.0
    live, h = d.pane.live, d.fig.bbox.height
    want = [box.x0, h - box.y1, box.width, box.height]
    assert any(np.allclose(rect, want, atol=0.5) for rect in live.legends)
    x0, y0, w, hh = want
    crossing = []
    for xy in live.line_arrays():
        if len(xy) < 2:
            continue
        s = np.linspace(0.0, 1.0, 40)[:, None, None]  # points along every segment
        pts = (xy[:-1] + s * (xy[1:] - xy[:-1])).reshape(-1, 2)
        crossing.append(bool(((pts[:, 0] > x0) & (pts[:, 0] < x0 + w) & (pts[:, 1] > y0)
                              & (pts[:, 1] < y0 + hh)).any()))
    assert any(crossing)
    # ... and the background it is redrawn from holds the legend (ink, not blank)
    bg = d.pane._background
    patch = bg[int(y0) + 2:int(y0 + hh) - 2, int(x0) + 2:int(x0 + w) - 2, 0]
    assert (patch < 128).sum() > 200
    d.pane.legends = []
    d.pane.invalidate()
    d.t_k.value = 1.5  # without the legend pass, nothing is put back over the lines
    assert live.legends == []
    d.pane.legends = [ax.get_legend() for ax in d.fig.axes if ax.get_legend()]
    d.pane.invalidate()


def test_comparison_figure_styles_and_band_follow_the_dashboard():
    from ismpc_edu.sim.plots import plot_comparison
    from ismpc_edu.sim.simulate import run_scenario

    nominal = run_scenario("push", "nominal", duration=6.0)
    robust = run_scenario("push", "robust", duration=6.0)
    assert nominal.t[-1] < robust.t[-1] - 0.5  # the nominal run diverges and stops early
    fig = plot_comparison([nominal, robust], axis=1)
    ax = fig.axes[0]
    styles = {ln.get_label(): ln.get_linestyle() for ln in ax.get_lines()}
    assert styles[f"CoM {nominal.label}"] == "--" and styles[f"CoM {robust.label}"] == "-"
    band = ax.collections[0].get_paths()[0].vertices
    assert band[:, 0].max() == pytest.approx(robust.t[-1])  # the band reaches the end


def test_3d_view_is_framed_on_the_robot_labelled_and_light(restriction):
    """Notebook 04's MeshCat view: the camera aims at the CoM shown at t_k (it follows the
    robot), the background is light (contrast for the coloured overlays), grid and axes
    hidden, and the caption names the instant and every colour."""
    d = restriction
    _reset(d)
    scene = d.scene3d
    for tk in (1.5, 3.5):
        d.t_k.value = tk
        com = scene.shown_com
        assert scene.shown_time == pytest.approx(tk, abs=0.011)
        assert scene.scene.camera_target[:2] == pytest.approx(com[:2])
        assert f"= {scene.shown_time:.2f} s" in scene.caption.value
    props = scene.scene.state.properties
    assert props[("/Background", "top_color")]["value"] == [1.0, 1.0, 1.0]
    assert min(props[("/Background", "bottom_color")]["value"]) >= 0.75
    assert props[("/Grid", "visible")]["value"] is False
    for label in ("CoM", "ZMP", "ZMP bounds", "restricted box", "footsteps", "disturbance"):
        assert label in scene.caption.value


def test_lip_status_reads_metres_once_the_com_runs_away():
    from ismpc_edu.widgets.lip_dashboard import LipDashboard

    d = LipDashboard()  # default start: x_u(0) - x_z = +18 mm, runs away
    assert d.last.final_gap > 1.0
    assert f"{d.last.final_gap:.1f} m<" in d.status.value and "mm" in d.status.value
    assert f"{d.last.final_gap * 1e3:.1f} mm" not in d.status.value


def test_lip_capture_survives_the_slider_snapping_to_its_step():
    """x_z <- x_u(0) keeps the exact x_u(0) (0.0183 m) although the slider shows and
    echoes it rounded to its 1 mm step: the CoM comes to rest (a rounded ZMP would let it
    run away by hundreds of mm within the 1.5 s shown)."""
    from ismpc_edu.widgets.lip_dashboard import LipDashboard

    lip = LipDashboard()
    assert lip.last.final_gap > 0.1
    lip.capture.click()
    assert lip.last.final_gap < 1e-4
    lip.x_z.value = round(lip.x_z.value, 3)  # what the front end sends back
    assert lip.last.final_gap < 1e-4 and "exact" in lip.status.value
    lip.x_z.value = 0.05  # moved away: the slider's value again
    assert lip.zmp() == 0.05 and lip.last.final_gap > 0.01

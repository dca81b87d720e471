"""Figs. 3/4 from DART runs draw the mechanism with the run's own data (issue 18, item 6):
IS-MPC's ZMP and the measured ZMP, the box (5) and the QP's restricted bounds, w / w_hat /
w_m, the infeasible QPs on the time axis, and for Fig. 4 an equal-aspect terrain over
every ramp with the robot's touch-downs and CoM path."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

pytest.importorskip("dartpy")

from ismpc_edu.core.params import preset  # noqa: E402
from ismpc_edu.dart.scene import terrain_from_disturbance  # noqa: E402
from ismpc_edu.dart.simulate_dart import run_dart_scenario  # noqa: E402
from ismpc_edu.sim.scenarios import DART_DEFAULTS, make_scenario  # noqa: E402
from ismpc_edu.viz.paper_figures import (  # noqa: E402
    SOLE_HEEL_M,
    figure3,
    figure4,
    restricted_bounds,
)

DURATION = 3.0  # the push starts at 2.5 s; on the ramps both reach the first ramp


@pytest.fixture(scope="module")
def push_runs():
    return {c: run_dart_scenario("push", c, duration=DURATION) for c in ("nominal", "robust")}


@pytest.fixture(scope="module")
def ramp_runs():
    return {c: run_dart_scenario("ramps", c, duration=DURATION) for c in ("nominal", "robust")}


@pytest.fixture(scope="module")
def terrain():
    sc = make_scenario("ramps", preset("nao_dart"), seed=0, options=DART_DEFAULTS)
    return terrain_from_disturbance(sc.disturbance)


def _lines(ax, gid: str):
    return [ln for ln in ax.get_lines() if ln.get_gid() == gid]


def _one(ax, gid: str):
    got = _lines(ax, gid)
    assert len(got) == 1, f"{gid}: {len(got)} lines"
    return got[0]


def _check_time_panels(mid, bottom, res, j: int) -> None:
    t = res.t
    np.testing.assert_array_equal(_one(mid, "zmp_mpc").get_xdata(), t)
    np.testing.assert_array_equal(_one(mid, "zmp_mpc").get_ydata(), res.extra["zmp_ref"][:, j])
    np.testing.assert_array_equal(_one(mid, "zmp_measured").get_ydata(), res.zmp[:, j])
    np.testing.assert_array_equal(_one(mid, "com").get_ydata(), res.com[:, j])
    np.testing.assert_array_equal(_one(mid, "box_lower").get_ydata(), res.zmp_lower[:, j])
    np.testing.assert_array_equal(_one(mid, "box_upper").get_ydata(), res.zmp_upper[:, j])
    tr, lo, hi = restricted_bounds(res)
    np.testing.assert_allclose(_one(mid, "restricted_lower").get_xdata(),
                               t + res.gait.control_horizon)
    np.testing.assert_array_equal(_one(mid, "restricted_lower").get_ydata(), lo[:, j])
    np.testing.assert_array_equal(_one(mid, "restricted_upper").get_ydata(), hi[:, j])
    for name in ("w", "w_hat", "w_m"):
        np.testing.assert_array_equal(_one(bottom, name).get_ydata(), getattr(res, name)[:, j])
    infeasible = t[~res.feasible.all(axis=1)]
    assert infeasible.size == res.summary()["infeasible_steps"]
    for ax in (mid, bottom):
        np.testing.assert_array_equal(_one(ax, "infeasible").get_xdata(), infeasible)


def test_restricted_bounds_are_the_box_minus_r_at_the_end_of_the_horizon(push_runs):
    """The recorded QP bounds are Eq. (18) at t_k + T_c: the box (5) there, shrunk by
    R(T_c) = r T_c (robust, linear) or not at all (nominal)."""
    for ctrl, res in push_runs.items():
        g = res.gait
        tr, lo, hi = restricted_bounds(res)
        centre = res.plan.zmp_centre(tr)
        shrink = 0.0 if ctrl == "nominal" else res.extra["r"] * g.control_horizon
        np.testing.assert_allclose(lo, centre - g.zmp_box / 2 + shrink, atol=1e-12)
        np.testing.assert_allclose(hi, centre + g.zmp_box / 2 - shrink, atol=1e-12)
    # the paper's robust r is above d / (2 T_c): the restricted box is crossed (empty)
    _, lo, hi = restricted_bounds(push_runs["robust"])
    assert np.all(lo > hi)


def test_figure3_draws_the_runs_series(push_runs):
    nom, rob = push_runs["nominal"], push_runs["robust"]
    assert not np.array_equal(nom.extra["zmp_ref"], nom.zmp)  # two different ZMPs
    fig = figure3(nom, rob)
    try:
        axes = np.array(fig.axes).reshape(3, 2)
        for col, res in enumerate((nom, rob)):
            _check_time_panels(axes[1, col], axes[2, col], res, 1)
        # the robust QPs are posed on a crossed box: shaded, and every tick marked
        assert any(c.get_gid() == "restricted_crossed" for c in axes[1, 1].collections)
        assert not any(c.get_gid() == "restricted_crossed" for c in axes[1, 0].collections)
    finally:
        plt.close(fig)


def test_figure4_terrain_is_equal_aspect_over_every_ramp(ramp_runs, terrain):
    nom, rob = ramp_runs["nominal"], ramp_runs["robust"]
    fig = figure4(nom, rob, terrain=terrain)
    try:
        axes = np.array(fig.axes).reshape(3, 2)
        k = terrain.knots
        assert len(k) >= 3  # more than one ramp
        for col, res in enumerate((nom, rob)):
            top = axes[0, col]
            assert top.get_aspect() == 1.0
            x0, x1 = top.get_xlim()
            assert x0 <= k[0, 0] and x1 >= k[-1, 0], (x0, x1, k[[0, -1], 0])
            ground = _one(top, "terrain")
            np.testing.assert_allclose(ground.get_ydata(), terrain.height(ground.get_xdata()))
            path = _one(top, "com_path")
            np.testing.assert_array_equal(path.get_xdata(), res.extra["com_world"][:, 0])
            np.testing.assert_array_equal(path.get_ydata(), res.extra["com_world"][:, 2])
            feet = _lines(top, "footprint")
            tds = res.extra["touchdowns"]
            assert len(tds) > 0 and len(feet) == len(tds)
            for ln, td in zip(feet, tds, strict=True):
                assert ln.get_xdata()[0] == pytest.approx(td["position"][0] + SOLE_HEEL_M)
                assert ln.get_ydata()[0] == pytest.approx(td["position"][2])
            _check_time_panels(axes[1, col], axes[2, col], res, 0)
    finally:
        plt.close(fig)


def test_a_run_without_infeasible_qps_keeps_the_layout(ramp_runs, terrain):
    """An empty infeasible-QP rug (unclipped) must not take part in tight_layout: it once
    shrank every panel to a sliver."""
    import dataclasses

    nom = ramp_runs["nominal"]
    clean = dataclasses.replace(ramp_runs["robust"],
                                feasible=np.ones_like(ramp_runs["robust"].feasible))
    assert clean.summary()["infeasible_steps"] == 0
    fig = figure4(nom, clean, terrain=terrain)
    try:
        heights = [ax.get_position().height for ax in fig.axes]
        assert min(heights[2:]) > 0.15, heights  # the time panels keep their room
        assert min(heights[:2]) > 0.03, heights  # the equal-aspect terrain strips
    finally:
        plt.close(fig)

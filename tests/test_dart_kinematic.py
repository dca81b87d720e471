"""Kinematic whole-body control: CoM shift over one foot and back, swing foot landing."""

from __future__ import annotations

import numpy as np
import pytest

from ismpc_edu.dart.geometry import Pose, rot_z
from ismpc_edu.dart.plan import Footstep, WalkPlan
from ismpc_edu.dart.swing import SwingTrajectory
from ismpc_edu.dart.walker import DartWalker

pytestmark = pytest.mark.dart


def _smooth(u: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2), 30 * u**2 * (1 - u) ** 2


def _quasi_static_shift(t: float, t0: float, t1: float, y0: float, y1: float
                        ) -> tuple[float, float]:
    s, ds = _smooth((t - t0) / (t1 - t0))
    return y0 + (y1 - y0) * s, (y1 - y0) * ds / (t1 - t0)


def test_swing_trajectory_boundary_conditions():
    start = Pose(np.array([0.0, -0.05, 0.0]))
    end = Pose(np.array([0.10, -0.05, 0.01]), rot_z(0.2))
    tr = SwingTrajectory(start, end, 1.0, 1.3, height=0.02)
    a, b = tr.sample(1.0), tr.sample(1.3)
    np.testing.assert_allclose(a.position, start.position, atol=1e-12)
    np.testing.assert_allclose(b.position, end.position, atol=1e-12)
    np.testing.assert_allclose(b.rotation, end.rotation, atol=1e-12)
    for s in (a, b, tr.sample(0.5), tr.sample(2.0)):
        np.testing.assert_allclose(s.velocity, 0.0, atol=1e-12)
        np.testing.assert_allclose(s.angular_velocity, 0.0, atol=1e-12)
    mid = tr.sample(1.15)
    assert mid.position[2] == pytest.approx(0.005 + 0.02, abs=1e-12)  # apex above the chord
    # velocity is the derivative of position (central differences)
    h = 1e-6
    for t in (1.05, 1.15, 1.27):
        fd = (tr.sample(t + h).position - tr.sample(t - h).position) / (2 * h)
        np.testing.assert_allclose(tr.sample(t).velocity, fd, atol=1e-6)
        r_fd = (tr.sample(t + h).rotation - tr.sample(t - h).rotation) / (2 * h)
        w_hat = r_fd @ tr.sample(t).rotation.T
        np.testing.assert_allclose(tr.sample(t).angular_velocity,
                                   [w_hat[2, 1], w_hat[0, 2], w_hat[1, 0]], atol=1e-6)


def test_com_shift_over_one_foot_and_back():
    plan = WalkPlan(Footstep("L", (0.0, 0.05, 0.0)), Footstep("R", (0.0, -0.05, 0.0)), ())
    w = DartWalker(plan)
    c0 = w.com0.copy()
    errs, loads = [], []
    dt = w.control_dt
    for k in range(400):  # 4 s: over the left foot in 1 s, hold 1 s, back in 1 s
        t = (k + 1) * dt  # end-of-tick reference
        if t < 2.0:
            y, vy = _quasi_static_shift(t, 0.5, 1.5, c0[1], 0.045)
        else:
            y, vy = _quasi_static_shift(t, 2.5, 3.5, 0.045, c0[1])
        r = w.tick(np.array([c0[0], y]), np.array([0.0, vy]))
        errs.append(np.linalg.norm(r.com - np.array([c0[0], y, c0[2]])))
        if 1.6 < t < 2.4:
            loads.append(r.measurement.left_force / (w.total_mass * 9.81))
        assert not r.fell
    assert max(errs) < 0.2e-3  # measured 0.02 mm
    assert min(loads) > 0.75  # the left foot carries the robot while the CoM is over it
    assert abs(r.com[1] - c0[1]) < 0.5e-3
    assert r.contact == (True, True)


def test_single_step_lands_on_target():
    target = (0.04, -0.05, 0.0)
    plan = WalkPlan(Footstep("L", (0.0, 0.05, 0.0)), Footstep("R", (0.0, -0.05, 0.0)),
                    (Footstep("R", target),), t_start=1.6, t_ss=0.6, t_ds=0.2,
                    swing_height=0.02)
    w = DartWalker(plan)
    c0 = w.com0.copy()
    dt = w.control_dt
    apex = 0.0
    rsole = w.skel.getBodyNode("r_sole")
    for k in range(320):
        t = (k + 1) * dt
        if t < 2.5:
            y, vy = _quasi_static_shift(t, 0.3, 1.5, c0[1], 0.048)
            x, vx = c0[0], 0.0
        else:
            y, vy = _quasi_static_shift(t, 2.4, 3.2, 0.048, 0.0)
            x, vx = _quasi_static_shift(t, 2.4, 3.2, c0[0], 0.02)
        r = w.tick(np.array([x, y]), np.array([vx, vy]))
        assert not r.fell
        apex = max(apex, rsole.getWorldTransform().translation()[2])
        if 1.7 < t < 2.1:
            assert r.contact == (True, False)  # single support on the left foot
    p = rsole.getWorldTransform().translation()
    np.testing.assert_allclose(p, target, atol=0.5e-3)  # measured 0.01 mm
    np.testing.assert_allclose(rsole.getWorldTransform().rotation(), np.eye(3), atol=5e-3)
    assert apex == pytest.approx(0.02, abs=2e-3)
    assert r.contact == (True, True)

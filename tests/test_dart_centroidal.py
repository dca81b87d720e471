"""The whole-body correction of the observer (ismpc_edu.dart.centroidal) on the DART NAO."""

from __future__ import annotations

import numpy as np
import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.dart.blind_walker import BlindOptions
from ismpc_edu.dart.centroidal import MomentumSensor, lip_residual
from ismpc_edu.dart.closed_loop import DartClosedLoop
from ismpc_edu.dart.model import load_nao
from ismpc_edu.dart.options import DartOptions
from ismpc_edu.dart.sensing import SensorNoise

pytestmark = pytest.mark.dart


def _sum_over_bodies(skel) -> np.ndarray:
    """L about the CoM summed body by body: R I R^T omega + m (c_i - c) x (v_i - v)."""
    c, v = np.asarray(skel.getCOM()), np.asarray(skel.getCOMLinearVelocity())
    total = np.zeros(3)
    for i in range(skel.getNumBodyNodes()):
        b = skel.getBodyNode(i)
        r = np.asarray(b.getWorldTransform().rotation())
        inertia = np.asarray(b.getInertia().getMoment())
        total += r @ inertia @ r.T @ np.asarray(b.getAngularVelocity())
        total += b.getMass() * np.cross(np.asarray(b.getCOM()) - c,
                                        np.asarray(b.getCOMLinearVelocity()) - v)
    return total


def test_momentum_sensor_is_the_sum_over_the_bodies():
    skel = load_nao()
    rng = np.random.default_rng(3)
    sensor = MomentumSensor(skel)
    for _ in range(3):
        q = skel.getPositions()
        q[:6] += 0.2 * rng.standard_normal(6)
        skel.setPositions(q)
        skel.setVelocities(rng.standard_normal(skel.getNumDofs()))
        expected = _sum_over_bodies(skel)
        assert np.linalg.norm(expected) > 0.01
        np.testing.assert_allclose(sensor.angular_momentum(), expected, atol=1e-10)


def test_lip_residual_closes_newton_euler_on_the_walking_robot():
    """Over each tick of a walk onto the first ramp (clean sensors), the measured CoM
    acceleration is eta^2 (x_c - x_z) + lip_residual + the true w (Eq. (9) with the
    whole-body terms), to within 0.01 m/s^2 RMS per axis."""
    loop = DartClosedLoop("ramps", "robust", duration=2.6, seed=0,
                          options=DartOptions(sensor_noise=SensorNoise.clean()))
    skel, walker, eta = loop.walker.skel, loop.walker, loop.gait.eta
    sensor = MomentumSensor(skel)
    prev = (np.array(skel.getCOM()), np.array(skel.getCOMLinearVelocity()),
            sensor.angular_momentum())
    lip_only, whole_body, slope = [], [], []
    while not loop.done:
        tick = loop.step()
        com, vel, ang = (np.array(skel.getCOM()), np.array(skel.getCOMLinearVelocity()),
                         sensor.angular_momentum())
        f, rot = walker.frame, walker.frame.rotation
        pts, frc = walker.sensor.last_points
        normal = float(rot[:, 2] @ frc.sum(axis=0)) / walker.substeps
        c = 0.5 * (f.to_plan(prev[0]) + f.to_plan(com))
        zmp = loop._zmp  # the mean contact wrench's ZMP over this tick, support frame
        acc = (rot.T @ (vel - prev[1]))[:2] / loop.dt
        res = lip_residual(c, zmp, normal, rot.T @ (ang - prev[2]) / loop.dt,
                           loop.mass, eta)
        w = np.array([-9.81 * np.sin(f.pitch), 0.0])
        lip_only.append(acc - eta**2 * (c[:2] - zmp[:2]) - w)
        whole_body.append(acc - eta**2 * (c[:2] - zmp[:2]) - res - w)
        slope.append(tick.w[0])
        prev = (com, vel, ang)
    lip_only, whole_body = np.array(lip_only[5:]), np.array(whole_body[5:])
    assert min(slope) < -0.05  # the run reached a slope
    rms_lip = np.sqrt(np.mean(lip_only**2, axis=0))
    rms_wb = np.sqrt(np.mean(whole_body**2, axis=0))
    assert np.all(rms_lip > 0.1)  # the swing leg: tenths of m/s^2 the LIP leaves out
    assert np.all(rms_wb < 0.01)  # measured 0.002-0.003 m/s^2 (LIP alone: 0.16-0.44)


def test_whole_body_observer_and_ridge_options_are_validated():
    with pytest.raises(ParameterError, match="ridge_side"):
        BlindOptions(ridge_side="shorter")
    with pytest.raises(ParameterError, match="observer_model"):
        DartOptions(observer_model="centroidal")
    with pytest.raises(ParameterError, match="normal_force"):
        SensorNoise(normal_force=-1.0)
    with pytest.raises(ParameterError, match="angular_momentum"):
        SensorNoise(angular_momentum=2.0)

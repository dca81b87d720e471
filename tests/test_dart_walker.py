"""Full-body walking without IS-MPC: a hand-made LIP CoM reference and a footstep plan."""

from __future__ import annotations

import numpy as np
import pytest

from ismpc_edu.dart.plan import Footstep, WalkPlan
from ismpc_edu.dart.walker import DartWalker, lip_com_reference
from ismpc_edu.dart.world import RampTerrain

pytestmark = pytest.mark.dart


def _walk(plan: WalkPlan, walker: DartWalker):
    t, com, vel = lip_com_reference(plan, walker.height, com0=walker.com0)
    zref = plan.zmp_reference(t)
    errs, zerr, out = [], [], None
    for k in range(len(t) - 1):
        out = walker.tick(com[k + 1], vel[k + 1])  # end-of-tick reference
        errs.append(np.linalg.norm(out.com[:2] - com[k + 1]))
        if out.zmp is not None:
            zerr.append(out.zmp[:2] - 0.5 * (zref[k] + zref[k + 1]))
        if out.fell:
            break
    return out, np.array(errs), np.array(zerr)


def test_six_steps_on_flat_ground():
    plan = WalkPlan.straight(6, 0.05)
    w = DartWalker(plan)
    out, errs, zerr = _walk(plan, w)
    assert not out.fell
    assert plan.steps_completed(w.time) == 6
    assert errs.max() < 1e-3  # CoM tracks the reference (measured < 0.1 mm)
    # the measured ZMP follows the LIP ZMP reference: the lateral error stays well inside
    # the half-width of the sole (39 mm); the sagittal one is the swing leg's inertia
    assert np.sqrt(np.mean(zerr[:, 1] ** 2)) < 0.010
    assert np.sqrt(np.mean(zerr[:, 0] ** 2)) < 0.020
    for name, fs in zip(("l_sole", "r_sole"), plan.feet_before(len(plan.steps)), strict=True):
        p = w.skel.getBodyNode(name).getWorldTransform().translation()
        np.testing.assert_allclose(p, fs.position, atol=1e-3)
    assert out.contact == (True, True)


def test_ramp_terrain_profile():
    ramps = RampTerrain(slopes_deg=(1.6, -1.6, 3.0), lengths=(0.4, 0.4, 0.2), x_start=0.25)
    k = ramps.knots
    np.testing.assert_allclose(k[:, 0], [0.25, 0.65, 1.05, 1.25])
    rise = 0.4 * np.tan(np.radians(1.6))
    np.testing.assert_allclose(k[:, 1], [0, rise, 0, 0.2 * np.tan(np.radians(3.0))], atol=1e-12)
    assert ramps.height(0.45) == pytest.approx(rise / 2)
    assert ramps.height(-1.0) == 0.0 and ramps.height(5.0) == pytest.approx(k[-1, 1])
    assert ramps.slope(0.3) == pytest.approx(np.radians(1.6))
    assert ramps.slope(0.8) == pytest.approx(np.radians(-1.6))
    assert ramps.slope(0.1) == 0.0


def test_standing_on_a_ramp_surface_is_at_the_profile_height():
    """The DART boxes' top faces follow the profile: a robot put on the slope rests at z(x)."""
    ramps = RampTerrain(slopes_deg=(1.6,), lengths=(1.0,), x_start=-0.5)
    x0 = 0.0
    z = float(ramps.height(x0))
    pitch = -float(ramps.slope(x0))  # sole pitched to lie on the uphill slope
    plan = WalkPlan(Footstep("L", (x0, 0.05, z), pitch=pitch),
                    Footstep("R", (x0, -0.05, z), pitch=pitch), ())
    w = DartWalker(plan, terrain=ramps)
    for _ in range(100):
        out = w.tick(w.com0[:2], np.zeros(2), com_z=float(w.com0[2]))
    assert not out.fell and out.contact == (True, True)
    p = w.skel.getBodyNode("l_sole").getWorldTransform().translation()
    assert p[2] == pytest.approx(z, abs=2e-4)
    assert out.measurement.total_force[2] == pytest.approx(w.total_mass * 9.81, rel=0.02)


def test_sole_placement_on_kinks():
    ramps = RampTerrain(slopes_deg=(2.0, -2.0), lengths=(0.5, 0.5), x_start=0.0)
    z, a = ramps.sole_placement(0.2)  # on one ramp: its height and slope
    assert z == pytest.approx(float(ramps.height(0.2))) and a == pytest.approx(np.radians(2.0))
    # on the ridge at x = 0.5 the sole (x in [0.45, 0.59]) lies flush on the longer part
    z, a = ramps.sole_placement(0.5)
    assert a == pytest.approx(np.radians(-2.0)) and z == pytest.approx(float(ramps.height(0.5)))
    valley = RampTerrain(slopes_deg=(-2.0, 2.0), lengths=(0.5, 0.5), x_start=0.0)
    z, a = valley.sole_placement(0.5)  # rests on heel and toe: the chord
    zh, zt = float(valley.height(0.45)), float(valley.height(0.59))
    assert np.tan(a) == pytest.approx((zt - zh) / 0.14)
    assert z == pytest.approx(zh + np.tan(a) * 0.05)

"""The NAO model in DART: mass, DoF, geometry, sole frames, standing still on flat ground."""

from __future__ import annotations

import numpy as np
import pytest

dart = pytest.importorskip("dartpy")

from ismpc_edu.dart import NAO_URDF, load_nao  # noqa: E402
from ismpc_edu.dart.measure import ContactSensor, FallDetector  # noqa: E402
from ismpc_edu.dart.model import (  # noqa: E402
    StandingPosture,
    set_leg_actuators,
    set_standing_posture,
)
from ismpc_edu.dart.nao_description import SOLE_SIZE, nao_urdf  # noqa: E402
from ismpc_edu.dart.world import make_world  # noqa: E402

pytestmark = pytest.mark.dart


def _origin(skel, name: str) -> np.ndarray:
    return np.array(skel.getBodyNode(name).getWorldTransform().translation())


def test_committed_urdf_matches_generator():
    assert NAO_URDF.is_file()
    assert NAO_URDF.read_text() == nao_urdf()


def test_total_mass_and_dofs():
    skel = load_nao()
    assert skel.getMass() == pytest.approx(5.1954, abs=1e-3)
    assert skel.getNumDofs() == 18
    assert skel.getRootJoint().getType() == "FreeJoint"
    # every link has its own inertial: nothing got DART's 1 kg default
    masses = [skel.getBodyNode(i).getMass() for i in range(skel.getNumBodyNodes())]
    assert max(masses) == pytest.approx(1.04956)  # the torso


def test_generated_text_loads_like_the_file(tmp_path):
    path = tmp_path / "nao.urdf"
    path.write_text(nao_urdf())
    a, b = load_nao(), load_nao(path)
    assert a.getNumBodyNodes() == b.getNumBodyNodes()
    assert a.getMass() == pytest.approx(b.getMass(), abs=1e-12)


@pytest.mark.parametrize("bent", [False, True])
def test_leg_segment_lengths(bent):
    skel = load_nao()
    if bent:
        set_standing_posture(skel, StandingPosture(com_height=0.25))
    for side, sole in (("L", "l_sole"), ("R", "r_sole")):
        hip = _origin(skel, f"{side}Thigh")
        knee = _origin(skel, f"{side}Tibia")
        ankle = _origin(skel, f"{side}AnklePitch")
        foot = _origin(skel, sole)
        assert np.linalg.norm(knee - hip) == pytest.approx(0.100, abs=1e-9)
        assert np.linalg.norm(ankle - knee) == pytest.approx(0.1029, abs=1e-9)
        assert np.linalg.norm(foot - ankle) == pytest.approx(0.04511, abs=1e-9)
        y_hip = 0.05 if side == "L" else -0.05
        assert hip[1] == pytest.approx(y_hip, abs=1e-6)


def test_straight_leg_com_height():
    skel = load_nao()
    h = skel.getCOM()[2] - _origin(skel, "l_sole")[2]
    assert h == pytest.approx(0.278, abs=2e-3)  # arms down; 0.298 m with the arms forward


def test_sole_frames_and_contact_box():
    skel = load_nao()
    set_standing_posture(skel, StandingPosture(com_height=0.26))
    for sole in ("l_sole", "r_sole"):
        bn = skel.getBodyNode(sole)
        tf = bn.getWorldTransform()
        np.testing.assert_allclose(tf.rotation(), np.eye(3), atol=1e-6)
        assert tf.translation()[2] == pytest.approx(0.0, abs=1e-6)
        boxes = [bn.getShapeNode(i) for i in range(bn.getNumShapeNodes())
                 if bn.getShapeNode(i).hasCollisionAspect()]
        assert len(boxes) == 1
        size = boxes[0].getShape().getSize()
        np.testing.assert_allclose(size, SOLE_SIZE)
        off = boxes[0].getRelativeTransform().translation()
        np.testing.assert_allclose(off, [0.02, 0.0, SOLE_SIZE[2] / 2], atol=1e-12)


def test_standing_posture_reaches_height_and_rejects_unreachable():
    skel = load_nao()
    err = set_standing_posture(skel, StandingPosture(com_height=0.255, com_x=0.01))
    assert err < 1e-6
    np.testing.assert_allclose(skel.getCOM(), [0.01, 0.0, 0.255], atol=1e-5)
    assert set_standing_posture(skel, StandingPosture(com_height=0.30)) > 1e-3


def test_stands_still_on_flat_ground_for_3s():
    world = make_world()
    skel = load_nao()
    set_standing_posture(skel, StandingPosture(com_height=0.26))
    set_leg_actuators(skel)
    world.addSkeleton(skel)
    sensor, fall = ContactSensor(skel), FallDetector(skel)
    c0 = np.array(skel.getCOM())
    zmps, forces = [], []
    sub = int(round(0.01 / world.getTimeStep()))
    for _tick in range(300):  # 3 s, measured at 100 Hz
        for _ in range(sub):
            skel.setCommands(np.zeros(skel.getNumDofs()))
            world.step(False)
            sensor.accumulate(world)
        m = sensor.average(z0=0.0)
        assert m.zmp is not None
        zmps.append(m.zmp[:2])
        forces.append(m.total_force[2])
    zmps = np.array(zmps)
    # support polygon of the two soles: x in [-0.05, 0.09], |y| <= 0.089
    assert np.all((zmps[:, 0] > -0.05) & (zmps[:, 0] < 0.09))
    assert np.all(np.abs(zmps[:, 1]) < 0.089)
    assert np.max(np.abs(zmps[:, 1])) < 0.005  # symmetric stance: ZMP between the feet
    assert abs(skel.getCOM()[2] - c0[2]) < 0.005
    assert np.linalg.norm(skel.getCOM() - c0) < 0.005
    assert np.mean(forces) == pytest.approx(skel.getMass() * 9.81, rel=1e-3)
    assert fall.check(world.getTime()) is None

"""The NAO model in DART: mass, DoF, geometry, sole frames, standing still on flat ground."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from ismpc_edu.dart import NAO_URDF, load_nao
from ismpc_edu.dart.measure import ContactSensor, FallDetector
from ismpc_edu.dart.model import (
    StandingPosture,
    set_leg_actuators,
    set_standing_posture,
)
from ismpc_edu.dart.nao_description import SOLE_SIZE, nao_urdf
from ismpc_edu.dart.world import make_world

pytestmark = pytest.mark.dart


def _origin(skel, name: str) -> np.ndarray:
    return np.array(skel.getBodyNode(name).getWorldTransform().translation())


def test_committed_urdf_matches_generator():
    assert NAO_URDF.is_file()
    assert NAO_URDF.read_text() == nao_urdf()


def _urdf_links() -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """From the URDF text, without DART: per link, mass, CoM offset and inertia matrix
    (links without ``<inertial>`` are left out)."""
    out = {}
    for link in ET.fromstring(NAO_URDF.read_text()).iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        i = inertial.find("inertia").attrib
        inertia = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]],
                            [i["ixz"], i["iyz"], i["izz"]]], dtype=float)
        xyz = np.array(inertial.find("origin").attrib["xyz"].split(), dtype=float)
        out[link.get("name")] = (float(inertial.find("mass").get("value")), xyz, inertia)
    return out


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _urdf_fk_zero() -> dict[str, np.ndarray]:
    """Link frames (4x4, torso = identity) with every joint at zero, from the URDF text."""
    joints = {}
    for j in ET.fromstring(NAO_URDF.read_text()).iter("joint"):
        o = j.find("origin").attrib
        T = np.eye(4)
        T[:3, :3] = _rpy(*np.array(o.get("rpy", "0 0 0").split(), dtype=float))
        T[:3, 3] = np.array(o.get("xyz", "0 0 0").split(), dtype=float)
        joints[j.find("child").get("link")] = (j.find("parent").get("link"), T)
    frames = {"torso": np.eye(4)}

    def frame(name):
        if name not in frames:
            parent, T = joints[name]
            frames[name] = frame(parent) @ T
        return frames[name]

    for name in joints:
        frame(name)
    return frames


def test_total_mass_and_dofs():
    skel = load_nao()
    links = _urdf_links()
    assert skel.getMass() == pytest.approx(sum(m for m, _, _ in links.values()), abs=1e-9)
    assert skel.getMass() == pytest.approx(5.1954, abs=1e-3)
    assert skel.getNumDofs() == 18
    assert skel.getRootJoint().getType() == "FreeJoint"
    # every body has the URDF's own inertial: a link DART gave its default (1 kg, unit
    # inertia) would differ in mass or inertia from the URDF text
    assert len(links) == skel.getNumBodyNodes()
    for i in range(skel.getNumBodyNodes()):
        bn = skel.getBodyNode(i)
        mass, com, inertia = links[bn.getName()]
        assert bn.getMass() == pytest.approx(mass, rel=1e-12), bn.getName()
        np.testing.assert_allclose(bn.getLocalCOM(), com, atol=1e-12)
        np.testing.assert_allclose(bn.getInertia().getMoment(), inertia, atol=1e-15)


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
    # the oracle: URDF masses and CoM offsets through the URDF's own forward kinematics
    frames, links = _urdf_fk_zero(), _urdf_links()
    total = sum(m for m, _, _ in links.values())
    com = sum(m * (frames[n] @ np.append(c, 1.0))[:3] for n, (m, c, _) in links.items())
    expected = com[2] / total - frames["l_sole"][2, 3]
    assert h == pytest.approx(expected, abs=1e-9)
    assert expected == pytest.approx(0.278, abs=2e-3)  # robots/README.md: arms down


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

"""MeshCat scene: DART shape -> MeshCat geometry mapping, transforms, overlays, state."""

from __future__ import annotations

import numpy as np
import pytest
import umsgpack
from test_meshcat_helpers import ROBOT_RGB, make_bot, set_pose

from ismpc_edu.viz import meshcat_overlays as ov
from ismpc_edu.viz.meshcat_geometry import Y_TO_Z, capsule_mesh, rgb_to_int
from ismpc_edu.viz.meshcat_scene import ROOT, MeshcatScene, SceneState, pack


def _object_matrix(cmd) -> np.ndarray:
    return np.asarray(cmd["object"]["object"]["matrix"], float).reshape(4, 4).T


def _geometry(cmd) -> dict:
    return cmd["object"]["geometries"][0]


@pytest.fixture()
def scene_and_bot():
    sk = make_bot()
    set_pose(sk, 0.7)
    scene = MeshcatScene()
    scene.add_robot(sk, "bot")
    return scene, sk


def test_each_shape_type_maps_to_expected_geometry(scene_and_bot):
    scene, _ = scene_and_bot
    objs = scene.state.objects
    box = objs[f"{ROOT}/bot/torso_box"]
    assert _geometry(box)["type"] == "BoxGeometry"
    assert [_geometry(box)[k] for k in ("width", "height", "depth")] == [0.10, 0.14, 0.20]
    np.testing.assert_array_equal(_object_matrix(box), np.eye(4))

    cyl = objs[f"{ROOT}/bot/thigh_cyl"]
    g = _geometry(cyl)
    assert g["type"] == "CylinderGeometry"
    assert (g["radiusTop"], g["radiusBottom"], g["height"]) == (0.025, 0.025, 0.12)
    np.testing.assert_array_equal(_object_matrix(cyl), Y_TO_Z)

    sph = _geometry(objs[f"{ROOT}/bot/knee_sphere"])
    assert sph["type"] == "SphereGeometry" and sph["radius"] == 0.03

    ell = objs[f"{ROOT}/bot/shin_ellipsoid"]
    assert _geometry(ell)["type"] == "SphereGeometry" and _geometry(ell)["radius"] == 1.0
    # DART's EllipsoidShape takes diameters; radii are half of them
    np.testing.assert_allclose(np.diag(_object_matrix(ell)), [0.05, 0.02, 0.03, 1.0])

    cone = objs[f"{ROOT}/bot/foot_cone"]
    assert _geometry(cone)["radiusTop"] == 0.0 and _geometry(cone)["radiusBottom"] == 0.03
    assert _geometry(cone)["height"] == 0.05
    np.testing.assert_array_equal(_object_matrix(cone), Y_TO_Z)

    cap = _geometry(objs[f"{ROOT}/bot/thigh_capsule"])
    assert cap["type"] == "BufferGeometry"
    v = np.frombuffer(cap["data"]["attributes"]["position"]["array"].data, np.float32)
    v = v.reshape(-1, 3)
    # capsule radius 0.02, cylindrical part 0.10 -> total length 0.14 along z
    assert v[:, 2].max() == pytest.approx(0.07, abs=1e-6)
    assert v[:, 2].min() == pytest.approx(-0.07, abs=1e-6)
    assert np.hypot(v[:, 0], v[:, 1]).max() == pytest.approx(0.02, abs=1e-6)


def test_colours_come_from_visual_aspect(scene_and_bot):
    scene, _ = scene_and_bot
    mat = scene.state.objects[f"{ROOT}/bot/torso_box"]["object"]["materials"][0]
    assert mat["color"] == rgb_to_int(ROBOT_RGB) == 0xFF7300
    assert mat["opacity"] == 1.0 and mat["transparent"] is False


def test_transforms_equal_dart_after_update(scene_and_bot):
    scene, sk = scene_and_bot
    for t in (0.0, 1.1, 2.9):
        set_pose(sk, t)
        scene.update(sk)
        for node_name in scene.robots["bot"].node_names:
            want = sk.getShapeNode(node_name).getWorldTransform().matrix()
            got = scene.state.transform(f"{ROOT}/bot/{node_name}")
            np.testing.assert_allclose(got, want, atol=1e-9, rtol=0)
            # also after the msgpack round trip the viewer decodes
            cmd = umsgpack.unpackb(pack(scene.state.transforms[f"{ROOT}/bot/{node_name}"]))
            np.testing.assert_allclose(
                np.asarray(cmd["matrix"]).reshape(4, 4).T, want, atol=1e-9, rtol=0
            )


def test_cylinder_axis_fix_points_along_dart_z(scene_and_bot):
    scene, sk = scene_and_bot
    name = "thigh_cyl"
    world = sk.getShapeNode(name).getWorldTransform().matrix()
    obj = _object_matrix(scene.state.objects[f"{ROOT}/bot/{name}"])
    # three.js cylinder: axis +y, top cap centre at (0, h/2, 0)
    top_three = np.array([0.0, 0.06, 0.0, 1.0])
    top_dart = world @ np.array([0.0, 0.0, 0.06, 1.0])
    np.testing.assert_allclose(world @ obj @ top_three, top_dart, atol=1e-12)
    # and the viewer-side composition (group offset x node x intrinsic) agrees
    composed = scene.state.world_transform(f"{ROOT}/bot/{name}") @ obj
    shift = scene.state.transform(ROOT)
    np.testing.assert_allclose(composed @ top_three, shift @ top_dart, atol=1e-12)


def test_side_by_side_offsets_and_clone_update():
    a, b = make_bot(), make_bot()
    set_pose(a, 0.2)
    set_pose(b, 1.5)
    scene = MeshcatScene()
    scene.add_robot(a, "nominal", offset=(0, 0.3, 0))
    scene.add_robot(a, "robust", offset=(0, -0.3, 0))
    scene.update(b, "robust")  # a structurally identical skeleton, nodes found by name
    p = f"{ROOT}/robust/knee_sphere"
    np.testing.assert_allclose(
        scene.state.transform(p), b.getShapeNode("knee_sphere").getWorldTransform().matrix(),
        atol=1e-12,
    )
    np.testing.assert_allclose(scene.state.transform(f"{ROOT}/robust")[:3, 3], [0, -0.3, 0])
    np.testing.assert_allclose(scene.state.transform(f"{ROOT}/nominal")[:3, 3], [0, 0.3, 0])
    with pytest.raises(ValueError):
        scene.update(a)  # two robots: must say which


def test_overlay_poses():
    r = ov.Rect(0.3, -0.05, 0.2, 0.1, yaw=np.pi / 2)
    T = ov.rect_pose(r)
    corner = T @ np.array([0.5, 0.5, 0, 1])  # unit-square corner -> rectangle corner
    np.testing.assert_allclose(corner[:3], [0.3 - 0.05, -0.05 + 0.1, ov.GROUND_EPS], atol=1e-12)

    A = ov.arrow_pose([1.0, 2.0, 0.3], [0.0, -40.0, 0.0], scale=0.01)
    tail = A @ np.array([-1.0, 0, 0, 1])
    np.testing.assert_allclose(A[:3, 3], [1.0, 2.0, 0.3])
    np.testing.assert_allclose(tail[:3], [1.0, 2.4, 0.3], atol=1e-12)  # 40 N -> 0.4 m
    assert np.abs(ov.arrow_pose([0, 0, 0], [0, 0, 0])[:3, :3]).max() <= 1e-6

    c = ov.com_poses([0.1, 0.2, 0.26])
    np.testing.assert_allclose((c["drop"] @ [0, 0, 1, 1])[:3], [0.1, 0.2, 0.26])
    np.testing.assert_allclose(c["ground"][:3, 3], [0.1, 0.2, ov.GROUND_EPS])

    hist = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.3, 0.0]])
    tp = ov.trail_poses(hist, n=3, stride=2)
    assert [tp[k][0, 3] for k in ("0", "1", "2")] == [0.3, 0.1, 0.0]

    ramp = ov.TerrainBox.ramp(0.5, 0.4, 0.3, 10.0, thickness=0.02)
    top_start = ramp.transform @ np.array([-0.2, 0, 0.01, 1])
    top_end = ramp.transform @ np.array([0.2, 0, 0.01, 1])
    np.testing.assert_allclose(top_start[[0, 2]], [0.5, 0.0], atol=1e-12)
    assert top_end[2] == pytest.approx(0.4 * np.sin(np.deg2rad(10)))


def test_scene_overlays_create_objects_once_and_move(scene_and_bot):
    scene, _ = scene_and_bot
    n_before = len(scene.state.objects)
    for k in range(5):
        scene.show_com([0.01 * k, 0, 0.26], robot="bot")
        scene.show_zmp([0.01 * k, 0.02], robot="bot")
        scene.show_zmp_bounds(ov.Rect(0, 0, 0.1, 0.05), ov.Rect(0, 0, 0.08, 0.03), robot="bot")
        scene.show_push([0, 0, 0.3], [0, 10 * k, 0], robot="bot")
        scene.show_trail("com", [0.01 * k, 0.0], n=4, stride=1, robot="bot")
    # com 3 + zmp 1 + bounds 2 + push 2 + trail 4
    assert len(scene.state.objects) - n_before == 12
    com_path = scene.overlay_path("com", "bot") + "/sphere"
    np.testing.assert_allclose(scene.state.transform(com_path)[:3, 3], [0.04, 0, 0.26])
    trail = scene.overlay_path("trail_com", "bot")
    assert scene.state.transform(f"{trail}/0")[0, 3] == pytest.approx(0.04)
    assert scene.state.transform(f"{trail}/3")[0, 3] == pytest.approx(0.01)
    scene.show_footsteps([ov.Rect(0.1 * i, 0.05, 0.14, 0.08) for i in range(4)], robot="bot")
    fs = [p for p in scene.state.objects if "/footsteps/" in p]
    assert len(fs) == 8
    scene.show_footsteps([ov.Rect(0, 0, 0.14, 0.08)], robot="bot")  # replaces the plan
    assert len([p for p in scene.state.objects if "/footsteps/" in p]) == 2


def test_state_delete_and_replay_order():
    st = SceneState()
    st.apply({"type": "set_object", "path": "/meshcat/a/b", "object": {}})
    st.apply({"type": "set_transform", "path": "/meshcat/a/b", "matrix": list(range(16))})
    st.apply({"type": "set_transform", "path": "/meshcat/ab", "matrix": list(range(16))})
    st.apply({"type": "set_property", "path": "/meshcat/a", "property": "visible",
              "value": False})
    st.apply({"type": "delete", "path": "/meshcat/a"})
    assert list(st.objects) == [] and list(st.transforms) == ["/meshcat/ab"]
    assert st.properties == {}
    st.apply({"type": "set_animation", "animations": [], "options": {}, "path": ""})
    st.apply({"type": "set_object", "path": "/meshcat/c", "object": {}})
    kinds = [c["type"] for c in st.commands()]
    assert kinds == ["set_object", "set_transform", "set_animation"]


def test_camera_framing_shifts_scene_and_places_eye():
    scene = MeshcatScene()
    scene.frame_camera((1.0, 0.5, 0.3), distance=2.0, azimuth_deg=0.0, elevation_deg=0.0)
    for p in ("/meshcat", "/Grid", "/Axes"):
        np.testing.assert_allclose(scene.state.transform(p)[:3, 3], [-1.0, -0.5, -0.3])
    cam = scene.state.properties[("/Cameras/default/rotated/<object>", "position")]
    # eye 2 m along +x of the target; the camera frame is rotated +90 deg about x
    np.testing.assert_allclose(cam["value"], [2.0, 0.0, 0.0], atol=1e-12)


def test_capsule_mesh_is_closed_and_outward():
    v, f = capsule_mesh(0.05, 0.2, segments=16, rings=4)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    normals = np.cross(b - a, c - a)
    centroids = (a + b + c) / 3
    area = np.linalg.norm(normals, axis=1)
    real = area > 1e-12
    # outward: each real triangle's normal points away from the capsule axis / centre
    radial = centroids.copy()
    radial[:, 2] = np.where(np.abs(centroids[:, 2]) > 0.1, centroids[:, 2] - np.sign(
        centroids[:, 2]) * 0.1, 0.0)
    assert np.all(np.einsum("ij,ij->i", normals[real], radial[real]) > 0)
    # signed volume close to the capsule's (pi r^2 h + 4/3 pi r^3)
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    exact = np.pi * 0.05**2 * 0.2 + 4 / 3 * np.pi * 0.05**3
    assert vol == pytest.approx(exact, rel=0.05)


def test_static_html_is_self_contained(scene_and_bot):
    scene, _ = scene_and_bot
    page = scene.static_html()
    assert "new MeshCat.Viewer" in page and "handle_command_bytearray" in page
    assert "<script src" not in page and "http://" not in page.split("<script>")[0]
    snippet = scene.embed_html(height=300)
    assert snippet.startswith('<div style="height: 300px') and 'srcdoc="' in snippet
    assert "&quot;" in snippet


def test_nao_model_maps_completely():
    from ismpc_edu.dart import model

    sk = model.load_nao()
    model.set_standing_posture(sk)
    scene = MeshcatScene()
    robot = scene.add_robot(sk, "nao")
    assert robot.skipped == []
    assert len(robot.node_names) >= 20
    types = {scene.state.objects[robot.node_path(n)]["object"]["geometries"][0]["type"]
             for n in robot.node_names}
    assert types <= {"BoxGeometry", "CylinderGeometry", "SphereGeometry", "BufferGeometry"}
    for n in robot.node_names:
        np.testing.assert_allclose(scene.state.transform(robot.node_path(n)),
                                   sk.getShapeNode(n).getWorldTransform().matrix(), atol=1e-9)


def test_viz_package_import_is_light():
    import subprocess
    import sys

    code = ("import sys, ismpc_edu.viz as v; "
            "print(any(m.split('.')[0] in ('meshcat', 'anywidget', 'zmq') "
            "for m in sys.modules)); print(v.MeshcatScene.__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "MeshcatScene"]


def test_show_frame_feeds_robot_and_overlays(scene_and_bot):
    scene, sk = scene_and_bot
    set_pose(sk, 2.0)
    com = np.asarray(sk.getCOM())
    scene.show_frame(sk, com=com, zmp=[0.01, 0.02], zmp_bounds=ov.Rect(0, 0, 0.1, 0.05),
                     push_force=[0, 20, 0])
    np.testing.assert_allclose(scene.state.transform(f"{ROOT}/bot/knee_sphere"),
                               sk.getShapeNode("knee_sphere").getWorldTransform().matrix())
    np.testing.assert_allclose(
        scene.state.transform(scene.overlay_path("com", "bot") + "/sphere")[:3, 3], com)
    push = scene.state.transform(scene.overlay_path("push", "bot"))
    np.testing.assert_allclose(push[:3, 3], com)  # arrow tip at the CoM by default
    assert np.linalg.norm(push[:3, 0]) == pytest.approx(0.2)
    assert scene.state.animation is None and "viewer.gui.open" in scene.static_html()
    assert "if (false)" in scene.static_html()

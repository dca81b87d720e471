"""Recorded runs: recorder, resampling, animation tracks, page size, save/load."""

from __future__ import annotations

import numpy as np
import pytest
import umsgpack
from test_meshcat_helpers import make_bot, set_pose

from ismpc_edu.viz.meshcat_overlays import Rect
from ismpc_edu.viz.meshcat_scene import ROOT, matrix_from_command
from ismpc_edu.viz.recording import (
    RecordedRun,
    RunRecorder,
    animation_html,
    quaternions_xyzw,
    record_skeleton_frame,
    recorded_scene,
    resample,
)


def _record(sk, name="robot", seconds=10.0, rate=100.0, overlays=True):
    rec = RunRecorder(sk, name=name)
    for k in range(int(round(seconds * rate)) + 1):
        t = k / rate
        set_pose(sk, t)
        extra = {}
        if overlays:
            com = np.asarray(sk.getCOM())
            extra = dict(
                com=com, zmp=com[:2] + [0.01, 0.0],
                zmp_bounds=Rect(com[0], 0.0, 0.1, 0.05),
                zmp_restricted=Rect(com[0], 0.0, 0.07, 0.03),
                push_force=[0.0, 25.0, 0.0] if 3.0 < t < 3.2 else None, push_point=com,
            )
        record_skeleton_frame(rec, sk, t, **extra)
    return rec.finish(footsteps=[Rect(0.05 * i, 0.05 * (-1) ** i, 0.14, 0.08)
                                 for i in range(12)])


def test_recorder_captures_dart_transforms_and_fills_overlays():
    sk = make_bot()
    rec = RunRecorder(sk, "r")
    set_pose(sk, 0.3)
    rec.record(0.0, sk, com=[0, 0, 0.3], push_force=[0, 5, 0], push_point=[0, 0, 0.3])
    want = sk.getShapeNode("thigh_cyl").getWorldTransform().matrix()
    set_pose(sk, 0.9)
    rec.record(0.01, sk)  # no overlay data: CoM is held, push force is zero
    run = rec.finish()
    k = run.node_names.index("thigh_cyl")
    np.testing.assert_allclose(run.transforms[0, k], want, atol=1e-15)
    assert run.transforms.shape == (2, 6, 4, 4)
    np.testing.assert_array_equal(run.com[1], [0, 0, 0.3])
    np.testing.assert_array_equal(run.push_force[1], [0, 0, 0])
    assert run.zmp is None and run.zmp_bounds is None


def test_recorder_every_keeps_one_in_n():
    sk = make_bot()
    rec = RunRecorder(sk, every=10)
    kept = [rec.record(k * 0.001, sk) for k in range(100)]
    assert sum(kept) == 10 and kept[0] and not kept[1]


def test_resample_and_quaternions():
    t = np.arange(0, 10.0001, 0.01)
    idx = resample(t, 30.0)
    assert len(idx) == 301
    np.testing.assert_allclose(t[idx], np.arange(301) / 30.0, atol=0.005 + 1e-12)
    ang = np.linspace(0, 3 * np.pi, 50)  # crosses pi: sign continuity matters
    R = np.array([[[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
                  for a in ang])
    q = quaternions_xyzw(R)
    np.testing.assert_allclose(np.abs(q[:, 3]), np.abs(np.cos(ang / 2)), atol=1e-12)
    assert np.all(np.einsum("ij,ij->i", q[1:], q[:-1]) > 0)


def test_animation_tracks_reproduce_recorded_poses():
    sk = make_bot()
    run = _record(sk, seconds=1.0, overlays=False)
    scene = recorded_scene([run], offsets=[(0, 0, 0)], fps=10.0)
    anim = scene.state.animation
    assert anim is not None and anim["options"]["repetitions"] == float("inf")
    by_path = {a["path"]: a["clip"] for a in anim["animations"]}
    path = f"{ROOT}/robot/knee_sphere"
    clip = by_path[path]
    assert clip["fps"] == 10.0
    tracks = {tr["name"]: tr for tr in clip["tracks"]}
    times = np.frombuffer(tracks[".position"]["times"].data, np.float32)
    pos = np.frombuffer(tracks[".position"]["values"].data, np.float32).reshape(-1, 3)
    np.testing.assert_array_equal(times, np.arange(11))
    k = run.node_names.index("knee_sphere")
    np.testing.assert_allclose(pos, run.transforms[::10, k, :3, 3], atol=1e-6)
    # first frame is also the node's static transform
    np.testing.assert_allclose(
        matrix_from_command(scene.state.transforms[path]), run.transforms[0, k], atol=1e-12
    )
    # msgpack round trip keeps the typed arrays as ext 0x17 (Float32Array in the viewer)
    decoded = umsgpack.unpackb(umsgpack.packb(anim))
    ext = decoded["animations"][0]["clip"]["tracks"][0]["values"]
    assert isinstance(ext, umsgpack.Ext) and ext.type == 0x17


def test_ten_second_page_is_small():
    sk = make_bot(n_extra=19)  # 25 shape nodes
    assert len(RunRecorder(sk).node_names) == 25
    run = _record(sk, seconds=10.0, rate=100.0)
    assert run.n_frames == 1001
    page = animation_html([run])  # its build time is a benchmark's business, not a test's
    size = len(page.encode("utf-8"))
    print(f"10 s, 100 Hz, 25 nodes + overlays: {size / 1e6:.2f} MB")
    assert size < 3e6
    both = animation_html([run, _record(make_bot(n_extra=19), "robust")])
    print(f"side by side: {len(both.encode()) / 1e6:.2f} MB")
    assert len(both.encode()) < 4e6


def test_side_by_side_runs_share_one_timeline():
    a = _record(make_bot(), "nominal", seconds=2.0, overlays=False)
    b = _record(make_bot(), "robust", seconds=1.0, overlays=False)
    scene = recorded_scene([a, b], fps=10.0)
    assert set(scene.robots) == {"nominal", "robust"}
    offs = [scene.state.transform(f"{ROOT}/{n}")[1, 3] for n in ("nominal", "robust")]
    assert offs == [0.25, -0.25]
    lengths = set()
    for anim in scene.state.animation["animations"]:
        for tr in anim["clip"]["tracks"]:
            lengths.add(len(np.frombuffer(tr["times"].data, np.float32)))
    assert lengths == {21}  # the shorter run holds its last pose


def test_save_load_round_trip(tmp_path):
    run = _record(make_bot(), seconds=0.2)
    path = run.save(tmp_path / "run.npz")
    back = RecordedRun.load(path)
    np.testing.assert_array_equal(back.transforms, run.transforms)
    np.testing.assert_array_equal(back.zmp_bounds, run.zmp_bounds)
    assert back.node_names == run.node_names and back.footsteps == run.footsteps
    assert back.node_objects.keys() == run.node_objects.keys()


def test_recorded_run_validates_shapes():
    with pytest.raises(ValueError, match="transforms"):
        RecordedRun(np.zeros(3), ["a"], np.zeros((3, 2, 4, 4)), {})
    with pytest.raises(ValueError, match="com"):
        RecordedRun(np.zeros(3), ["a"], np.zeros((3, 1, 4, 4)), {}, com=np.zeros((2, 3)))


def test_page_runs_its_own_loop_under_a_render_budget():
    from ismpc_edu.core.exceptions import ParameterError
    from ismpc_edu.viz.meshcat_scene import EMBEDDED_RENDER_SHARE, INPUT_HOLD_MS

    sk = make_bot()
    page = animation_html([_record(sk, seconds=0.5, overlays=False)])
    # MeshCat's own loop is off; ours renders, with the share picked by embedding
    assert 'new MeshCat.Viewer(document.getElementById("meshcat-pane"), false)' in page
    assert "var share = null;" in page
    assert f"embedded ? {EMBEDDED_RENDER_SHARE!r} : 1.0" in page
    assert f"embedded ? {INPUT_HOLD_MS} : 0" in page
    assert "viewer.animator.update();" in page and "viewer.render();" in page
    scene = recorded_scene([_record(sk, seconds=0.5, overlays=False)])
    assert "var share = 0.5;" in scene.static_html(render_share=0.5)
    for bad in (0.0, -0.1, 1.5):
        with pytest.raises(ParameterError, match="render_share"):
            scene.static_html(render_share=bad)


def test_play_once_sets_one_repetition():
    sk = make_bot()
    run = _record(sk, seconds=0.5, overlays=False)
    once = recorded_scene([run], loop=False).state.animation["options"]
    looped = recorded_scene([run]).state.animation["options"]
    assert once == {"play": True, "repetitions": 1}
    assert looped["repetitions"] == float("inf")

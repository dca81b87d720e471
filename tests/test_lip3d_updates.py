"""Notebook 04's 3D view per slider press: one MeshCat message, only what changed.

The dashboard runs with the live widget backend over a recording comm (comm's documented
extension point, as in test_meshcat_widget.py): what the page would receive is decoded and
compared with the closed loop the dashboard computed.
"""

from __future__ import annotations

import comm
import numpy as np
import pytest
import umsgpack
from test_meshcat_widget import FakeClock, RecordingComm

from ismpc_edu.viz import meshcat_overlays as ov
from ismpc_edu.viz.meshcat_scene import MeshcatScene
from ismpc_edu.viz.meshcat_widget import CommandThrottle


@pytest.fixture(scope="module")
def live():
    """Notebook 04's dashboard with its live MeshCat widget; every comm message recorded."""
    mp = pytest.MonkeyPatch()
    RecordingComm.sent = []
    mp.setattr(comm, "create_comm", RecordingComm)
    from ismpc_edu.widgets.restriction_dashboard import RestrictionDashboard

    d = RestrictionDashboard(duration=4.0, meshcat_backend="widget")
    yield d
    mp.undo()


def _press(d, name: str, step: float) -> tuple[list[list[dict]], list, dict]:
    """Move one slider by ``step``; the MeshCat messages (decoded), the comm_open messages
    and the scene's commands held just before the move."""
    held = {(c["type"], c["path"], c.get("property")): c for c in d.scene3d.scene.state.commands()}
    RecordingComm.sent.clear()
    slider = getattr(d, name)
    slider.value = round(slider.value + step, 6)
    d.scene3d.scene.flush()
    meshcat = [[umsgpack.unpackb(b) for b in bufs] for kind, data, bufs in RecordingComm.sent
               if kind == "comm_msg" and data.get("method") == "custom"
               and data["content"].get("type") == "meshcat"]
    opened = [data for kind, data, _ in RecordingComm.sent if kind == "comm_open"]
    return meshcat, opened, held


def _path_vertices(cmd: dict) -> np.ndarray:
    geometry = cmd["object"]["geometries"][0]
    raw = geometry["data"]["attributes"]["position"]["array"]
    return np.frombuffer(raw.data, dtype=np.float32).reshape(-1, 3)


@pytest.mark.parametrize("name, step, loop_changes", [
    ("delta_max", 0.005, True), ("r", 0.001, True), ("w_m", 0.01, True), ("t_k", 0.05, False)])
def test_one_message_per_press_holding_only_what_changed(live, name, step, loop_changes):
    d = live
    msgs, opened, held = _press(d, name, step)
    assert len(msgs) == 1, f"{name}: {len(msgs)} MeshCat messages for one press"
    assert opened == [], f"{name}: widgets created by a press: {opened}"
    cmds = msgs[0]
    keys = [(c["type"], c["path"], c.get("property")) for c in cmds]
    assert len(set(keys)) == len(keys)  # coalesced: one command per node and kind
    for key, c in zip(keys, cmds, strict=True):  # nothing re-sent that the view holds
        assert held.get(key) != c, f"{name}: {key} re-sent unchanged"
    objects = [c["path"].rsplit("/", 1)[-1] for c in cmds if c["type"] == "set_object"]
    # overlays are moved by transforms; only a new closed loop brings a new object: its path
    assert objects == (["com_path"] if loop_changes else [])
    # the view's whole state is what the page got: same CoM at the same instant
    assert d.scene3d.shown_time == pytest.approx(d._tk)


def test_path_and_com_are_the_new_loops_after_a_delta_max_move(live):
    d = live
    msgs, _, _ = _press(d, "delta_max", 0.02)
    res = d.last.result
    z = d.gait.com_height
    sent = {c["path"].rsplit("/", 1)[-1]: c for c in msgs[0]}
    want = np.column_stack([res.com, np.full(len(res.com), z)])
    want = want[np.all(np.isfinite(want), axis=1)][::2]
    np.testing.assert_allclose(_path_vertices(sent["com_path"]), want, atol=1e-6)
    # the scene state (replayed to a new view) holds the same path
    path = d.scene3d.scene.overlay_path("com_path", "lip")
    np.testing.assert_array_equal(_path_vertices(d.scene3d.scene.state.objects[path]),
                                  _path_vertices(sent["com_path"]))
    # the CoM sphere sits on the new loop's CoM at t_k
    k = int(np.clip(np.searchsorted(res.t, d._tk), 0, res.t.size - 1))
    sphere = np.asarray(sent["sphere"]["matrix"]).reshape(4, 4).T
    np.testing.assert_allclose(sphere[:3, 3], [*res.com[k], z], atol=1e-12)


def test_leg_goes_from_the_zmp_to_the_com_by_its_transform(live):
    d = live
    _press(d, "t_k", -0.3)
    res, scene = d.last.result, d.scene3d.scene
    k = int(np.clip(np.searchsorted(res.t, d._tk), 0, res.t.size - 1))
    T = scene.state.transform(scene.overlay_path("leg", "lip"))
    unit = scene.state.objects[scene.overlay_path("leg", "lip")]
    ends = _path_vertices(unit)
    np.testing.assert_array_equal(ends, [[0, 0, 0], [1, 0, 0]])
    world = (T @ np.column_stack([ends, np.ones(2)]).T).T[:, :3]
    np.testing.assert_allclose(world[0], [*res.zmp[k], 0.0], atol=1e-12)
    np.testing.assert_allclose(world[1], [*res.com[k], d.gait.com_height], atol=1e-12)
    # a proper rotation times a scale along x: three.js decomposes it exactly
    R = T[:3, :3] / np.array([np.linalg.norm(world[1] - world[0]), 1.0, 1.0])
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert ov.segment_pose([1, 2, 3], [1, 2, 3])[0, 0] == pytest.approx(1e-6)


def test_throttle_hold_sends_one_message_and_defers_a_flush():
    clock, out = FakeClock(), []
    th = CommandThrottle(out.append, max_rate=30.0, clock=clock)
    clock.now = 10.0
    with th.hold():
        for i in range(3):
            th.push({"type": "set_transform", "path": f"/a/{i}", "matrix": [float(i)]})
        th.flush()  # done when the hold ends
        assert out == []
    assert [len(m) for m in out] == [3]
    # nested holds: the outermost one sends
    clock.now = 20.0
    with th.hold():
        with th.hold():
            th.push({"type": "set_transform", "path": "/b", "matrix": [1.0]})
        assert len(out) == 1
    assert len(out) == 2 and out[1][0]["path"] == "/b"


def test_skipping_unchanged_commands_keeps_the_scene_state():
    def feed(scene):
        for x in (0.0, 0.0, 1.0, 1.0, 0.0):
            scene.show_zmp([x, 0.0], robot="lip")
            scene.set_property("/Grid", "visible", False)

    plain, skipping = (MeshcatScene("widget", skip_unchanged=s) for s in (False, True))
    start = skipping.commands_sent  # the initial camera
    for scene in (plain, skipping):
        feed(scene)
    assert plain.state.commands() == skipping.state.commands()
    assert skipping.commands_sent == plain.commands_sent - skipping.commands_skipped
    # sent: the sphere, x = 0, 1, 0 and the property once; skipped: the 2 + 4 repeats
    assert (skipping.commands_sent - start, skipping.commands_skipped) == (5, 6)


def test_3d_message_leaves_before_the_figure_frame_and_the_caption_after(live):
    """The order of one t_k press on the wire: the MeshCat message first (the page handles
    it in ~1 ms, before the figure's frame arrives), then the figure's frame; the 3D
    caption's update after the MeshCat message."""
    d = live
    _press(d, "t_k", 0.1)
    kinds = []
    for kind, data, _ in RecordingComm.sent:
        if kind != "comm_msg":
            continue
        if data.get("method") == "custom" and data["content"].get("type") == "meshcat":
            kinds.append("meshcat")
        elif "frame" in data.get("state", {}):
            kinds.append("frame")
        elif "3D view (MeshCat)" in str(data.get("state", {}).get("value")):
            kinds.append("caption")
    assert kinds == ["meshcat", "frame", "caption"]
    assert f"= {d.scene3d.shown_time:.2f} s" in d.scene3d.caption.value

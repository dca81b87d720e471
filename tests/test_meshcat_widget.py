"""Live views: command packing, throttle, anywidget transport and the local server."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading
import time

import comm
import numpy as np
import pytest
import umsgpack
from comm.base_comm import BaseComm
from test_meshcat_helpers import make_bot, set_pose

from ismpc_edu.viz.meshcat_scene import ROOT, MeshcatScene, pack
from ismpc_edu.viz.meshcat_widget import CommandThrottle, MeshcatWidget, widget_esm


class RecordingComm(BaseComm):
    """A comm that keeps what it would put on the wire (comm's documented extension point)."""

    sent: list = []

    def publish_msg(self, msg_type, data=None, metadata=None, buffers=None, **keys):
        RecordingComm.sent.append((msg_type, data, [bytes(b) for b in (buffers or [])]))


@pytest.fixture()
def wire(monkeypatch):
    RecordingComm.sent = []
    monkeypatch.setattr(comm, "create_comm", RecordingComm)
    return RecordingComm.sent


def _custom(sent):
    return [(d["content"], bufs) for kind, d, bufs in sent
            if kind == "comm_msg" and d.get("method") == "custom"]


def _transform(path, x):
    T = np.eye(4)
    T[0, 3] = x
    return {"type": "set_transform", "path": path, "matrix": T.T.reshape(-1).tolist()}


def test_packed_commands_decode_to_the_same_dicts():
    sk = make_bot()
    scene = MeshcatScene()
    scene.add_robot(sk, "bot")
    for cmd in scene.state.commands():
        back = umsgpack.unpackb(pack(cmd))
        assert back["type"] == cmd["type"] and back["path"] == cmd["path"]
        if cmd["type"] == "set_transform":
            assert back["matrix"] == cmd["matrix"]
        if cmd["type"] == "set_object":
            assert back["object"]["object"]["matrix"] == cmd["object"]["object"]["matrix"]


class FakeClock:
    """A clock the test moves by hand (the throttle's ``clock`` is injectable)."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_throttle_coalesces_a_burst_latest_wins():
    out: list[list[dict]] = []
    clock = FakeClock()
    # one message per 1000 s of the fake clock: the trailing timer (real time) cannot fire
    # during the test; flush() cancels it
    th = CommandThrottle(out.append, max_rate=1e-3, clock=clock)
    for i in range(1000):
        th.push(_transform(f"/meshcat/n{i % 10}", float(i)))
    assert th.commands_in == 1000
    assert len(out) == 1 and out[0][0]["matrix"][12] == 0.0  # the first goes out at once
    assert th.pending == 10  # the other 999 coalesced by path: latest wins
    th.flush()
    assert len(out) == 2 and th.pending == 0
    assert {c["path"]: c["matrix"][12] for c in out[1]} == {
        f"/meshcat/n{j}": float(990 + j) for j in range(10)}


def test_throttle_trailing_flush_happens_without_another_push():
    out: list[list[dict]] = []
    sent = threading.Event()

    def transmit(cmds):
        out.append(cmds)
        if len(out) == 2:
            sent.set()

    th = CommandThrottle(transmit, max_rate=30.0)
    th.push(_transform("/meshcat/a", 1.0))
    th.push(_transform("/meshcat/a", 2.0))  # within 1/30 s: waits for the timer
    assert sent.wait(timeout=30.0)  # a hang guard, not a speed bound
    assert [m[-1]["matrix"][12] for m in out] == [1.0, 2.0] and th.pending == 0


def test_throttle_rate_never_exceeded():
    out: list[tuple[float, list]] = []
    clock = FakeClock()
    # 1/30 s scaled by 1000: the fake clock moves 1 s per push (the real timer's delay is
    # then up to 33 s: it cannot fire during the test)
    th = CommandThrottle(lambda cmds: out.append((clock.now, cmds)), max_rate=0.03,
                         clock=clock)
    for n in range(500):
        clock.now = float(n)
        th.push(_transform("/meshcat/a", float(n)))
    th.flush()
    times = [t for t, _ in out]
    # a push goes out when >= 1/max_rate = 33.3 s passed since the last message: at
    # t = 0, 34, 68, ..., 476, then the final flush at 499
    assert times == [float(t) for t in range(0, 500, 34)] + [499.0]
    assert np.all(np.diff(times[:-1]) >= 1 / 0.03)
    assert out[-1][1][-1]["matrix"][12] == 499.0  # nothing lost: the last value arrives
    assert th.commands_in == 500 and th.messages_out == len(out)


def test_throttle_error_in_the_timer_thread_reaches_the_caller():
    """A failed trailing flush (e.g. the meshcat server has gone) is re-raised by the next
    push or flush, not left as an unhandled exception in the timer thread."""
    calls: list[int] = []
    failed = threading.Event()

    def transmit(cmds):
        calls.append(len(cmds))
        if len(calls) == 2:
            failed.set()
            raise RuntimeError("meshcat server did not answer")

    unhandled: list = []
    old_hook = threading.excepthook
    threading.excepthook = lambda args: unhandled.append(args.exc_value)
    try:
        th = CommandThrottle(transmit, max_rate=30.0)
        th.push(_transform("/meshcat/a", 1.0))
        th.push(_transform("/meshcat/a", 2.0))  # the timer sends it, and fails
        assert failed.wait(timeout=30.0)  # a hang guard
        # flush() takes the throttle's lock, which the timer holds until it recorded the error
        with pytest.raises(RuntimeError, match="did not answer"):
            th.flush()
        th.flush()  # reported once
    finally:
        threading.excepthook = old_hook
    assert unhandled == []


def test_throttle_keeps_delete_semantics():
    out: list = []
    th = CommandThrottle(out.append, max_rate=1e-3)  # nothing leaves until flush()
    th.push({"type": "set_object", "path": "/meshcat/x", "object": {}})  # sent at once
    th.push(_transform("/meshcat/a/b", 1.0))
    th.push({"type": "delete", "path": "/meshcat/a"})
    th.push({"type": "set_object", "path": "/meshcat/a/b", "object": {}})
    th.push(_transform("/meshcat/ab", 2.0))
    th.flush()
    kinds = [(c["type"], c["path"]) for c in out[1]]
    assert kinds == [("delete", "/meshcat/a"), ("set_object", "/meshcat/a/b"),
                     ("set_transform", "/meshcat/ab")]


def test_widget_sends_binary_buffers_and_replays_on_ready(wire):
    sk = make_bot()
    scene = MeshcatScene("widget", max_rate=30.0)
    widget = scene.widget
    assert isinstance(widget, MeshcatWidget)
    scene.add_robot(sk, "bot")
    t0 = time.perf_counter()
    for k in range(1000):
        set_pose(sk, k * 0.01)
        scene.update(sk)
    loop = time.perf_counter() - t0
    scene.flush()
    msgs = _custom(wire)
    n_updates = 1000 * len(scene.robots["bot"].node_names)
    print(f"{n_updates} transform updates in {loop:.2f} s -> {len(msgs)} comm messages")
    assert len(msgs) <= loop * 30 + 3
    for content, bufs in msgs:
        assert content["type"] == "meshcat" and content["n"] == len(bufs)
    decoded = [umsgpack.unpackb(b) for _, bufs in msgs for b in bufs]
    final = {c["path"]: c for c in decoded if c["type"] == "set_transform"}
    path = f"{ROOT}/bot/knee_sphere"
    want = sk.getShapeNode("knee_sphere").getWorldTransform().matrix()
    np.testing.assert_allclose(np.asarray(final[path]["matrix"]).reshape(4, 4).T, want,
                               atol=1e-12)

    # a view appears: it says "ready" and gets the whole scene, addressed to it
    wire.clear()
    widget.comm.handle_msg({"content": {"data": {"method": "custom",
                                                 "content": {"type": "ready", "view": "v1"}}},
                            "buffers": []})
    replies = _custom(wire)
    assert replies and replies[-1][0]["view"] == "v1"
    replay = [umsgpack.unpackb(b) for b in replies[-1][1]]
    assert [c["path"] for c in replay if c["type"] == "set_object"] == list(scene.state.objects)
    assert widget.views_ready == 1


def test_widget_esm_wraps_the_viewer_bundle():
    esm = widget_esm()
    assert esm.startswith("const module = { exports: {} };")
    assert "handle_command_bytearray" in esm and "export default { render }" in esm
    assert len(esm) > 800_000  # meshcat's own viewer is inside


def _listening_addresses(port: int) -> set[str]:
    addrs = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for line in open(table).read().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            host, p = local.split(":")
            if int(p, 16) == port and state == "0A":  # LISTEN
                addrs.add(host)
    return addrs


def test_server_backend_is_local_single_and_cleaned_up():
    from ismpc_edu.viz import meshcat_widget as mw

    mw.shutdown_server()
    scene = MeshcatScene("server")
    other = MeshcatScene("server")
    server = mw.get_server()
    try:
        assert other._live.server is server is scene._live.server  # one per kernel
        assert server.zmq_url.startswith("tcp://127.0.0.1:")
        assert server.web_url.startswith("http://127.0.0.1:")
        port = int(server.web_url.split(":")[2].split("/")[0])
        assert _listening_addresses(port) == {"0100007F"}  # 127.0.0.1 only
        sk = make_bot()
        scene.add_robot(sk, "bot")
        scene.flush()
        sock = scene._live._socket
        sock.send(b"get_scene")
        assert sock.poll(5000)
        page = sock.recv().decode()
        import base64

        obj = scene.state.objects[f"{ROOT}/bot/torso_box"]
        assert base64.b64encode(pack(obj)).decode() in page
        assert 'src="http://127.0.0.1:' in scene._live.iframe_html()
    finally:
        mw.shutdown_server()
    assert server.proc.poll() is not None


def test_server_exits_when_its_kernel_is_killed():
    code = textwrap.dedent("""
        import os, signal
        from ismpc_edu.viz.meshcat_widget import get_server
        print(get_server().proc.pid, flush=True)
        os.kill(os.getpid(), signal.SIGKILL)  # no atexit: a crashed / killed kernel
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    pid = int(proc.stdout.split()[0])
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        # reap if it became our zombie (it is not our child, so this is just a wait)
        time.sleep(0.1)
    else:
        os.kill(pid, 9)
        pytest.fail("meshcat server outlived its killed parent")


def test_server_sink_reports_a_server_that_has_exited():
    from ismpc_edu.viz import meshcat_widget as mw

    mw.shutdown_server()
    sink = mw.ServerSink(max_rate=float("inf"))  # every push is sent in this thread
    try:
        sink.push(_transform("/meshcat/a", 1.0))  # answered
        assert sink.throttle.messages_out == 1
        mw.shutdown_server()
        with pytest.raises(RuntimeError, match="has exited"):  # not "did not answer"
            sink.push(_transform("/meshcat/a", 2.0))
    finally:
        mw.shutdown_server()

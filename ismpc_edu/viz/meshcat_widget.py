"""Live MeshCat views: an anywidget over the kernel connection, or a local server.

Widget (works in JupyterLab, Notebook 7, VS Code, JupyterHub, Binder)
    :class:`MeshcatWidget` loads MeshCat's own viewer bundle (``main.min.js`` shipped in
    meshcat-python's ``meshcat/viewer/dist``) inside the widget and feeds it the very
    msgpack commands meshcat-python sends to its server, as binary buffers of custom comm
    messages. No port needs forwarding.

Server (local use)
    :class:`ServerSink` talks to one meshcat server subprocess per kernel
    (:func:`get_server`), bound to 127.0.0.1 and shown in an iframe. meshcat 0.3.2's
    ``Visualizer.close()`` does not stop its server, so the process is managed here: it
    is killed at interpreter exit (``atexit``) and also exits by itself when its parent
    dies (it polls its parent pid), so a killed kernel leaves nothing behind.

Both go through a :class:`CommandThrottle`: at most ``max_rate`` messages per second,
commands to the same (type, path, property) coalesced (latest wins), the rest in order, and
a trailing flush so the last frame always arrives.
"""

from __future__ import annotations

import atexit
import contextlib
import math
import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import anywidget
import traitlets

from ismpc_edu.viz.meshcat_geometry import VIEWER_JS, Json, pack

_HERE = Path(__file__).parent


class CommandThrottle:
    """Rate-limit and coalesce MeshCat commands for a live connection.

    Parameters
    ----------
    transmit : callable
        ``transmit(commands)`` sends a list of command dicts as *one* message.
    max_rate : float
        Maximum number of messages per second (``inf`` disables throttling).
    clock : callable
        Monotonic clock in seconds (injectable for tests).

    Notes
    -----
    Pending commands are keyed by ``(type, path, property)``. A new command with a
    pending key replaces it and moves to the end of the queue, which is safe because
    MeshCat's object, transform and property of a node are independent state. A
    ``delete`` first drops every pending command inside the deleted subtree, so
    nothing can resurrect it. When a command arrives less than ``1 / max_rate`` after
    the last message, a timer thread flushes at the end of the interval; if that flush
    raises (e.g. the server has gone), the next :meth:`push` or :meth:`flush` re-raises it
    in the caller's thread. Inside :meth:`hold` nothing is sent (a :meth:`flush` there
    is done when the hold ends): the commands of one update leave together, as one
    message, when the outermost ``hold`` ends.
    """

    def __init__(
        self,
        transmit: Callable[[list[Json]], None],
        max_rate: float = 30.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.transmit = transmit
        self.interval = 0.0 if max_rate == math.inf else 1.0 / float(max_rate)
        self.clock = clock
        self._pending: dict[tuple[str, str, Any], Json] = {}
        self._lock = threading.RLock()
        self._last = -math.inf
        self._timer: threading.Timer | None = None
        self._error: Exception | None = None
        self._held = 0
        self._flush_asked = False
        self.commands_in = 0
        self.commands_out = 0
        self.messages_out = 0

    def push(self, cmd: Json) -> None:
        """Queue one command; send now if the rate allows, else schedule a flush."""
        with self._lock:
            self._raise_error()
            self.commands_in += 1
            kind, path = cmd["type"], cmd.get("path", "")
            if kind == "delete":
                prefix = path.rstrip("/") + "/"
                self._pending = {
                    k: c
                    for k, c in self._pending.items()
                    if not (k[1] == path or k[1].startswith(prefix))
                }
            key = (kind, path, cmd.get("property"))
            self._pending.pop(key, None)
            self._pending[key] = cmd
            if self._held:
                return
            self._send_or_schedule()

    def _send_or_schedule(self) -> None:
        """Send what is pending if the rate allows, else make sure a timer will."""
        with self._lock:
            if not self._pending:
                return
            now = self.clock()
            if now - self._last >= self.interval:
                self._flush_locked(now)
            elif self._timer is None:
                delay = self.interval - (now - self._last)
                self._timer = threading.Timer(delay, self._on_timer)
                self._timer.daemon = True
                self._timer.start()

    @contextlib.contextmanager
    def hold(self) -> Iterator[None]:
        """Queue (and coalesce) every command pushed inside, send them as one message at
        the end (now if the rate allows, else at the end of the interval)::

            with throttle.hold():
                throttle.push(a); throttle.push(b)   # one message [a, b]
        """
        with self._lock:
            self._held += 1
        try:
            yield
        finally:
            with self._lock:
                self._held -= 1
                if self._held == 0:
                    if self._flush_asked:
                        self._flush_asked = False
                        self._flush_locked(self.clock())
                    else:
                        self._send_or_schedule()

    def flush(self) -> None:
        """Send everything pending now (inside :meth:`hold`: when the hold ends)."""
        with self._lock:
            self._raise_error()
            if self._held:
                self._flush_asked = True
                return
            self._flush_locked(self.clock())

    @property
    def pending(self) -> int:
        """Number of commands waiting for the next message."""
        return len(self._pending)

    def close(self) -> None:
        """Flush and stop the timer."""
        self.flush()

    def _on_timer(self) -> None:
        with self._lock:
            self._timer = None
            if self._held:
                return  # the end of the hold sends (or schedules) what is pending
            try:
                self._flush_locked(self.clock())
            except Exception as exc:  # no caller in this thread: the next push/flush raises
                self._error = exc

    def _raise_error(self) -> None:
        """Re-raise (once) what a trailing flush in the timer thread raised."""
        if self._error is not None:
            exc, self._error = self._error, None
            raise exc

    def _flush_locked(self, now: float) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        if not self._pending:
            return
        cmds = list(self._pending.values())
        self._pending.clear()
        self._last = now
        self.transmit(cmds)
        self.messages_out += 1
        self.commands_out += len(cmds)


def widget_esm() -> str:
    """The widget's ES module: MeshCat's UMD viewer bundle, scoped, plus our front end.

    The bundle sees a local ``module``/``exports`` (and no AMD ``define``), so it exports
    the library into ``module.exports`` instead of a global and works the same in every
    front end (including ones that load require.js).
    """
    prelude = (
        "const module = { exports: {} };\n"
        "const exports = module.exports;\n"
        "const define = undefined;\n"
    )
    viewer = VIEWER_JS.read_text(encoding="utf-8")
    front_end = (_HERE / "meshcat_widget.js").read_text(encoding="utf-8")
    return prelude + viewer + "\nconst MeshCat = module.exports;\n" + front_end


class MeshcatWidget(anywidget.AnyWidget):
    """A live MeshCat viewer inside a Jupyter widget, fed over the kernel connection.

    Parameters
    ----------
    replay : callable, optional
        Returns the commands that rebuild the current scene; sent (to that view only)
        whenever a view of the widget appears, so re-displaying a cell or reloading the
        page shows the whole scene.
    max_rate : float
        Messages per second at most (see :class:`CommandThrottle`).
    height : int
        View height in pixels.
    """

    _esm = widget_esm()
    height = traitlets.Int(420).tag(sync=True)

    def __init__(
        self,
        replay: Callable[[], list[Json]] | None = None,
        max_rate: float = 30.0,
        height: int = 420,
        **kwargs: Any,
    ) -> None:
        super().__init__(height=height, **kwargs)
        self._replay = replay
        self.throttle = CommandThrottle(self._transmit, max_rate=max_rate)
        self.views_ready = 0
        self.on_msg(self._on_front_end_msg)

    def push(self, cmd: Json) -> None:
        """Queue one MeshCat command (throttled)."""
        self.throttle.push(cmd)

    def flush(self) -> None:
        """Send pending commands now."""
        self.throttle.flush()

    def hold(self) -> contextlib.AbstractContextManager[None]:
        """Send the commands pushed inside as one message (see :meth:`CommandThrottle.hold`)."""
        return self.throttle.hold()

    def _transmit(self, cmds: list[Json], view: str | None = None) -> None:
        content: Json = {"type": "meshcat", "n": len(cmds)}
        if view is not None:
            content["view"] = view
        self.send(content, buffers=[pack(c) for c in cmds])

    def _on_front_end_msg(self, _widget: Any, content: Json, _buffers: list) -> None:
        if not isinstance(content, dict) or content.get("type") != "ready":
            return
        self.views_ready += 1
        self.throttle.flush()
        if self._replay is not None:
            cmds = self._replay()
            if cmds:
                self._transmit(cmds, view=str(content.get("view", "")) or None)


# --------------------------------------------------------------------------- server
_SERVER_CODE = r"""
import os, sys, threading, time
parent = int(sys.argv[1])
def _watch_parent():
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(0)
threading.Thread(target=_watch_parent, daemon=True).start()
import tornado.web
_listen = tornado.web.Application.listen
def _listen_local(self, port, address="127.0.0.1", **kw):
    return _listen(self, port, address="127.0.0.1", **kw)
tornado.web.Application.listen = _listen_local
from meshcat.servers.zmqserver import ZMQWebSocketBridge
bridge = ZMQWebSocketBridge(host="127.0.0.1")
print("zmq_url=" + bridge.zmq_url, flush=True)
print("web_url=" + bridge.web_url, flush=True)
bridge.run()
"""


class MeshcatServer:
    """A meshcat server subprocess bound to 127.0.0.1 (use :func:`get_server`)."""

    def __init__(self, timeout: float = 20.0) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-c", _SERVER_CODE, str(os.getpid())],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            stdin=subprocess.DEVNULL,
            start_new_session=True,  # a notebook interrupt (SIGINT to the group) spares it
        )
        urls: dict[str, str] = {}
        deadline = time.monotonic() + timeout
        assert self.proc.stdout is not None
        while len(urls) < 2:
            line = self.proc.stdout.readline().decode("utf-8", "replace").strip()
            if not line and self.proc.poll() is not None:
                raise RuntimeError(f"meshcat server exited with code {self.proc.returncode}")
            if "=" in line:
                k, v = line.split("=", 1)
                urls[k] = v
            if time.monotonic() > deadline:
                self.close()
                raise RuntimeError("meshcat server did not report its URLs in time")
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]
        threading.Thread(target=self._drain, daemon=True).start()

    def _drain(self) -> None:
        stream = self.proc.stdout
        if stream is not None:
            for _ in iter(stream.readline, b""):
                pass

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def close(self) -> None:
        """Kill the server process and wait for it."""
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=10)


_SERVER: MeshcatServer | None = None
_SERVER_LOCK = threading.Lock()


def get_server() -> MeshcatServer:
    """The kernel's one meshcat server, started on first use (restarted if it died)."""
    global _SERVER
    with _SERVER_LOCK:
        if _SERVER is None or not _SERVER.alive:
            _SERVER = MeshcatServer()
        return _SERVER


def shutdown_server() -> None:
    """Stop the kernel's meshcat server, if any (also registered with ``atexit``)."""
    global _SERVER
    with _SERVER_LOCK:
        if _SERVER is not None:
            _SERVER.close()
            _SERVER = None


atexit.register(shutdown_server)


class ServerSink:
    """Send throttled MeshCat commands to the kernel's meshcat server over ZeroMQ."""

    def __init__(self, max_rate: float = 30.0, timeout_ms: int = 5000) -> None:
        import zmq

        self.server = get_server()
        self._socket = zmq.Context.instance().socket(zmq.REQ)
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.connect(self.server.zmq_url)
        self._timeout_ms = timeout_ms
        self.throttle = CommandThrottle(self._transmit, max_rate=max_rate)

    @property
    def web_url(self) -> str:
        return self.server.web_url

    def push(self, cmd: Json) -> None:
        self.throttle.push(cmd)

    def flush(self) -> None:
        self.throttle.flush()

    def hold(self) -> contextlib.AbstractContextManager[None]:
        return self.throttle.hold()

    def _transmit(self, cmds: list[Json]) -> None:
        for cmd in cmds:
            self._require_server()
            self._socket.send_multipart(
                [cmd["type"].encode(), cmd.get("path", "").encode(), pack(cmd)]
            )
            deadline = time.monotonic() + self._timeout_ms / 1000.0
            while not self._socket.poll(100):  # a server that exits fails at once
                self._require_server()
                if time.monotonic() > deadline:
                    raise RuntimeError("meshcat server did not answer")
            self._socket.recv()

    def _require_server(self) -> None:
        if not self.server.alive:
            raise RuntimeError("the meshcat server has exited (create the scene again)")

    def iframe_html(self, height: int = 420) -> str:
        """An iframe showing the server's viewer page (only reachable on this machine)."""
        return (
            f'<div style="height: {int(height)}px; width: 100%; resize: vertical; '
            f'overflow: hidden"><iframe src="{self.web_url}" style="width: 100%; '
            f'height: 100%; border: none"></iframe></div>'
        )

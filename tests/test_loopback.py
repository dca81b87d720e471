"""Every server the package starts listens on the loopback interface only.

Each server is started as the package starts it (the sweep's embedded Dask cluster, the
MeshCat server of the live views, JupyterLab with a kernel and Voila of the browser
session and benchmarks, the benchmarks' chromium), then the listening TCP sockets of
this process and all its descendants are read (psutil): none may be bound to a wildcard
address (``0.0.0.0`` / ``::``) or any other non-loopback one.
"""

from __future__ import annotations

import ipaddress
import json
import os
import time
import urllib.request

import psutil
import pytest

from ismpc_edu.bench.browser_session import CHROMIUM


def _listening() -> list[tuple[int, str, int]]:
    """(pid, address, port) of every listening TCP socket of this process tree."""
    me = psutil.Process()
    pids = {me.pid} | {p.pid for p in me.children(recursive=True)}
    return [(c.pid, c.laddr.ip, c.laddr.port)
            for c in psutil.net_connections(kind="tcp")
            if c.status == psutil.CONN_LISTEN and c.pid in pids]


def _assert_loopback_only(what: str, expect_some: bool = True) -> None:
    socks = _listening()
    if expect_some:
        assert socks, f"{what}: no listening socket found (is the check blind?)"
    wide = [s for s in socks if not ipaddress.ip_address(s[1].split("%")[0]).is_loopback]
    assert not wide, f"{what} listens beyond loopback: {wide}"


def test_the_check_sees_a_wildcard_socket():
    import socket

    s = socket.socket()
    s.bind(("0.0.0.0", 0))
    s.listen()
    try:
        with pytest.raises(AssertionError, match="beyond loopback"):
            _assert_loopback_only("a test socket")
    finally:
        s.close()


def test_embedded_dask_cluster_is_loopback_only():
    from distributed import Client

    from ismpc_edu.sweep.cluster import local_cluster

    cluster = local_cluster(1)
    try:
        with Client(cluster, set_as_default=False) as client:
            client.wait_for_workers(1, timeout=60)
            _assert_loopback_only("the embedded LocalCluster")
            (worker,) = client.scheduler_info()["workers"]
            assert worker.startswith("tcp://127.0.0.1:")
    finally:
        cluster.close()


def test_meshcat_server_is_loopback_only():
    from ismpc_edu.viz.meshcat_widget import MeshcatServer

    server = MeshcatServer()
    try:
        assert "127.0.0.1" in server.web_url and "127.0.0.1" in server.zmq_url
        _assert_loopback_only("the MeshCat server")
    finally:
        server.close()


@pytest.mark.parametrize("app", ["lab", "voila"])
def test_jupyter_servers_and_kernels_are_loopback_only(app, tmp_path):
    from ismpc_edu.bench.browser_session import jupyter_server

    root = tmp_path / "root"
    root.mkdir()
    with jupyter_server(root, app) as server:
        if app == "lab":  # a kernel too: its ZMQ ports
            req = urllib.request.Request(f"{server.url}/api/kernels?token={server.token}",
                                         data=b"{}", method="POST",
                                         headers={"Content-Type": "application/json"})
            with urllib.request.urlopen(req, timeout=60) as resp:
                assert json.loads(resp.read())["id"]
            server_pid = server.proc.pid
            deadline = time.monotonic() + 60
            while not any(pid != server_pid and pid != os.getpid()
                          for pid, _, _ in _listening()):  # the kernel's ZMQ ports
                assert time.monotonic() < deadline, "the kernel never listened"
                time.sleep(0.2)
        _assert_loopback_only(f"{app} (browser session / benchmarks)")


@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"no chromium at {CHROMIUM}")
def test_benchmark_browser_opens_no_port():
    """In a thread of its own: the session's browser fixture may already run Playwright's
    sync API (and its event loop) in the main thread."""
    import threading

    from ismpc_edu.bench.browser_session import chromium

    failures: list[BaseException] = []

    def body() -> None:
        try:
            with chromium() as browser:
                page = browser.new_page()
                page.set_content("<p>ok</p>")
                _assert_loopback_only("chromium (bench --browser)", expect_some=False)
                page.close()
        except BaseException as exc:  # re-raised in the test's thread
            failures.append(exc)

    worker = threading.Thread(target=body)
    worker.start()
    worker.join(timeout=120)
    assert not worker.is_alive(), "chromium did not close within 120 s"
    if failures:
        raise failures[0]

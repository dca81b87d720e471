"""The README's main command, `./dev lab`, starts JupyterLab on notebooks/."""

import json
import os
import signal
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_dev_lab_serves_the_notebooks():
    port = free_port()
    proc = subprocess.Popen(
        [str(ROOT / "dev"), "lab", "--no-browser", f"--port={port}",
         "--IdentityProvider.token=ismpc", "--ServerApp.open_browser=False"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    # the server's log as it comes (a thread): what it printed while starting and serving,
    # before this test stops it (stopping it can interrupt helpers, e.g. JupyterLab's
    # "npm prefix" probe, which then log a warning of the shutdown, not of the setup)
    import threading

    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(
        ln.decode(errors="replace").rstrip() for ln in proc.stdout), daemon=True)
    reader.start()
    try:
        names = None
        deadline = time.time() + 90
        while time.time() < deadline and proc.poll() is None:
            try:
                url = f"http://127.0.0.1:{port}/api/contents?token=ismpc"
                with urllib.request.urlopen(url, timeout=2) as r:
                    names = {c["name"] for c in json.load(r)["content"]}
                break
            except OSError:
                time.sleep(0.5)
        assert proc.poll() is None, "\n".join(lines[-40:])
        assert names is not None, "JupyterLab did not answer within 90 s"
        assert "04_zmp_restriction.ipynb" in names and "dashboards" in names
        # what the students' file browser lists: the notebooks, not their jupytext pairs
        assert not {n for n in names if n.endswith(".py")}, sorted(names)
        import ipaddress

        import psutil

        tree = psutil.Process(proc.pid)
        pids = {tree.pid} | {p.pid for p in tree.children(recursive=True)}
        socks = [c.laddr for c in psutil.net_connections(kind="tcp")
                 if c.status == psutil.CONN_LISTEN and c.pid in pids]
        assert socks and all(ipaddress.ip_address(a.ip).is_loopback for a in socks), socks
        time.sleep(1.0)  # the start-up log is complete once the contents answered
        served = list(lines)
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=30)
    # no warning from the way the course starts its tools (e.g. jupyter_server's
    # "ServerApp.token config is deprecated", notebook_shim)
    warnings = [ln for ln in served if "Warning" in ln or "[W " in ln]
    assert any("ServerApp" in ln for ln in served), served[-20:]  # the log was read
    assert not warnings, "\n".join(warnings)


def test_student_setups_leave_the_instructor_tools_out():
    """The JupyterHub line of notebook 00 installs the student's extras, not nbgrader's
    (``course``, ``all``); Binder configures its environment as ``./dev`` does (nbgrader's
    menus and server extensions off, no news pop-up, notebook_shim off)."""
    import re

    nb00 = (ROOT / "notebooks" / "00_start_here.py").read_text()
    hub = next(line for line in nb00.splitlines() if "JupyterHub |" in line)
    extras = re.search(r"pip install -e '\.\[([^\]]*)\]'", hub).group(1).split(",")
    assert "lab" in extras and not {"course", "all"} & set(extras), extras
    assert "configure-env" in (ROOT / "binder" / "postBuild").read_text()
    dev = (ROOT / "dev").read_text()
    for off in ("@jupyter/nbgrader", "apputils-extension:announcements",
                "validate_assignment", "formgrader", "notebook_shim"):
        assert off in dev[dev.index("quiet_extensions() {"):dev.index("offline_voila() {")], off

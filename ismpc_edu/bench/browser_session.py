"""A Jupyter server (JupyterLab or Voila) and Debian chromium, for benchmarks and tests.

Both the real-browser benchmark (:mod:`ismpc_edu.bench.browser`) and the browser tests
start the front ends the same way: the server on a free port of 127.0.0.1 with a random
token, in its own runtime/config directories, and chromium headless from
``/usr/bin/chromium`` through playwright (nothing is downloaded).
"""

from __future__ import annotations

import contextlib
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ismpc_edu.core.exceptions import ParameterError

CHROMIUM = "/usr/bin/chromium"
#: flags measured in shared/GUIDE.md (software WebGL works with these)
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]


def free_port() -> int:
    """A TCP port that was free a moment ago on 127.0.0.1."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@dataclass
class JupyterServer:
    """A running server: ``url`` (http://127.0.0.1:PORT), ``token``, ``root``, its log and
    its process (``proc``: e.g. to find its kernels, the server's children; it is
    terminated, then killed if need be, when :func:`jupyter_server` exits)."""

    url: str
    token: str
    root: Path
    log: Path
    app: str
    proc: subprocess.Popen | None = None

    def page(self, path: str) -> str:
        """URL of ``path`` (e.g. ``lab/tree/x.ipynb`` or ``voila/render/x.ipynb``)."""
        sep = "&" if "?" in path else "?"
        return f"{self.url}/{path}{sep}token={self.token}"

    def shutdown_kernels(self) -> None:
        """Stop every kernel of the server (REST API), so they load the machine no more."""
        import json

        req = urllib.request.Request(f"{self.url}/api/kernels?token={self.token}")
        with urllib.request.urlopen(req, timeout=10) as resp:
            kernels = json.loads(resp.read())
        for k in kernels:
            req = urllib.request.Request(f"{self.url}/api/kernels/{k['id']}?token={self.token}",
                                         method="DELETE")
            with contextlib.suppress(OSError):
                urllib.request.urlopen(req, timeout=10).close()


#: ismpc_edu's Voila templates (``voila/templates/ismpc-offline``) as a Jupyter data dir
TEMPLATES = Path(__file__).resolve().parents[1] / "share"


#: the servers :func:`jupyter_server` starts
APPS = ("lab", "voila")


def _server_command(app: str, root: Path, port: int, token: str) -> list[str]:
    if app == "lab":
        cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ServerApp.ip=127.0.0.1",
               f"--ServerApp.port={port}", "--ServerApp.port_retries=0",
               f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
               "--LabApp.news_url=", "--LabApp.extension_manager=readonly",
               "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"]
    elif app == "voila":
        # stand-alone Voila, as a lecturer runs it, with the offline template
        cmd = [sys.executable, "-m", "voila", str(root), "--no-browser", f"--port={port}",
               "--Voila.ip=127.0.0.1", "--Voila.port_retries=0", f"--token={token}",
               "--template=ismpc-offline"]
    else:
        raise ParameterError(f"app must be one of {APPS}, got {app!r}")
    if app == "lab" and hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
    return cmd


@contextlib.contextmanager
def jupyter_server(root: Path, app: str = "lab", env: dict[str, str | None] | None = None,
                   timeout: float = 90.0) -> Iterator[JupyterServer]:
    """Start JupyterLab (``app="lab"``) or Voila (``"voila"``) on ``root``; stop it after.

    Voila pages are ``voila/render/<notebook>``; its template is ``ismpc-offline`` (no
    CDN request; found through ``JUPYTER_PATH``).

    ``env`` is added to the server's (and so the kernels') environment, e.g.
    ``{"ISMPC_EDU_TEST": "1"}``; a value ``None`` removes the variable (e.g. to run the
    real dashboards, not the CI shortcut, from a test session that has it set).

    The server's own state (runtime, config, workspaces, log) goes to a folder beside
    ``root``: serve a copy, not the repository.
    """
    if app not in APPS:  # before anything is created beside root
        raise ParameterError(f"app must be one of {APPS}, got {app!r}")
    root = Path(root)
    work = root.parent / f".{root.name}-{app}-state"
    work.mkdir(parents=True, exist_ok=True)
    port, token = free_port(), secrets.token_hex(16)
    data_path = os.pathsep.join(p for p in (str(TEMPLATES), os.environ.get("JUPYTER_PATH"))
                                if p)
    full_env = dict(os.environ, JUPYTER_RUNTIME_DIR=str(work / "runtime"),
                    JUPYTERLAB_WORKSPACES_DIR=str(work / "workspaces"),
                    JUPYTER_CONFIG_DIR=str(work / "config"), JUPYTER_PATH=data_path)
    for key, value in (env or {}).items():
        if value is None:
            full_env.pop(key, None)
        else:
            full_env[key] = value
    log_path = work / "server.log"
    with open(log_path, "w") as log:
        proc = subprocess.Popen(_server_command(app, root, port, token), cwd=root,
                                env=full_env, stdout=log, stderr=subprocess.STDOUT)
        url = f"http://127.0.0.1:{port}"
        try:
            deadline = time.time() + timeout
            while True:
                try:
                    probe = "api/status" if app == "lab" else ""
                    with urllib.request.urlopen(f"{url}/{probe}?token={token}", timeout=2):
                        break
                except OSError:
                    if proc.poll() is not None or time.time() > deadline:
                        log.flush()
                        raise RuntimeError(f"{app} did not start:\n"
                                           + log_path.read_text()[-3000:]) from None
                    time.sleep(0.3)
            yield JupyterServer(url, token, root, log_path, app, proc)
        finally:
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()


@contextlib.contextmanager
def chromium() -> Iterator[Any]:
    """Debian chromium (headless) driven by playwright; yields the playwright Browser."""
    from playwright.sync_api import sync_playwright

    if not os.path.exists(CHROMIUM):
        raise RuntimeError(f"Debian chromium not found at {CHROMIUM} (apt-get install chromium)")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_FLAGS)
        try:
            yield browser
        finally:
            browser.close()


def _accept_dialogs(page: Any) -> None:
    """Accept any modal JupyterLab dialog in the way, printing what it said so that a
    later failure can be read against it. On a loaded machine JupyterLab can ask for the
    kernel ("Select Kernel", measured in the full suite) although the notebook names an
    installed one: the Python kernel is chosen, not the dialog's "No Kernel"."""
    dialogs = page.locator(".jp-Dialog")
    for _ in range(3):
        if dialogs.count() == 0:
            return
        text = " ".join(dialogs.first.inner_text().split())
        print(f"JupyterLab dialog accepted: {text[:200]!r}")
        choice = dialogs.first.locator("select")
        if choice.count():  # "Select Kernel": take the Python kernel, never "No Kernel"
            labels = choice.first.locator("option").all_inner_texts()
            python = [t for t in labels if t.strip().startswith("Python")]
            if python:
                choice.first.select_option(label=python[0])
        accept = dialogs.first.locator(".jp-Dialog-button.jp-mod-accept")
        if accept.count():
            accept.first.click()
        else:
            page.keyboard.press("Escape")
        page.wait_for_timeout(300)


def open_in_lab(page: Any, server: JupyterServer, notebook: str, workspace: str) -> None:
    """Open ``notebook`` (a path under the server's root) in a JupyterLab workspace of its
    own, reset (only this notebook open: a shared one would restore the tabs opened
    before), with the file browser open, as a fresh ``./dev lab`` shows it."""
    page.goto(server.page(f"lab/workspaces/{workspace}/tree/{notebook}?reset"),
              timeout=120_000)
    page.wait_for_selector(".jp-NotebookPanel .jp-Cell", timeout=90_000)
    if not page.locator(".jp-FileBrowser").first.is_visible():
        page.locator("[data-id='filebrowser']").first.click()
    page.locator(".jp-FileBrowser").first.wait_for(state="visible", timeout=30_000)


def run_all_cells(page: Any, timeout_ms: int = 180_000, tries: int = 4) -> None:
    """In an open JupyterLab notebook: wait for the kernel, Run > Run All Cells, and wait
    until the kernel is idle again. A click that did not start the run (the menu can be
    clicked before the notebook is wired to its kernel, or a modal dialog was in the way:
    it is accepted and printed) is retried."""
    page.wait_for_selector(".jp-NotebookPanel .jp-Cell", timeout=90_000)
    idle = page.locator(".jp-Notebook-ExecutionIndicator[data-status='idle']")
    for _ in range(180):  # 90 s: the kernel is up, or a dialog asks for it
        _accept_dialogs(page)
        if idle.count():
            break
        page.wait_for_timeout(500)
    idle.first.wait_for(timeout=10_000)
    started = ("() => Array.from(document.querySelectorAll('.jp-InputPrompt'))"
               ".some(e => /\\[(\\*|\\d+)\\]/.test(e.textContent))")
    for attempt in range(tries):
        try:
            _accept_dialogs(page)
            page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click(timeout=15_000)
            page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click(
                timeout=15_000)
            page.wait_for_function(started, timeout=10_000)
            break
        except Exception:  # noqa: BLE001 - not started: try again
            if attempt == tries - 1:
                raise
            page.keyboard.press("Escape")
    page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle']",
                           timeout=timeout_ms)

"""binder/configure_jupyter.py: the course's Jupyter settings, merged without loss."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "binder" / "configure_jupyter.py"


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True,
                          text=True, timeout=120)


def test_offline_page_drops_the_cdn_link_only(tmp_path):
    page = tmp_path / "page.html"
    page.write_text('<head>\n  <link rel="stylesheet" href="https://cdn.jsdelivr.net/x.css">'
                    '\n  <link rel="icon" href="static/favicon.ico">\n</head>')
    out = tmp_path / "out.html"
    assert _run("offline-page", str(page), str(out)).returncode == 0
    text = out.read_text()
    assert "cdn.jsdelivr.net" not in text and "favicon.ico" in text


def test_server_config_keeps_other_keys_hides_the_pairs_and_is_idempotent(tmp_path):
    notebooks = tmp_path / "nb"
    notebooks.mkdir()
    for stem in ("01_a", "02_b"):
        (notebooks / f"{stem}.ipynb").write_text("{}")
        (notebooks / f"{stem}.py").write_text("")
    (notebooks / "helper.py").write_text("")  # no notebook pair: stays listed
    cfg = tmp_path / "jupyter_server_config.json"
    cfg.write_text(json.dumps({"ServerApp": {"port": 9999}, "Other": {"x": 1}}))
    assert _run("server-config", str(cfg), str(notebooks)).returncode == 0
    first = cfg.read_text()
    data = json.loads(first)
    assert data["ServerApp"]["port"] == 9999 and data["Other"] == {"x": 1}
    assert data["ServerApp"]["tornado_settings"] == {"mathjax_url": None,
                                                     "mathjax_config": None}
    hidden = data["ContentsManager"]["hide_globs"]
    assert "01_a.py" in hidden and "02_b.py" in hidden and "helper.py" not in hidden
    assert "__pycache__" in hidden  # jupyter_server's own globs kept
    assert _run("server-config", str(cfg), str(notebooks)).returncode == 0
    assert cfg.read_text() == first


def test_bad_usage_is_exit_2():
    proc = _run("nonsense", "a", "b")
    assert proc.returncode == 2 and "usage" in proc.stderr

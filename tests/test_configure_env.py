"""``./dev configure-env PREFIX``: Voila's offline template and the server's MathJax setting.

Binder's ``postBuild`` (and ``./dev setup`` for ``.venv``) call it on an environment: it
copies ismpc_edu's ``ismpc-offline`` Voila template into the environment, derives
``ismpc_base_page.html`` from the environment's installed Voila ``base/page.html`` minus
its CDN link (Font Awesome from cdn.jsdelivr.net), makes ``ismpc-offline`` Voila's default
and sets ``mathjax_url = mathjax_config = null`` in the server's config (else Voila
inside JupyterLab loads MathJax 2 from a CDN). The script runs here for real on a
temporary prefix holding this environment's Voila base page and a link to its Python
(no ``bin/jupyter`` there: the extension switches, which only the environment's own
``jupyter`` can set, are skipped with ``|| true``, as the script says).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Voila's installed templates (the data files of the environment running the tests)
VOILA_TEMPLATES = Path(sys.prefix) / "share" / "jupyter" / "voila" / "templates"
URL_ATTR = re.compile(r"""(?:href|src)\s*=\s*["']?(?:https?:)?//""", re.I)


def _prefix(tmp_path: Path) -> Path:
    prefix = tmp_path / "env"
    (prefix / "bin").mkdir(parents=True)
    (prefix / "bin" / "python").symlink_to(sys.executable)
    base = prefix / "share" / "jupyter" / "voila" / "templates" / "base"
    base.parent.mkdir(parents=True)
    shutil.copytree(VOILA_TEMPLATES / "base", base)
    return prefix


def _configure(prefix: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(ROOT / "dev"), "configure-env", str(prefix)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120, check=True)


def _tree(prefix: Path) -> dict[str, bytes]:
    return {str(p.relative_to(prefix)): p.read_bytes()
            for p in sorted(prefix.rglob("*")) if p.is_file() and not p.is_symlink()}


def test_configure_env_writes_an_offline_voila_and_is_idempotent(tmp_path):
    prefix = _prefix(tmp_path)
    etc = prefix / "etc" / "jupyter"
    etc.mkdir(parents=True)
    # a server config the environment already has: merged into, not replaced
    (etc / "jupyter_server_config.json").write_text(json.dumps(
        {"ServerApp": {"tornado_settings": {"headers": {"X-Test": "1"}}, "open_browser": False}}))
    first = _configure(prefix)
    assert "warning" not in first.stderr, first.stderr

    tpl = prefix / "share" / "jupyter" / "voila" / "templates" / "ismpc-offline"
    shipped = ROOT / "ismpc_edu" / "share" / "voila" / "templates" / "ismpc-offline"
    for src in shipped.iterdir():
        assert (tpl / src.name).read_bytes() == src.read_bytes(), src.name
    # the generated frame: the installed base page without (only) its CDN link
    base = (VOILA_TEMPLATES / "base" / "page.html").read_text()
    page = (tpl / "ismpc_base_page.html").read_text()
    assert URL_ATTR.search(base), "Voila's base page has no CDN link to remove (changed?)"
    assert not URL_ATTR.search(page), [ln for ln in page.splitlines() if URL_ATTR.search(ln)]
    kept = [ln for ln in base.splitlines() if ln.strip() and not URL_ATTR.search(ln)]
    assert [ln for ln in page.splitlines() if ln.strip()] == kept
    assert "{% block" in page  # still a Voila template
    # the shipped page extends it, and nothing else the template serves names a URL
    # (index.html.j2 names the CDN links only to cut them out of Voila's index page)
    assert "ismpc_base_page.html" in (tpl / "page.html").read_text()
    for path in tpl.iterdir():
        for ln in path.read_text().splitlines():
            assert not URL_ATTR.search(ln) or "replace(" in ln, (path.name, ln)

    assert json.loads((etc / "voila.json").read_text()) == {
        "VoilaConfiguration": {"template": "ismpc-offline"}}
    server = json.loads((etc / "jupyter_server_config.json").read_text())["ServerApp"]
    assert server["tornado_settings"] == {"headers": {"X-Test": "1"}, "mathjax_url": None,
                                          "mathjax_config": None}
    assert server["open_browser"] is False
    # the file browser lists each notebook once: its jupytext pair hidden, the defaults kept
    hidden = json.loads((etc / "jupyter_server_config.json").read_text())[
        "ContentsManager"]["hide_globs"]
    assert {"__pycache__", "03_disturbances_robust_stability.py", "lip.py"} <= set(hidden)
    assert "03_disturbances_robust_stability.ipynb" not in hidden

    # a second run (Binder rebuild, ./dev setup again) changes no byte
    before = _tree(prefix)
    _configure(prefix)
    assert _tree(prefix) == before

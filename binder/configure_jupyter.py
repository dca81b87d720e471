"""The course's Jupyter and Voila configuration of an environment (``./dev setup`` for
``.venv``, ``./dev configure-env PREFIX`` for Binder's environment).

Run with the environment's own Python (it reads that environment's jupyter_server and
Voila); standard library only, so it also works on a prefix without ismpc_edu::

    PREFIX/bin/python binder/configure_jupyter.py offline-page PAGE_IN PAGE_OUT
    PREFIX/bin/python binder/configure_jupyter.py server-config CONFIG_JSON NOTEBOOKS_DIR
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

#: jupyter_server 2.x's own hidden globs, for an interpreter that cannot import it
SERVER_DEFAULT_HIDE_GLOBS = ["__pycache__", "*.pyc", "*.pyo", ".DS_Store", "*~"]


def offline_page(page_in: Path, page_out: Path) -> int:
    """Voila's installed ``base/page.html`` (the frame of its listing, error and 404 pages)
    without its CDN stylesheet link; the icons come with Voila's own bundles."""
    text = page_in.read_text()
    out, n = re.subn(r'\s*<link[^>]*cdn\.jsdelivr\.net[^>]*>', '', text)
    if n == 0:
        print(f"warning: no CDN link found in {page_in} (Voila changed?)", file=sys.stderr)
    page_out.write_text(out)
    return 0


def server_config(path: Path, notebooks: Path) -> int:
    """Merge the course's settings into the environment's ``jupyter_server_config.json``
    (only ServerApp's plain config file is read for settings; jupyter_server_config.d
    only enables extensions), keeping every other key.

    * ``mathjax_url = mathjax_config = null``: inside JupyterLab (``/voila/render/...``)
      Voila's front end loads MathJax 2 from a CDN unless these are null (as stand-alone
      Voila has them); then it typesets with the MathJax 3 bundled in voila.js.
    * ``ContentsManager.hide_globs``: the file browser lists each notebook once; the
      jupytext ``.py`` pairs (the sources in git) are hidden from listings (they still
      open by path, and jupytext still pairs them).
    """
    cfg = json.loads(path.read_text()) if path.exists() else {}
    cfg.setdefault("ServerApp", {}).setdefault("tornado_settings", {}).update(
        {"mathjax_url": None, "mathjax_config": None})
    try:
        from jupyter_server.services.contents.manager import ContentsManager

        defaults = list(ContentsManager.hide_globs.default())
    except ImportError:
        defaults = list(SERVER_DEFAULT_HIDE_GLOBS)
    pairs = sorted({p.with_suffix(".py").name for p in notebooks.rglob("*.ipynb")
                    if p.with_suffix(".py").is_file() and ".ipynb_checkpoints" not in p.parts})
    cfg.setdefault("ContentsManager", {})["hide_globs"] = defaults + pairs
    path.write_text(json.dumps(cfg, indent=2) + "\n")
    return 0


def main(argv: list[str]) -> int:
    commands = {"offline-page": offline_page, "server-config": server_config}
    if len(argv) != 3 or argv[0] not in commands:
        print(f"usage: configure_jupyter.py {{{'|'.join(commands)}}} PATH PATH",
              file=sys.stderr)
        return 2
    return commands[argv[0]](Path(argv[1]), Path(argv[2]))


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

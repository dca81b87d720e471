"""A static HTML site of the executed course notebooks, readable without a kernel.

``./dev site`` (or ``python -m ismpc_edu.course.site --out OUT``) executes every notebook of
``notebooks/`` with nbclient (``ISMPC_EDU_TEST=1`` shortens the runs, same code), and
writes with nbconvert (template ``ismpc-site``: the "lab" look, nothing from a CDN):

* ``OUT/NN_name.html`` per notebook, with its printed output and figures;
* the dashboards as they stood after the last cell: their widgets rendered to plain HTML
  from the stored widget state (figures as PNG images, sliders as their values, status
  text as it was);
* ``OUT/3d/NN_name-K.html`` for each live MeshCat view: the recorded scene as a
  self-contained MeshCat page (MeshCat's viewer inlined; works offline), linked from
  the notebook page where the live view was;
* ``OUT/index.html``: the notebooks in order, with their titles and 3D pages.

nbconvert is used rather than Jupyter Book 2 / MyST, which need node.js (not assumed on
a student's machine). The math is converted to MathML at build time
(:mod:`ismpc_edu.course.site_math`, latex2mathml): the browser draws it with no script, so it
reads from disk and on a phone (MathJax would come from a CDN).
"""

from __future__ import annotations

import base64
import html
import json
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
TEMPLATES = Path(__file__).resolve().parents[1] / "share" / "nbconvert" / "templates"
#: the OpenType math font shipped next to the pages (provenance: ismpc-site/ismpc-math.txt)
MATH_FONT = "ismpc-math.woff2"
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
MARKER = "ISMPC_SITE_3D:"

#: the cell appended to each notebook before it runs (removed from the page): render
#: every dashboard figure once more so its state holds the final image, and record every
#: live MeshCat view as a stand-alone page
EXPORT_CELL = """\
import json as _json
from ismpc_edu.course.site import export_live_views as _export
print({marker!r} + _json.dumps(_export({out!r}, {stem!r})))
"""


def export_live_views(out_dir: str, stem: str) -> dict[str, str]:
    """In a kernel: snapshot every dashboard figure; write every live MeshCat view to
    ``out_dir/stem-K.html``. Returns {widget model id: file name}."""
    from ismpc_edu.viz.meshcat_scene import LIVE_SCENES
    from ismpc_edu.widgets.dashboard import PANES

    for pane in list(PANES):
        pane.snapshot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pages: dict[str, str] = {}
    for k, scene in enumerate(sorted(LIVE_SCENES, key=id), start=1):
        name = f"{stem}-{k}.html"
        scene.save_html(out / name, title=f"{stem}: 3D view {k}")
        pages[scene.widget.model_id] = name
    return pages


@dataclass
class SitePage:
    """One notebook page: its file, title, 3D pages and execution time."""

    notebook: str
    html: str
    title: str
    pages_3d: list[str] = field(default_factory=list)
    seconds: float = 0.0


@dataclass
class SiteReport:
    """What :func:`build_site` wrote."""

    out_dir: Path
    pages: list[SitePage]
    #: formulas written as MathML, and the TeX of those latex2mathml could not convert
    math_converted: int = 0
    math_failed: list[str] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        return {"out_dir": str(self.out_dir), "math_converted": self.math_converted,
                "math_failed": self.math_failed,
                "pages": [{"notebook": p.notebook, "html": p.html, "3d": p.pages_3d,
                           "seconds": round(p.seconds, 1)} for p in self.pages]}


# ------------------------------------------------------------------ widgets -> HTML
def _buffer(entry: dict[str, Any], key: str) -> bytes | None:
    for buf in entry.get("buffers", []):
        if buf.get("path") == [key]:
            return base64.b64decode(buf["data"])
    return None


def _readout(state: dict[str, Any]) -> str:
    """A control's value as its readout shows it (its ``readout_format``, e.g. ".3f"),
    not the float behind it (0.017756718452012366)."""
    value = state.get("value")
    fmt = state.get("readout_format")
    if isinstance(value, float) and isinstance(fmt, str):
        try:
            return format(value, fmt)
        except ValueError:  # a d3 format Python does not know
            return f"{value:.4g}"
    return str(value)


def _widget_html(model_id: str, state: dict[str, Any], pages_3d: dict[str, str],
                 depth: int = 0) -> str:
    """Plain HTML for a widget and its children, from the stored widget state."""
    entry = state.get(model_id)
    if entry is None or depth > 30:
        return ""
    name = entry.get("model_name", "")
    st = entry.get("state", {})

    def child(ref: str) -> str:
        return _widget_html(ref.removeprefix("IPY_MODEL_"), state, pages_3d, depth + 1)

    desc = html.escape(str(st.get("description", "")))
    if name in ("VBoxModel", "HBoxModel", "BoxModel", "GridBoxModel", "AccordionModel",
                "TabModel"):
        direction = "row" if name == "HBoxModel" else "column"
        inner = "".join(child(c) for c in st.get("children", []))
        return (f"<div style='display:flex;flex-direction:{direction};flex-wrap:wrap;"
                f"gap:6px;align-items:flex-start'>{inner}</div>")
    if name in ("HTMLModel", "HTMLMathModel"):
        return f"<div>{st.get('value', '')}</div>"
    if name == "LabelModel":
        return f"<div>{html.escape(str(st.get('value', '')))}</div>"
    if name.endswith("SliderModel") or name.endswith("TextModel"):
        value = html.escape(_readout(st))
        return f"<div class='ismpc-control'>{desc} = <b>{value}</b></div>"
    if name in ("DropdownModel", "ToggleButtonsModel", "RadioButtonsModel", "SelectModel"):
        labels = st.get("_options_labels", [])
        idx = st.get("index")
        value = labels[idx] if isinstance(idx, int) and 0 <= idx < len(labels) else ""
        return f"<div class='ismpc-control'>{desc} <b>{html.escape(str(value))}</b></div>"
    if name == "CheckboxModel":
        mark = "&#9745;" if st.get("value") else "&#9744;"
        return f"<div class='ismpc-control'>{mark} {desc}</div>"
    if name == "ButtonModel":
        return f"<div><button disabled>{desc}</button></div>"
    if name in ("IntProgressModel", "FloatProgressModel"):
        return f"<div>{desc} {st.get('value')} / {st.get('max')}</div>"
    if name == "ImageModel":
        data = _buffer(entry, "value")
        if not data:
            return ""
        fmt = st.get("format", "png")
        b64 = base64.b64encode(data).decode()
        return f"<img alt='figure' src='data:image/{fmt};base64,{b64}' style='max-width:100%'>"
    if name == "MPLCanvasModel":
        url = st.get("_data_url") or ""
        if not url.startswith("data:image"):
            return "<div><i>(figure not rendered)</i></div>"
        return f"<img alt='figure' src='{url}' style='max-width:100%'>"
    if model_id in pages_3d:
        page = pages_3d[model_id]
        return (f"<div class='ismpc-3d'><a href='3d/{page}'>3D view (MeshCat): open the "
                f"recorded page</a><br><iframe src='3d/{page}' style='width:840px;max-width:100%;"
                f"height:420px;border:1px solid #ccc' loading='lazy'></iframe></div>")
    return ""


_SRCDOC = re.compile(r'<iframe([^>]*?)\ssrcdoc="([^"]*)"')


def _extract_recorded_pages(body: str, folder: Path, stem: str) -> tuple[str, list[str]]:
    """Move each recorded MeshCat page embedded as ``<iframe srcdoc>`` (finished runs,
    :func:`ismpc_edu.viz.meshcat_scene.iframe_srcdoc`) to ``folder/stem-run-K.html`` and
    point the iframe at it, with a link to open it alone."""
    names: list[str] = []

    def move(m: re.Match) -> str:
        name = f"{stem}-run-{len(names) + 1}.html"
        (folder / name).write_text(html.unescape(m.group(2)), encoding="utf-8")
        names.append(name)
        return (f"<a class='ismpc-3d-link' href='3d/{name}'>3D view (MeshCat): open the "
                f"recorded page</a><iframe{m.group(1)} src=\"3d/{name}\"")

    return _SRCDOC.sub(move, body), names


def _render_widget_outputs(nb: Any, pages_3d: dict[str, str]) -> None:
    """Replace each widget output by its HTML (from the state nbclient stored)."""
    state = nb.metadata.get("widgets", {}).get(WIDGET_STATE, {}).get("state", {})
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if WIDGET_VIEW not in data:
                continue
            model = data[WIDGET_VIEW].get("model_id", "")
            rendered = _widget_html(model, state, pages_3d)
            out["data"] = {"text/html": f"<div class='ismpc-dashboard'>{rendered}</div>"}
    nb.metadata.pop("widgets", None)


# ------------------------------------------------------------------ build
def _title(nb: Any, fallback: str) -> str:
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return fallback


def course_notebooks(folder: Path | None = None) -> list[Path]:
    """The course notebooks ``NN_*.ipynb`` in order."""
    folder = Path(folder or ROOT / "notebooks")
    return sorted(p for p in folder.glob("[0-9][0-9]_*.ipynb"))


def ipc_kernel_manager(folder: Path) -> type:
    """A kernel manager class whose kernels talk over Unix sockets in ``folder``.

    Over TCP (jupyter_client's default) every kernel ipykernel starts warns that it "is
    running over TCP without encryption"; the site's kernels are local, so they use IPC
    transport instead, and nbclient still starts and stops each one.
    """
    from jupyter_client.manager import AsyncKernelManager

    class IpcKernelManager(AsyncKernelManager):
        def __init__(self, **kwargs: Any) -> None:
            kwargs.setdefault("transport", "ipc")
            kwargs.setdefault("ip", str(Path(folder) / "kernel"))
            super().__init__(**kwargs)

    return IpcKernelManager


def build_site(out_dir: str | Path, notebooks: Sequence[str | Path] | None = None,
               test_mode: bool = False, timeout: int = 1200) -> SiteReport:
    """Execute the notebooks and write the static site to ``out_dir`` (see module doc).

    ``notebooks`` defaults to all of :func:`course_notebooks`; ``test_mode`` runs them
    with ``ISMPC_EDU_TEST=1``.
    """
    import nbformat
    from nbclient import NotebookClient

    from ismpc_edu.course.site_math import MathMLHTMLExporter

    out = Path(out_dir)
    (out / "3d").mkdir(parents=True, exist_ok=True)
    # the pages' math font (the template's @font-face: stretched delimiters, site_math)
    shutil.copy2(TEMPLATES / "ismpc-site" / MATH_FONT, out / MATH_FONT)
    paths = [Path(p) for p in (notebooks or course_notebooks())]
    exporter = MathMLHTMLExporter(template_name="ismpc-site",
                                  extra_template_basedirs=[str(TEMPLATES)])
    pages: list[SitePage] = []
    old_env = os.environ.get("ISMPC_EDU_TEST")
    if test_mode:
        os.environ["ISMPC_EDU_TEST"] = "1"
    try:
        with tempfile.TemporaryDirectory(prefix="ismpc-site-") as tmp:
            work = Path(tmp) / "notebooks"
            shutil.copytree(paths[0].parent, work,
                            ignore=shutil.ignore_patterns(".ipynb_checkpoints", "*.py"))
            for path in paths:
                t0 = time.perf_counter()
                nb = nbformat.read(work / path.name, as_version=4)
                stem = path.stem
                nb.cells.append(nbformat.v4.new_code_cell(
                    EXPORT_CELL.format(marker=MARKER, out=str(out / "3d"), stem=stem)))
                NotebookClient(nb, timeout=timeout, kernel_name="python3",
                               kernel_manager_class=ipc_kernel_manager(Path(tmp)),
                               resources={"metadata": {"path": str(work)}},
                               store_widget_state=True).execute()
                last = nb.cells.pop()
                pages_3d: dict[str, str] = {}
                for o in last.get("outputs", []):
                    text = o.get("text", "")
                    if MARKER in text:
                        pages_3d = json.loads(text.split(MARKER, 1)[1].strip())
                _render_widget_outputs(nb, pages_3d)
                title = _title(nb, stem)
                body, _ = exporter.from_notebook_node(
                    nb, resources={"metadata": {"name": title}})
                body, recorded = _extract_recorded_pages(body, out / "3d", stem)
                (out / f"{stem}.html").write_text(body, encoding="utf-8")
                pages.append(SitePage(path.name, f"{stem}.html", title,
                                      sorted([*pages_3d.values(), *recorded]),
                                      time.perf_counter() - t0))
    finally:
        if old_env is None:
            os.environ.pop("ISMPC_EDU_TEST", None)
        else:
            os.environ["ISMPC_EDU_TEST"] = old_env
    _write_index(out, pages, test_mode)
    return SiteReport(out, pages, exporter.math_log.converted, exporter.math_log.failed)


def _write_index(out: Path, pages: list[SitePage], test_mode: bool) -> None:
    rows = []
    for p in pages:
        extra = "".join(f" &middot; <a href='3d/{html.escape(q)}'>3D view {i}</a>"
                        for i, q in enumerate(p.pages_3d, start=1))
        rows.append(f"<li><a href='{html.escape(p.html)}'>{html.escape(p.title)}</a>"
                    f" <small>({html.escape(p.notebook)})</small>{extra}</li>")
    note = " (shortened runs: ISMPC_EDU_TEST=1)" if test_mode else ""
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>ismpc_edu: the course, readable without a kernel</title>
<style>body {{ font: 17px/1.5 sans-serif; max-width: 52em; margin: 2em auto;
padding: 0 1em; }} li {{ margin: .4em 0; }}</style></head>
<body><h1>ismpc_edu: robust IS-MPC, the course</h1>
<p>The executed notebooks{note}, with their figures and dashboards as they stood after
the last cell, and the 3D views as recorded MeshCat pages. Everything here works offline;
to move the sliders, run the notebooks (<code>./dev lab</code>).</p>
<ol>
{chr(10).join(rows)}
</ol></body></html>
"""
    (out / "index.html").write_text(page, encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m ismpc_edu.course.site",
                                description="static HTML site of the executed notebooks")
    p.add_argument("--out", default="site", help="output folder (default: site)")
    p.add_argument("--test-mode", action="store_true", help="ISMPC_EDU_TEST=1: short runs")
    p.add_argument("notebooks", nargs="*", help="default: notebooks/NN_*.ipynb")
    args = p.parse_args(argv)
    report = build_site(args.out, args.notebooks or None, test_mode=args.test_mode)
    json.dump(report.summary(), sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

"""The notebooks' math as MathML in the static course pages (no MathJax, no network).

nbconvert leaves TeX between ``$ ... $`` for MathJax, which would come from a CDN. Here
the markdown renderer converts each formula at build time with ``latex2mathml`` (pure
Python) into MathML, which browsers draw themselves (Chromium >= 109, Firefox, Safari:
also on a phone, and from ``file://`` without a script). A formula latex2mathml cannot
convert stays as its TeX source in ``<code class="tex">`` and is counted, so a build
reports it instead of failing.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from typing import Any

import jinja2
from nbconvert import HTMLExporter
from nbconvert.filters.markdown_mistune import IPythonRenderer, MarkdownWithMath


@dataclass
class MathLog:
    """What the conversion did over a build: formulas converted, and those left as TeX."""

    converted: int = 0
    failed: list[str] = field(default_factory=list)


def tex_to_mathml(tex: str, display: bool, log: MathLog | None = None) -> str:
    """MathML for the TeX formula ``tex`` (without delimiters).

    ``display`` chooses a block formula (``$$ ... $$``, environments) or an inline one.
    On a formula latex2mathml rejects, returns the escaped TeX in ``<code class="tex">``
    and records it in ``log``.
    """
    from latex2mathml.converter import convert

    try:
        out = convert(tex.strip(), display="block" if display else "inline")
    except Exception:  # noqa: BLE001 - any parser error: keep the source, readable
        if log is not None:
            log.failed.append(tex)
        return f'<code class="tex">{html.escape(tex)}</code>'
    if log is not None:
        log.converted += 1
    return out


class MathMLRenderer(IPythonRenderer):
    """nbconvert's markdown renderer with math written as MathML instead of TeX."""

    def __init__(self, *args: Any, math_log: MathLog | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.math_log = math_log

    def block_math(self, body: str) -> str:
        return tex_to_mathml(body, True, self.math_log)

    def inline_math(self, body: str) -> str:
        return tex_to_mathml(body, False, self.math_log)

    def latex_environment(self, name: str, body: str) -> str:
        return tex_to_mathml(f"\\begin{{{name}}}{body}\\end{{{name}}}", True, self.math_log)


class MathMLHTMLExporter(HTMLExporter):
    """``HTMLExporter`` whose ``markdown2html`` filter (markdown cells, ``text/markdown``
    outputs) renders math as MathML; counts in ``math_log``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.math_log = MathLog()

    @jinja2.pass_context
    def markdown2html(self, context: Any, source: str) -> str:
        cell = context.get("cell", {})
        path = context.get("resources", {}).get("metadata", {}).get("path", "")
        renderer = MathMLRenderer(
            escape=False, attachments=cell.get("attachments", {}),
            embed_images=self.embed_images, path=path,
            anchor_link_text=self.anchor_link_text,
            exclude_anchor_links=self.exclude_anchor_links, math_log=self.math_log,
            **self.lexer_options)
        return MarkdownWithMath(renderer=renderer).render(source)

"""The notebooks' math as MathML in the static course pages (no MathJax, no network).

nbconvert leaves TeX between ``$ ... $`` for MathJax, which would come from a CDN. Here
the markdown renderer converts each formula at build time with ``latex2mathml`` (pure
Python) into MathML, which browsers draw themselves (Chromium >= 109, Firefox, Safari:
also on a phone, and from ``file://`` without a script). A formula latex2mathml cannot
convert stays as its TeX source in ``<code class="tex">`` and is counted, so a build
reports it instead of failing.

Sized delimiters (``\\big( \\Big( \\bigg( \\Bigg(``, ``\\left( ... \\right)``) come out of
latex2mathml as ``<mo>`` with ``minsize``/``maxsize`` (the TeX sizes 1.2/1.623/2.047/
2.470 em) or ``stretchy``; a browser stretches them only with a font that has an OpenType
MATH table, which the pages ship (``ismpc-math.woff2``, see its ``ismpc-math.txt``). Two
faults of latex2mathml (3.81) are mended in :func:`mend_sized_delimiters`: a sized
delimiter named by a command (``\\Big\\{``, ``\\Big\\|``, ``\\Big\\langle``) is written as
the command's text (``\\{``), and ``\\big(`` without ``l``/``r`` carries no ``stretchy``
(unlike its ``\\bigl(``): made explicit, so it does not hang on the operator dictionary.
"""

from __future__ import annotations

import html
import re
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


#: what latex2mathml writes for a sized delimiter given by a command -> the character
SIZED_DELIMITERS = {
    "\\{": "{", "\\}": "}", "\\lbrace": "{", "\\rbrace": "}",
    "\\|": "\u2016", "\\Vert": "\u2016", "\\lVert": "\u2016", "\\rVert": "\u2016",
    "\\vert": "|", "\\lvert": "|", "\\rvert": "|",
    "\\langle": "\u27e8", "\\rangle": "\u27e9", "\\lfloor": "\u230a", "\\rfloor": "\u230b",
    "\\lceil": "\u2308", "\\rceil": "\u2309", ".": "",  # \Big. : no delimiter
}
_SIZED_MO = re.compile(
    r'<mo((?: [a-z]+="[^"]*")*) minsize="([^"]+)" maxsize="([^"]+)">([^<]*)</mo>')


def mend_sized_delimiters(mathml: str) -> str:
    """latex2mathml's ``\\big``-family ``<mo>`` made stretchy, with its character.

    ``<mo minsize="1.623em" maxsize="1.623em">\\{</mo>`` (from ``\\Big\\{``) becomes
    ``<mo stretchy="true" symmetric="true" minsize="1.623em" maxsize="1.623em">{</mo>``.
    """
    def fix(m: re.Match) -> str:
        attrs, lo, hi, text = m.groups()
        text = SIZED_DELIMITERS.get(text, text)
        if "stretchy=" not in attrs:
            attrs += ' stretchy="true" symmetric="true"'
        return f'<mo{attrs} minsize="{lo}" maxsize="{hi}">{html.escape(text)}</mo>'

    return _SIZED_MO.sub(fix, mathml)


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
    return mend_sized_delimiters(out)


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

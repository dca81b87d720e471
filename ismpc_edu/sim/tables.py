"""Plain HTML tables of results for the notebooks (no styling library, readable on a
projector)."""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any


def checks_html(checks: Sequence[Any]) -> str:
    """An HTML table of :func:`ismpc_edu.studies.paper_check.section_iv_checks` rows (agreeing
    rows green, the others red), readable on a projector."""
    head = ("<tr><th>quantity</th><th>paper</th><th>ismpc_edu</th><th>agrees</th>"
            "<th>note</th></tr>")
    body = []
    for c in checks:
        colour = "#d9f2d9" if c.agrees else "#f9d6d5"
        body.append(
            f"<tr style='background:{colour}'><td>{html.escape(c.what)}</td>"
            f"<td>{html.escape(c.paper)}</td><td>{html.escape(c.ours)}</td>"
            f"<td><b>{'yes' if c.agrees else 'NO'}</b></td><td>{html.escape(c.note)}</td></tr>")
    return ("<table style='font-size:15px;border-collapse:collapse' border='1' "
            "cellpadding='5'>" + head + "".join(body) + "</table>")


def rows_html(rows: Sequence[dict[str, Any]], float_fmt: str = "{:.4g}") -> str:
    """A plain HTML table of dict rows (e.g. :meth:`SweepResult.table`)."""
    if not rows:
        return "<p>(no rows)</p>"
    keys = list(rows[0])
    head = "".join(f"<th>{html.escape(str(k))}</th>" for k in keys)

    def cell(v: Any) -> str:
        if isinstance(v, float):
            return float_fmt.format(v)
        return html.escape(str(v))

    body = "".join("<tr>" + "".join(f"<td>{cell(r.get(k))}</td>" for k in keys) + "</tr>"
                   for r in rows)
    return ("<table style='font-size:15px;border-collapse:collapse' border='1' "
            f"cellpadding='4'><tr>{head}</tr>{body}</table>")


def details_html(summary: str, body: str) -> str:
    """``body`` (HTML) in a collapsed ``<details>`` block titled ``summary``: the full
    data behind a short table, one click away (JupyterLab, Voila and the static site all
    render it; it needs no kernel to open)."""
    return (f"<details><summary><b>{html.escape(summary)}</b></summary>"
            f"<div style='max-height:420px;overflow:auto'>{body}</div></details>")


def dict_html(data: dict[str, Any], float_fmt: str = "{:.4g}") -> str:
    """A two-column HTML table of a (possibly nested) dict: nested keys are joined with
    dots (``infeasibility.first_time``), floats written with ``float_fmt``; for the
    summaries a notebook would otherwise print as a nested dict."""
    flat: list[tuple[str, Any]] = []

    def walk(prefix: str, value: Any) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{prefix}.{k}" if prefix else str(k), v)
        else:
            flat.append((prefix, value))

    walk("", data)

    def cell(v: Any) -> str:
        if isinstance(v, float):
            return float_fmt.format(v)
        return html.escape(str(v))

    body = "".join(f"<tr><td>{html.escape(k)}</td><td>{cell(v)}</td></tr>" for k, v in flat)
    return ("<table style='font-size:15px;border-collapse:collapse' border='1' "
            f"cellpadding='4'>{body}</table>")

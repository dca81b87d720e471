"""The static course site (``./dev site``): built for a reduced set of notebooks in
TEST_MODE (same code, shortened runs), then checked page by page.

* every notebook given has its page, linked from ``index.html`` with its title;
* the dashboard of notebook 04 is there as HTML: its figure as an image with all four
  panels drawn, its slider values and status text as they stood;
* every live MeshCat view (notebook 04) and every recorded run embedded in a page
  (notebook 07's DART runs) became a page under ``3d/`` that is linked and is a
  self-contained MeshCat page (viewer inlined, the scene's commands embedded);
* the math is MathML, written at build time (no MathJax, no script): every formula of the
  notebooks converted, no TeX delimiter left in any markdown cell, Eq. (22)'s fractions
  there as ``<mfrac>``; in chromium the fraction is laid out (numerator above denominator);
* sized delimiters: ``\\Big(`` of Eq. (22) is a stretchy ``<mo>`` of TeX's size 1.623 em,
  and in chromium, with the math font the pages ship, it is drawn taller than the plain
  parenthesis of "(22)" (without a font with a MATH table both are 1 em);
* nothing is fetched from outside: no ``src``/``href`` to http(s) in any page but plain
  links in the text (and in chromium, when installed, every request stays on file://).
"""

from __future__ import annotations

import base64
import io
import re
from pathlib import Path

import numpy as np
import pytest

from ismpc_edu.course.site import build_site, course_notebooks

ROOT = Path(__file__).resolve().parents[1]
#: a live MeshCat view (04) and recorded DART runs (07)
NOTEBOOKS = ["04_zmp_restriction.ipynb", "07_nao_dart_push.ipynb"]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    report = build_site(out, [ROOT / "notebooks" / n for n in NOTEBOOKS], test_mode=True)
    return out, report


def test_course_notebooks_are_the_numbered_ones():
    names = [p.name for p in course_notebooks()]
    assert names == sorted(names) and len(names) >= 10 and "09_exercises.ipynb" in names
    assert all(re.match(r"\d\d_", n) for n in names)


def test_every_page_and_3d_page_is_there_and_linked(site):
    out, report = site
    index = (out / "index.html").read_text()
    assert [p.notebook for p in report.pages] == NOTEBOOKS
    for page in report.pages:
        body = (out / page.html).read_text()
        assert f"href='{page.html}'" in index and page.title.split("·")[-1].strip() in index
        assert page.title in body
        for p3 in page.pages_3d:
            assert f"3d/{p3}" in body and f"3d/{p3}" in index
            html3d = (out / "3d" / p3).read_text()
            # MeshCat's viewer inlined and the recorded scene embedded: readable offline
            assert "MeshCat.Viewer" in html3d and "handle_command" in html3d
            assert len(html3d) > 100_000
    by_name = {p.notebook: p for p in report.pages}
    assert by_name["04_zmp_restriction.ipynb"].pages_3d == ["04_zmp_restriction-1.html"]
    # the DART runs of 07, recorded and embedded in the notebook, moved to their own page
    assert any("-run-" in q for q in by_name["07_nao_dart_push.ipynb"].pages_3d)
    assert sorted(q.name for q in (out / "3d").iterdir()) == sorted(
        q for p in report.pages for q in p.pages_3d)


def test_dashboard_rendered_as_it_stood(site):
    out, _ = site
    body = (out / "04_zmp_restriction.html").read_text()
    dash = body[body.index("ismpc-dashboard"):]
    assert "Δmax [m/s²] = <b>" in dash and "r_min (Eq. 22" in dash
    # the controls read as their readouts do (r: 3 decimals), not as raw floats
    # no leading [^<>]*: on the page's long base64 runs it made this search quadratic
    values = re.findall(r" = <b>([^<]*)</b>", dash)
    assert values and not [v for v in values if re.fullmatch(r"-?\d+\.\d{5,}", v)], values
    assert re.search(r"r \[m/s\] = <b>\d\.\d{3}</b>", dash), values
    # (24) and the guarantee agree: both green or both red (the same beta judges both)
    line24 = re.search(r"\(24\)</b>: <span style=.color:(#[0-9a-f]+).>", dash)
    holds = re.search(r"guarantee of Prop\. \d</b>: <span style=.color:(#[0-9a-f]+).>", dash)
    assert line24 and holds and line24.group(1) == holds.group(1)
    assert "application/vnd.jupyter.widget-view+json" not in body  # no widget left behind
    m = re.search(r"src=['\"]data:image/png;base64,([A-Za-z0-9+/=]+)['\"]", dash)
    assert m, "the dashboard figure is not in the page"
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(base64.b64decode(m.group(1)))).convert("L"))
    h, w = img.shape
    ink = [int((img[i * h // 2:(i + 1) * h // 2, j * w // 2:(j + 1) * w // 2] < 200).sum())
           for i in (0, 1) for j in (0, 1)]
    assert min(ink) > 2000, f"a panel of the figure is blank: {ink}"


_MD_CELL = re.compile(r'<div class="jp-Cell jp-MarkdownCell.*?(?=<div class="jp-Cell |</main>)',
                      re.S)


def test_math_is_mathml(site):
    out, report = site
    assert report.math_failed == []
    body = (out / "04_zmp_restriction.html").read_text()
    cells = _MD_CELL.findall(body)
    assert len(cells) >= 5
    tex_left = [c for c in cells
                if re.search(r"\$|\\\(|\\\[|\\(frac|eta|Delta|le)\b", c)]
    assert not tex_left, f"TeX left in a markdown cell: {tex_left[0][:300]}"
    # Eq. (22), a display formula: (1/(delta(1 - e^{-eta T_c}))) (Delta^max e^{eta delta}/eta^2
    # + mu^max) <= r <= d/(2 T_c)
    eq22 = next(m for m in re.findall(r'<math [^>]*display="block".*?</math>', body, re.S)
                if "<mn>22</mn>" in m)
    assert eq22.count("<mfrac>") == 3 and eq22.count("≤") == 2  # three fractions, two <=
    assert not re.findall(r"<script[^>]*\bsrc=", body), "a script is loaded (MathJax?)"


def test_every_formula_of_the_course_converts():
    """Without executing: each notebook's markdown rendered as the site renders it."""
    import nbformat
    from nbconvert.filters.markdown_mistune import MarkdownWithMath

    from ismpc_edu.course.site_math import MathLog, MathMLRenderer

    log = MathLog()
    for path in course_notebooks():
        for cell in nbformat.read(path, as_version=4).cells:
            if cell.cell_type == "markdown":
                out = MarkdownWithMath(renderer=MathMLRenderer(escape=False, math_log=log)
                                       ).render(cell.source)
                assert "$" not in out, f"{path.name}: TeX left in {out[:300]}"
    assert log.failed == [], log.failed[:3]
    assert log.converted > 250  # 294 formulas in notebooks 00-09 (after main of 04:20 UTC)


def test_big_delimiters_are_sized():
    """Eq. (22) of notebook 04 as the site converts it: its ``\\Big(``/``\\Big)`` pair is a
    stretchy ``<mo>`` of TeX's ``\\Big`` size; a delimiter given by a command (``\\Bigg\\{``)
    keeps its character (latex2mathml writes ``\\{``)."""
    import nbformat

    from ismpc_edu.course.site_math import tex_to_mathml

    nb = nbformat.read(ROOT / "notebooks" / "04_zmp_restriction.ipynb", as_version=4)
    source = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    eq22 = next(m for m in re.findall(r"\$\$(.*?)\$\$", source, re.S) if "(22)" in m)
    assert "\\Big(" in eq22 and "\\Big)" in eq22
    out = tex_to_mathml(eq22, True)
    sized = re.findall(r"<mo ([^>]*)>([^<]*)</mo>", out)
    big = [(a, t) for a, t in sized if 'minsize="1.623em"' in a]
    assert [t for _, t in big] == ["(", ")"], sized
    assert all('stretchy="true"' in a and 'maxsize="1.623em"' in a for a, _ in big), big
    braces = tex_to_mathml(r"\Bigg\{ x \Bigg\} + \big\| y \big\| + \Big\langle z \Big\rangle",
                           False)
    chars = [t for a, t in re.findall(r"<mo ([^>]*)>([^<]*)</mo>", braces) if "minsize" in a]
    assert chars == ["{", "}", "\u2016", "\u2016", "\u27e8", "\u27e9"], braces


def test_nothing_is_fetched_from_outside(site):
    out, report = site
    for path in [out / "index.html", *(out / p.html for p in report.pages)]:
        text = path.read_text()
        fetched = re.findall(r"<(?:script|link|img|iframe)[^>]+(?:src|href)=['\"](https?:[^'\"]+)",
                             text)
        assert not fetched, f"{path.name} fetches {fetched[:3]}"


@pytest.mark.browser
def test_pages_open_offline_in_chromium(site, request):
    from browser_support import CHROMIUM

    if not Path(CHROMIUM).exists():
        pytest.skip(f"Debian chromium not installed at {CHROMIUM}")
    browser = request.getfixturevalue("browser")
    out, _ = site
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    urls: list[str] = []
    page.on("request", lambda r: urls.append(r.url))
    page.goto((out / "04_zmp_restriction.html").as_uri())
    page.wait_for_timeout(1500)
    frames = page.locator(".ismpc-3d iframe")
    assert frames.count() == 1
    frames.first.scroll_into_view_if_needed()
    page.wait_for_timeout(2000)
    canvases = page.frames[-1].locator("canvas").count()
    # MathML laid out by the browser: Eq. (22)'s first fraction, 1 over delta(...)
    frac = page.evaluate(
        "() => { const f = document.querySelector('math[display=block] mfrac');"
        " const [n, d] = Array.from(f.children).map(e => e.getBoundingClientRect());"
        " return [n.bottom, d.top, n.height]; }")
    # Eq. (22)'s \Big( (stretched by the shipped math font) against its plain "(22)"
    big, plain, font = page.evaluate(
        "async () => { await document.fonts.ready;"
        " const m = [...document.querySelectorAll('math[display=block]')]"
        "   .find(e => e.querySelector('mo[minsize]') && e.textContent.includes('22'));"
        " const h = o => o.getBoundingClientRect().height;"
        " const plain = [...m.querySelectorAll('mo')].filter(o => o.textContent === '('"
        "   && !o.hasAttribute('minsize') && !o.closest('mfrac'));"
        " return [h(m.querySelector('mo[minsize]')), plain.map(h),"
        "   document.fonts.check('16px \"ISMPC Math Termes Subset\"')]; }")
    page.close()
    assert font and plain, (font, plain)
    assert big > 1.4 * max(plain), f"\\Big( not stretched: {big} px against {plain}"
    assert frac[0] <= frac[1] + 1 and frac[2] > 5, f"the fraction is not stacked: {frac}"
    assert canvases >= 1  # the recorded MeshCat page drew its WebGL canvas
    assert all(u.startswith(("file:", "data:", "blob:", "about:")) for u in urls), \
        [u for u in urls if not u.startswith(("file:", "data:", "blob:"))][:5]


def test_site_kernels_start_without_a_warning(tmp_path, capfd):
    """The site's kernels run over IPC: ipykernel's "Kernel is running over TCP without
    encryption" warning (once per notebook over TCP) is not printed."""
    import nbformat

    src = tmp_path / "nbs"
    src.mkdir()
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# A page"),
                                         nbformat.v4.new_code_cell("print(6 * 7)")])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nbformat.write(nb, src / "01_page.ipynb")
    report = build_site(tmp_path / "out", [src / "01_page.ipynb"], test_mode=True)
    err = capfd.readouterr().err
    assert [p.html for p in report.pages] == ["01_page.html"]
    assert "42" in (tmp_path / "out" / "01_page.html").read_text()
    assert "without encryption" not in err and "WARNING" not in err, err[-2000:]

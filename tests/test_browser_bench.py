"""The browser benchmark's set-up (no browser, nothing timed): its command line, and that
the DART dashboards it drives have the parts it times, named as it names them."""

from __future__ import annotations

import ast
import re

import ipywidgets as widgets
import pytest

from ismpc_edu.bench import browser as browser_bench
from ismpc_edu.core.exceptions import ParameterError


def test_unknown_dashboard_is_refused_before_anything_starts():
    with pytest.raises(ParameterError, match=r"dashboards must be among .*dart_push"):
        browser_bench.main(["--dashboards", "dart_push,nope", "--modes", "canvas"])
    with pytest.raises(ParameterError, match="modes must be among"):
        browser_bench.main(["--dashboards", "dart_push", "--modes", "svg"])


def test_bench_notebook_of_a_dart_dashboard():
    """The generated cell is Python (after its magic), builds the dashboard named in
    DASHBOARDS and runs one comparison before the measurement."""
    for name in browser_bench.DART:
        nb = browser_bench._notebook(*browser_bench.DASHBOARDS[name],
                                     setup=browser_bench.DART_SETUP)
        code = nb.cells[0].source
        assert code.startswith("%matplotlib widget\n")
        tree = ast.parse(code.split("\n", 1)[1])
        assert "DartComparison(" in code and code.rstrip().endswith("dash.widget")
        assert [n for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "run"]


def test_dart_dashboard_has_what_the_bench_times():
    """Each slider the bench presses changes the Props. 1-2 status within four presses (a
    press is timed by that change), w_m (only released) does not change it, and the parts
    DART_SETUP marks exist."""
    from ismpc_edu.widgets.dart_dashboard import DartComparison

    dash = DartComparison("push", duration=2.0, show_3d=False)
    for attr in re.findall(r'"(\w+)"', browser_bench.DART_SETUP.split("\n")[1]):
        assert isinstance(getattr(dash, attr), widgets.HTML), attr
    pressed, released = browser_bench.DART["dart_push"]
    assert set(pressed) <= set(released) and "w_m" in released and "w_m" not in pressed
    for name in released:
        assert isinstance(getattr(dash, name), widgets.FloatSlider), name
    dash.auto.value = False  # no DART run: only the status is looked at
    before = dash.bounds.value
    dash.w_m.value = dash.w_m.value + 4 * dash.w_m.step
    assert dash.bounds.value == before
    changed = {}
    for name in pressed:
        s = getattr(dash, name)
        v0, seen = s.value, []
        for k in range(1, 5):  # the bench's presses: four to the right, four back
            shown = dash.bounds.value
            s.value = v0 + k * s.step
            seen.append(dash.bounds.value != shown)
        s.value = v0
        changed[name] = seen
    assert all(any(v) for v in changed.values()), changed

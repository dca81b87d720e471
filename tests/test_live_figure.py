"""The dashboards' live figure (ismpc_edu.viz.live_figure): what the kernel sends.

The browser side (live_figure.js) is exercised by tests/test_browser_lab.py and
tests/test_browser_layout.py; here: that the lines arrive where Agg puts them, in canvas
pixels, and that the pane sends the background only when it changed.
"""

from __future__ import annotations

import ipywidgets as widgets
import matplotlib
import numpy as np
import pytest

from ismpc_edu.viz.live_figure import LiveFigure, line_frame
from ismpc_edu.widgets import dashboard as base
from ismpc_edu.widgets.dashboard import FigurePane, new_figure, set_limits


@pytest.fixture
def figure():
    fig, axes = new_figure((4.0, 3.0), 1, 2)
    a, b = axes[0]
    a.set_xlim(0.0, 2.0)
    a.set_ylim(-1.0, 1.0)
    line, = a.plot([0.0, 1.0, np.nan, 2.0], [-1.0, 1.0, 0.0, 0.0], color="#d62728", lw=2,
                   ls="--", label="zmp")
    vline = a.axvline(1.0, color="k")
    dots, = b.plot([0.5], [0.5], "o", ms=12, mec="k", color="#2ca02c")
    hidden, = b.plot([0.0, 1.0], [0.0, 1.0])
    hidden.set_visible(False)
    a.legend(loc="upper left")
    return fig, a, b, [line, vline, dots, hidden]


def _frame(fig, lines):
    coords, styles = line_frame(lines, fig)
    xy = np.frombuffer(coords, dtype=np.float32).reshape(-1, 2)
    return [xy[s["o"]:s["o"] + s["n"]] for s in styles], styles


def test_lines_arrive_in_canvas_pixels_where_agg_draws_them(figure):
    fig, a, _b, lines = figure
    arrays, styles = _frame(fig, lines)
    box, h = a.bbox, fig.bbox.height  # display pixels, origin bottom-left
    line = arrays[0]
    # (0, -1) is the bottom-left corner of the axes, (1, 1) the top at mid-width; the
    # canvas has its origin top-left
    np.testing.assert_allclose(line[0], [box.x0, h - box.y0], atol=1e-3)
    np.testing.assert_allclose(line[1], [(box.x0 + box.x1) / 2, h - box.y1], atol=1e-3)
    assert np.isnan(line[2]).all()  # the gap stays a gap
    # an axvline spans the whole height of its axes (axes coordinates in y)
    np.testing.assert_allclose(sorted(arrays[1][:, 1]), [h - box.y1, h - box.y0], atol=1e-3)
    # points -> pixels at the figure's dpi; dashes scaled with the line width
    px = fig.dpi / 72
    assert styles[0]["lw"] == pytest.approx(2 * px)
    assert styles[0]["dash"] == pytest.approx([v * px for v in lines[0]._dash_pattern[1]])
    assert styles[0]["c"] == "rgba(214,39,40,1.000)"
    assert styles[0]["clip"] == pytest.approx([box.x0, h - box.y1, box.width, box.height])
    # a marker-only line: no stroke, a filled circle with a black edge
    assert styles[2]["c"] is None and styles[2]["m"] == "o"
    assert styles[2]["ms"] == pytest.approx(12 * px)
    assert styles[2]["mec"] == "rgba(0,0,0,1.000)"
    assert styles[3]["n"] == 0  # invisible: nothing sent


def test_the_background_is_sent_only_when_it_changes(figure, monkeypatch):
    monkeypatch.setattr(base, "FIGURE_MODE", "canvas")
    fig, a, _b, lines = figure
    pane = FigurePane(fig, lines[:3], legends=True)
    live = pane.live
    assert isinstance(live, LiveFigure)
    pane.redraw()
    bg_id, png = live.background_id, live.background
    assert png.startswith(b"\x89PNG") and live.frame == 1
    # the legend's rectangle, for the view to put back over the lines
    leg = a.get_legend().get_window_extent()
    assert live.legends == [pytest.approx([leg.x0, fig.bbox.height - leg.y1, leg.width,
                                           leg.height])]
    lines[0].set_ydata([0.5, -0.5, 0.0, 0.5])
    pane.redraw()
    assert live.frame == 2 and live.background_id == bg_id  # lines only
    assert live.line_arrays()[0][0, 1] < fig.bbox.height - a.bbox.y0  # moved up
    set_limits(pane, a, ylim=(-2.0, 2.0))
    pane.redraw()
    assert live.background_id == bg_id + 1 and live.background != png
    assert pane.full_renders == 2 and pane.renders == 3
    # the moving lines are not in the background (drawn by the browser on top of it)
    full = pane.pixels()
    assert np.any(full != pane._background)


def test_other_moving_artists_are_drawn_into_the_background(monkeypatch):
    monkeypatch.setattr(base, "FIGURE_MODE", "canvas")
    fig, axes = new_figure((3.0, 3.0))
    sc = axes[0, 0].scatter([0.0], [0.0])
    line, = axes[0, 0].plot([0, 1], [0, 1])
    pane = FigurePane(fig, [sc, line])
    assert pane.animated == [line]
    pane.redraw()
    pane.redraw()
    assert pane.full_renders == 2  # the scatter moves with the background


def test_snapshot_shows_a_plain_image_for_the_static_export(figure, monkeypatch):
    """Outside a live kernel (course site, nbconvert) no canvas is drawn: the pane's
    static image holds the whole figure, lines included, and is the one shown."""
    monkeypatch.setattr(base, "FIGURE_MODE", "canvas")
    fig, _a, _b, lines = figure
    pane = FigurePane(fig, lines[:3])
    pane.redraw()
    assert pane.static_image.layout.display == "none" and not pane.static_image.value
    pane.snapshot()
    import io

    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(pane.static_image.value)).convert("RGB"))
    assert img.shape[:2] == (int(fig.bbox.height), int(fig.bbox.width))
    red = (img[..., 0] > 180) & (img[..., 1] < 90) & (img[..., 2] < 90)
    assert red.sum() > 50  # the dashed red line is in the image
    assert pane.static_image.layout.display is None
    assert pane.live.layout.display == "none"
    assert isinstance(pane.widget, widgets.VBox)


def test_modes(monkeypatch):
    from ismpc_edu.core.exceptions import ParameterError

    monkeypatch.setattr(base, "FIGURE_MODE", "ipympl")
    assert matplotlib.get_backend().lower() == "agg"
    assert base.figure_mode() == "image"  # no ipympl backend here
    fig, _ = new_figure((2.0, 2.0))
    assert isinstance(FigurePane(fig).widget, widgets.Image)
    monkeypatch.setattr(base, "FIGURE_MODE", "svg")
    with pytest.raises(ParameterError, match="FIGURE_MODE"):
        base.figure_mode()


def test_a_hidpi_view_gets_a_sharper_background_and_an_empty_view_a_frame(monkeypatch):
    """The view's messages (as the comm delivers them): "need-frame" from a view that
    found nothing drawn, "pixel-ratio" from a HiDPI screen."""
    import io

    from PIL import Image

    monkeypatch.setattr(base, "FIGURE_MODE", "canvas")
    fig, axes = new_figure((4.0, 3.0))
    line, = axes[0, 0].plot([0, 1], [0, 1])
    pane = FigurePane(fig, [line])
    live = pane.live
    live._handle_custom_msg({"type": "need-frame"}, [])
    assert live.frame == 1 and live.background_id == 1
    w, h = Image.open(io.BytesIO(live.background)).size
    assert (w, h) == (live.width, live.height)
    coords = live.coords
    live._handle_custom_msg({"type": "pixel-ratio", "value": 2.0}, [])
    assert live.pixel_ratio == 2.0 and live.background_id == 2
    assert Image.open(io.BytesIO(live.background)).size == (2 * w, 2 * h)
    assert live.coords == coords  # the lines stay in CSS pixels
    assert fig.dpi == base.DPI and fig.canvas is pane.fig.canvas

"""A live figure that sends data, not images: matplotlib background + moving lines.

:class:`LiveFigure` (an anywidget, drawn by ``live_figure.js`` on an HTML canvas) shows a
matplotlib figure whose static part -- axes, ticks, labels, legends, static lines -- is
rendered once with Agg and sent as a PNG (again only when an axis limit changes), while
the artists that move (``Line2D`` objects, including ``axvline``/``axhline``) are sent on
every update as their vertices in canvas pixels (float32) with their style: colour,
width, dashes, marker, clip box. The browser draws a few polylines from arrays instead of
decoding and re-encoding an 840 x 560 image per update (what ipympl's blitting costs:
measured side by side by ``ismpc-edu bench --browser``).

:func:`line_frame` converts the lines exactly as Agg places them (each line's own
transform, so data, axes and blended coordinates all work).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import anywidget
import numpy as np
import traitlets

_HERE = Path(__file__).parent

#: smallest background resolution a view may ask for (a figure shown at a quarter of
#: its width, a phone)
MIN_PIXEL_RATIO = 0.25

#: matplotlib markers the front end draws (others are drawn as circles)
MARKERS = {".", "o", "|", "_", "+", "x", "s", "^", "v", "D"}


def _css(colour: Any, alpha: float | None = None) -> str | None:
    """A CSS rgba() colour for a matplotlib colour (None when fully transparent/none)."""
    from matplotlib.colors import to_rgba

    if colour is None or (isinstance(colour, str) and colour.lower() == "none"):
        return None
    r, g, b, a = to_rgba(colour, alpha)
    if a <= 0:
        return None
    return f"rgba({round(r * 255)},{round(g * 255)},{round(b * 255)},{a:.3f})"


def line_frame(lines: list[Any], fig) -> tuple[bytes, list[dict[str, Any]]]:
    """Vertices (canvas pixels, top-left origin) and styles of ``lines`` in ``fig``.

    Parameters
    ----------
    lines : list of matplotlib.lines.Line2D
        The moving artists; invisible ones are sent empty.
    fig : matplotlib.figure.Figure
        Their figure (its height flips the y axis, its dpi converts points to pixels).

    Returns
    -------
    coords : bytes
        float32 ``x, y`` pairs of all lines, one after the other (NaN breaks a line).
    styles : list of dict
        Per line: ``o`` (first vertex), ``n`` (vertices), ``c`` (CSS colour or None),
        ``lw`` (px), ``dash`` (px list or None), ``m`` (marker or None), ``ms``, ``mfc``,
        ``mec``, ``mew``, ``alpha``, ``clip`` ([x, y, w, h] px or None).
    """
    height = fig.bbox.height
    px = fig.dpi / 72.0
    chunks: list[np.ndarray] = []
    styles: list[dict[str, Any]] = []
    offset = 0
    for ln in lines:
        if not ln.get_visible():
            styles.append({"o": offset, "n": 0})
            continue
        xy = np.asarray(ln.get_xydata(), dtype=float).reshape(-1, 2)
        if ln.get_drawstyle() not in (None, "default"):
            # steps: the vertices matplotlib draws (drawstyle applied in data space)
            from matplotlib.cbook import STEP_LOOKUP_MAP

            xs, ys = STEP_LOOKUP_MAP[ln.get_drawstyle()](xy[:, 0], xy[:, 1])
            xy = np.column_stack([xs, ys])
        d = ln.get_transform().transform(xy) if len(xy) else np.zeros((0, 2))
        d[:, 1] = height - d[:, 1]
        chunks.append(d.astype(np.float32).ravel())
        alpha = ln.get_alpha()
        ls = ln.get_linestyle()
        dash = None
        dash_offset = 0.0
        if ls not in ("-", "solid", "None", "none", " ", ""):
            dash_offset, seq = ln._dash_pattern  # scaled by the line width, in points
            dash = [float(v) * px for v in (seq or [])] or None
            dash_offset = float(dash_offset or 0.0) * px
        m = ln.get_marker()
        m = m if isinstance(m, str) and m not in ("None", "none", "", " ") else None
        if m is not None and m not in MARKERS:
            m = "o"
        clip = None
        if ln.get_clip_on() and ln.get_clip_box() is not None:
            b = ln.get_clip_box()
            clip = [float(b.x0), float(height - b.y1), float(b.width), float(b.height)]
        styles.append({
            "o": offset, "n": int(len(d)),
            "c": None if ls in ("None", "none", " ", "") else _css(ln.get_color()),
            "lw": float(ln.get_linewidth()) * px, "dash": dash, "dash_offset": dash_offset,
            "m": m, "ms": float(ln.get_markersize()) * px,
            "mfc": _css(ln.get_markerfacecolor()), "mec": _css(ln.get_markeredgecolor()),
            "mew": float(ln.get_markeredgewidth()) * px,
            "alpha": 1.0 if alpha is None else float(alpha), "clip": clip,
        })
        offset += len(d)
    coords = np.concatenate(chunks).astype(np.float32) if chunks else np.zeros(0, np.float32)
    return coords.tobytes(), styles


class LiveFigure(anywidget.AnyWidget):
    """The browser side of a live figure (see the module docstring).

    Traits are set by :class:`ismpc_edu.widgets.dashboard.FigurePane`; ``frame`` is increased
    last on each update (in the same message), which is when the view repaints.
    """

    _esm = _HERE / "live_figure.js"
    width = traitlets.Int(840).tag(sync=True)
    height = traitlets.Int(560).tag(sync=True)
    background = traitlets.Bytes(b"").tag(sync=True)
    background_id = traitlets.Int(0).tag(sync=True)
    legends = traitlets.List([]).tag(sync=True)
    coords = traitlets.Bytes(b"").tag(sync=True)
    styles = traitlets.List([]).tag(sync=True)
    frame = traitlets.Int(0).tag(sync=True)
    #: resolution of the background relative to ``width`` x ``height``: the view asks
    #: for its screen's pixel ratio times the scale it shows the figure at (a HiDPI
    #: screen: up to 2; a figure narrowed to its output area: below 1)
    pixel_ratio = traitlets.Float(1.0).tag(sync=True)

    def __init__(self, on_need_frame: Any = None, on_pixel_ratio: Any = None,
                 **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._on_need_frame = on_need_frame
        self._on_pixel_ratio = on_pixel_ratio
        self.on_msg(self._handle)

    def _handle(self, _widget: Any, content: Any, _buffers: Any) -> None:
        """A view found no frame yet (render one), or shows the figure at another
        resolution: a HiDPI screen, or a figure scaled down to fit a narrow output area
        (render the background at that pixel ratio, from 0.25 to 2)."""
        if not isinstance(content, dict):
            return
        if content.get("type") == "need-frame" and self.frame == 0 and self._on_need_frame:
            self._on_need_frame()
        elif content.get("type") == "pixel-ratio" and self._on_pixel_ratio:
            ratio = min(max(float(content.get("value", 1.0)), MIN_PIXEL_RATIO), 2.0)
            if ratio != self.pixel_ratio:
                self._on_pixel_ratio(ratio)

    def line_arrays(self) -> list[np.ndarray]:
        """The lines of the last frame as ``(n, 2)`` pixel arrays (what the view draws)."""
        xy = np.frombuffer(self.coords, dtype=np.float32).reshape(-1, 2)
        return [xy[s["o"]:s["o"] + s["n"]] for s in self.styles]

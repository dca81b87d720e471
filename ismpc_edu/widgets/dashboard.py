"""Common machinery of the notebook dashboards (ipywidgets + matplotlib, in place).

A dashboard is a :class:`Dashboard`: sliders (attributes), a figure whose artists are
created once, and :meth:`Dashboard.update` which recomputes (``compute``), moves the
existing artists (``draw``: ``set_data`` on the same ``Line2D`` objects) and asks the
pane to redraw. Nothing is re-created.

Figures
-------
The figure is always a matplotlib figure (the model: static export, tests and the paper
figures use it as is). How it reaches the browser is :data:`FIGURE_MODE`:

``"canvas"`` (default)
    a :class:`~ismpc_edu.viz.live_figure.LiveFigure`: the static part is sent once as a
    PNG, the moving lines as arrays drawn on an HTML canvas (data, not images; chosen by
    ``ismpc-edu bench --browser``, which measures it side by side with ipympl);
``"ipympl"``
    with the ipympl backend (``%matplotlib widget``), the figure's canvas *is* the
    widget and moving artists are blitted (each update sends a PNG diff frame);
``"image"``
    an :class:`ipywidgets.Image` whose PNG is refreshed on each update.

Dragging a slider never piles up updates: the ipywidgets front end keeps at most one
change of a model in flight (until the kernel reports that message done) and replaces
the buffered next change by each newer value, so the kernel computes the value current
when it is free, never the backlog (``drag_settle_ms`` of ``ismpc-edu bench --browser``).
"""

from __future__ import annotations

import contextlib
import io
import os
import time
import weakref
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import ipywidgets as widgets
import matplotlib
import numpy as np

from ismpc_edu.sim.plots import PROJECTOR_STYLE

#: Figure resolution: ipympl multiplies it by the screen's pixel ratio; 80 keeps an
#: update cheap while the projector style keeps text large.
DPI = 80


def using_ipympl() -> bool:
    """Whether matplotlib's current backend is ipympl (``%matplotlib widget``)."""
    backend = matplotlib.get_backend().lower()
    return "ipympl" in backend or backend == "widget" or "backend_nbagg" in backend


#: how dashboard figures reach the browser: "canvas", "ipympl" or "image" (module
#: docstring); environment variable ``ISMPC_EDU_FIGURES`` sets the default
FIGURE_MODES = ("canvas", "ipympl", "image")
FIGURE_MODE = os.environ.get("ISMPC_EDU_FIGURES", "canvas")


def figure_mode() -> str:
    """The mode new figures use: :data:`FIGURE_MODE`; ``"ipympl"`` needs the ipympl
    backend (``%matplotlib widget``) and becomes ``"image"`` without it."""
    if FIGURE_MODE not in FIGURE_MODES:
        from ismpc_edu.core.exceptions import ParameterError

        raise ParameterError(f"FIGURE_MODE (ISMPC_EDU_FIGURES) must be one of "
                             f"{FIGURE_MODES}, got {FIGURE_MODE!r}")
    if FIGURE_MODE == "ipympl" and not using_ipympl():
        return "image"
    return FIGURE_MODE


def new_figure(figsize: tuple[float, float], nrows: int = 1, ncols: int = 1,
               **subplot_kw: Any):
    """A projector-styled figure and its axes, not displayed by pyplot.

    Returns ``(fig, axes)`` with ``axes`` a 2-d array (``squeeze=False``).
    """
    with matplotlib.rc_context(PROJECTOR_STYLE):
        if figure_mode() == "ipympl":
            import matplotlib.pyplot as plt

            with plt.ioff():
                fig = plt.figure(figsize=figsize, dpi=DPI)
            canvas = fig.canvas
            for attr, value in (("header_visible", False), ("footer_visible", False),
                                ("resizable", False), ("toolbar_position", "right")):
                with contextlib.suppress(Exception):
                    setattr(canvas, attr, value)
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            fig = Figure(figsize=figsize, dpi=DPI)
            FigureCanvasAgg(fig)
        axes = fig.subplots(nrows, ncols, squeeze=False, **subplot_kw)
    return fig, axes


#: every figure pane of this kernel (the static course site renders each one last)
PANES: weakref.WeakSet = weakref.WeakSet()


class FigurePane:
    """The displayable side of a figure; only the artists that move are redrawn.

    ``animated`` artists are drawn on top of a cached background (axes, ticks, legends,
    static lines). A full redraw of the background is done on the first call, after
    :meth:`invalidate` (e.g. axis limits changed), and (ipympl) whenever the front end
    asks for one.

    * ``"canvas"`` mode (:data:`FIGURE_MODE`): the background is sent as a PNG to a
      :class:`~ismpc_edu.viz.live_figure.LiveFigure` when it changes, and each update
      sends the moving ``Line2D`` artists as pixel arrays; the browser draws them and puts
      the legends' pixels back on top. Other kinds of moving artist (collections) are
      drawn into the background, which is then re-rendered on every redraw.
    * ``"ipympl"``: the canvas *is* the widget, moving artists are blitted (``blit`` sends
      the changed pixels); ``"image"``: the Agg buffer is encoded as a PNG into an
      :class:`ipywidgets.Image`.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Made by :func:`new_figure`.
    animated : list of matplotlib artists
        Artists changed by updates.
    legends : bool
        Keep the axes' legends on top of the animated artists (else the moving lines
        cover them): their pixels are cached with the background and put back after the
        moving artists (drawing them again would cost ~25 ms each: mathtext).
    """

    def __init__(self, fig, animated: list[Any] | None = None, legends: bool = False) -> None:
        from matplotlib.lines import Line2D

        self.fig = fig
        self.mode = "ipympl" if isinstance(fig.canvas, widgets.DOMWidget) else figure_mode()
        if self.mode == "ipympl" and not isinstance(fig.canvas, widgets.DOMWidget):
            self.mode = "image"
        self.interactive = self.mode == "ipympl"
        self.live = None
        self.static_image: widgets.Image | None = None
        animated = list(animated or [])
        if self.mode == "canvas":
            from ismpc_edu.viz.live_figure import LiveFigure

            # what the browser cannot draw from data stays in the background
            self._in_background = [a for a in animated if not isinstance(a, Line2D)]
            animated = [a for a in animated if isinstance(a, Line2D)]
            self.live = LiveFigure(on_need_frame=self.redraw,
                                   on_pixel_ratio=self._set_pixel_ratio,
                                   width=int(round(fig.bbox.width)),
                                   height=int(round(fig.bbox.height)))
            # the static export (course site, nbconvert): a plain image of the whole
            # figure, filled and shown by snapshot() only
            self.static_image = widgets.Image(format="png",
                                              layout=widgets.Layout(display="none"))
            self.widget: widgets.Widget = widgets.VBox([self.live, self.static_image])
        elif self.interactive:
            self._in_background = []
            self.widget = fig.canvas
        else:
            self._in_background = []
            self.widget = widgets.Image(format="png")
        self.animated = animated
        self.legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] if legends else []
        self._legend_pixels: list[Any] = []
        for a in self.animated:
            a.set_animated(True)
        self._background = None
        self._stale = True
        self.renders = 0
        self.full_renders = 0
        PANES.add(self)
        fig.canvas.mpl_connect("draw_event", self._on_draw)
        if self.interactive:
            fig.canvas.on_msg(self._on_front_end)

    def _on_front_end(self, _widget: Any, content: Any, _buffers: Any) -> None:
        """When a view connects (ipympl's ``initialized``), send full frames again a moment
        later: with JupyterLab's *Run All*, the first frame can reach the front end before
        the view's canvas exists, which leaves the figure blank until the next update."""
        if not isinstance(content, dict) or content.get("type") != "initialized":
            return
        try:
            import asyncio

            loop = asyncio.get_event_loop()
        except RuntimeError:  # pragma: no cover - no loop outside a kernel
            return
        for delay in (0.5, 2.0):
            loop.call_later(delay, self._full_frame)

    def _full_frame(self) -> None:
        canvas = self.fig.canvas
        canvas._force_full = True
        with canvas.hold_sync():
            canvas.draw()
            _fix_ipympl_data_url(canvas)

    def _on_draw(self, _event: Any = None) -> None:
        canvas = self.fig.canvas
        if self.mode == "canvas":
            return  # the background is the Agg buffer itself, sent by _render_live
        self._background = canvas.copy_from_bbox(self.fig.bbox)
        self._legend_pixels = [canvas.copy_from_bbox(leg.get_window_extent())
                               for leg in self.legends]
        self._draw_animated()

    def _draw_animated(self) -> None:
        for a in self.animated:
            if a.get_visible():
                self.fig.draw_artist(a)
        for pixels in self._legend_pixels:  # legends back on top of the moving lines
            self.fig.canvas.restore_region(pixels)

    def invalidate(self) -> None:
        """The background changed (limits, static artists): next redraw is full."""
        self._stale = True

    def redraw(self) -> None:
        """Render the update: blit the animated artists, or a full draw when stale."""
        if self.interactive:
            canvas = self.fig.canvas
            if getattr(canvas, "syncing_data_url", False):
                # no front end has connected yet: rendering now would only store a frame
                # nobody gets (and ipympl 0.10 stores it as a broken data URL, see
                # _fix_ipympl_data_url). The artists already hold the new data; the front
                # end asks for a full frame once connected, and draw_event caches the
                # background then.
                self._stale = True
                return
            with canvas.hold_sync():
                self._render()
                _fix_ipympl_data_url(canvas)
        else:
            self._render()

    def _render_live(self) -> None:
        """Canvas mode: the background PNG when it changed, then the lines as data."""
        from ismpc_edu.viz.live_figure import line_frame

        live, fig = self.live, self.fig
        assert live is not None
        with live.hold_sync():
            if self._stale or self._background is None or self._in_background:
                fig.canvas.draw()  # animated artists are left out of the background
                rgba = np.asarray(fig.canvas.buffer_rgba())
                self._background = rgba.copy()
                if live.pixel_ratio != 1:  # the same figure at the view's resolution
                    rgba = self._render_at(fig.dpi * live.pixel_ratio)
                live.background = png_bytes(rgba)
                live.background_id += 1
                h = fig.bbox.height
                boxes = []
                for leg in self.legends:
                    b = leg.get_window_extent()
                    boxes.append([float(b.x0), float(h - b.y1), float(b.width),
                                  float(b.height)])
                live.legends = boxes
                self._stale = False
                self.full_renders += 1
            # after the background: a full draw applies pending autoscaling, and the
            # lines must be placed with the limits the background shows
            coords, styles = line_frame(self.animated, fig)
            live.coords = coords
            live.styles = styles
            live.frame += 1
        self.renders += 1

    def _render_at(self, dpi: float) -> np.ndarray:
        """The background (animated artists left out) rendered at ``dpi``."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        fig = self.fig
        dpi0 = fig.dpi
        canvas = fig.canvas
        try:
            fig.dpi = dpi
            agg = FigureCanvasAgg(fig)
            agg.draw()
            return np.asarray(agg.buffer_rgba()).copy()
        finally:
            fig.dpi = dpi0
            fig.set_canvas(canvas)

    def _set_pixel_ratio(self, ratio: float) -> None:
        """A view asked for a background at ``ratio`` x the figure's pixels."""
        assert self.live is not None
        self.live.pixel_ratio = ratio
        self.invalidate()
        self.redraw()

    def _render(self) -> None:
        canvas = self.fig.canvas
        if self.mode == "canvas":
            self._render_live()
            return
        if self._stale or self._background is None:
            canvas.draw()  # fires draw_event -> background cached + animated drawn
            self._stale = False
            self.full_renders += 1
        else:
            canvas.restore_region(self._background)
            self._draw_animated()
            canvas.blit(self.fig.bbox)
        if not self.interactive:
            self.widget.value = png_bytes(np.asarray(canvas.buffer_rgba()))
        self.renders += 1

    def snapshot(self) -> None:
        """Render the figure in full and publish it (the ipympl canvas's ``_data_url`` or
        the image), also when no front end is connected (an executed notebook's state)."""
        canvas = self.fig.canvas
        if self.mode == "canvas":
            self._stale = True
            self._render_live()
            assert self.static_image is not None and self.live is not None
            self.static_image.value = png_bytes(self.pixels())
            self.static_image.layout.display = None
            self.live.layout.display = "none"
            return
        if self.interactive:
            with canvas.hold_sync():
                canvas._force_full = True
                canvas.draw()
                if not getattr(canvas, "_data_url", None):
                    import base64

                    buf = io.BytesIO()
                    self.fig.savefig(buf, format="png", dpi=self.fig.dpi)
                    canvas._data_url = base64.b64encode(buf.getvalue()).decode()
                _fix_ipympl_data_url(canvas)
        else:
            self._stale = True
            self._render()

    def render_agg(self) -> None:
        """A full Agg render now (what a fresh view of the figure costs)."""
        self.fig.canvas.draw()

    def pixels(self) -> np.ndarray:
        """Copy of the rendered RGBA frame (for tests and the static export).

        In canvas mode the browser composes the frame; here the same figure is rendered
        whole with Agg (moving artists included; the background sent stays cached)."""
        if self.mode == "canvas":
            with _animated_off(self.animated):
                self.fig.canvas.draw()
                return np.asarray(self.fig.canvas.buffer_rgba()).copy()
        return np.asarray(self.fig.canvas.buffer_rgba()).copy()


@contextlib.contextmanager
def _animated_off(artists: list[Any]) -> Iterator[None]:
    """Draw ``artists`` in a full render (they are left out while ``animated``)."""
    for a in artists:
        a.set_animated(False)
    try:
        yield
    finally:
        for a in artists:
            a.set_animated(True)


def png_bytes(rgba: np.ndarray) -> bytes:
    """PNG of an opaque RGBA frame, encoded for speed: RGB, zlib level 1 (measured on an
    840 x 560 dashboard frame: about 3x faster than the default level 6, files ~1.5x
    larger; a frame crosses a local socket, so speed wins)."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgba[..., :3])).save(buf, format="png",
                                                                compress_level=1)
    return buf.getvalue()


def _fix_ipympl_data_url(canvas: Any) -> None:
    """Give ipympl's ``_data_url`` its ``data:`` prefix.

    ipympl 0.10 stores the bare base64 PNG in ``_data_url`` when it renders before a
    front end is connected (``Canvas.send_binary``), while the front end uses the value as
    an image ``src``: the view then fails with "HTMLImageElement ... 'broken' state" and
    stays empty. Called inside ``hold_sync`` so only the fixed value is sent.
    """
    url = getattr(canvas, "_data_url", None)
    if isinstance(url, str) and url and not url.startswith("data:"):
        canvas._data_url = "data:image/png;base64," + url


def set_limits(pane: FigurePane, ax, xlim: tuple[float, float] | None = None,
               ylim: tuple[float, float] | None = None, tol: float = 1e-9) -> None:
    """Set axis limits; if they change, mark the pane for a full redraw."""
    for lim, get, put in ((xlim, ax.get_xlim, ax.set_xlim), (ylim, ax.get_ylim, ax.set_ylim)):
        if lim is None:
            continue
        old = get()
        if abs(old[0] - lim[0]) > tol or abs(old[1] - lim[1]) > tol:
            put(*lim)
            pane.invalidate()


def nice_limits(lo: float, hi: float, quantum: float) -> tuple[float, float]:
    """Round limits outwards to multiples of ``quantum`` (few full redraws)."""
    return (float(np.floor(lo / quantum) * quantum), float(np.ceil(hi / quantum) * quantum))


@dataclass
class UpdateTiming:
    """Wall time of the last update (ms): recompute, artists, canvas redraw request."""

    compute_ms: float = 0.0
    draw_ms: float = 0.0
    redraw_ms: float = 0.0

    @property
    def total_ms(self) -> float:
        return self.compute_ms + self.draw_ms + self.redraw_ms


#: width of the controls column of every dashboard (sliders, buttons, status)
CONTROLS_WIDTH = 330


def slider(description: str, value: float, lo: float, hi: float, step: float,
           fmt: str = ".3f", continuous: bool = True,
           width: str = f"{CONTROLS_WIDTH - 10}px") -> widgets.FloatSlider:
    """A float slider with a readable label, sized for the controls column."""
    return widgets.FloatSlider(
        value=value, min=lo, max=hi, step=step, description=description,
        readout_format=fmt, continuous_update=continuous,
        style={"description_width": "105px"}, layout=widgets.Layout(width=width),
    )


def dashboard_layout(controls: list[widgets.Widget], figure: widgets.Widget,
                     status: widgets.Widget | None = None,
                     below: list[widgets.Widget] | None = None) -> widgets.Box:
    """Controls and status in a left column, the figure beside them (then ``below``).

    The figure's column takes the width left beside the controls (the live figure scales
    itself down to it: JupyterLab at 1280 x 720 with its file browser open leaves about
    520 px); when less than :data:`FIGURE_MIN_PX` is left (a phone) it wraps below the
    controls and takes the full width. Nothing is clipped and nothing scrolls sideways
    (tests/test_browser_layout.py, tests/test_browser_lab_layout.py).
    """
    left = widgets.VBox([*controls, *([status] if status is not None else [])],
                        layout=widgets.Layout(width=f"{CONTROLS_WIDTH}px",
                                              min_width=f"{CONTROLS_WIDTH}px"))
    right = widgets.VBox([figure, *(below or [])],
                         layout=widgets.Layout(flex=f"1 1 {FIGURE_MIN_PX}px", min_width="0",
                                               max_width=f"{FIGURE_PX[0]}px",
                                               overflow="visible"))
    return widgets.HBox([left, right], layout=widgets.Layout(
        align_items="flex-start", flex_flow="row wrap", width="100%"))


#: narrowest figure column kept beside the controls (narrower: below them)
FIGURE_MIN_PX = 440


#: largest figure (pixels at :data:`DPI`) that fits beside the controls at 1280 x 720
FIGURE_PX = (840, 560)


def figure_size(width_px: int = FIGURE_PX[0], height_px: int = FIGURE_PX[1]
                ) -> tuple[float, float]:
    """Figure size in inches for a figure of ``width_px`` x ``height_px`` at :data:`DPI`."""
    return (width_px / DPI, height_px / DPI)


class Dashboard:
    """Base class: sliders -> :meth:`compute` -> :meth:`draw` -> canvas redraw.

    Subclasses create their controls and figure in ``__init__``, call
    :meth:`_watch` on the controls, build ``self.widget`` and call :meth:`update` once.

    Attributes
    ----------
    widget : ipywidgets.Widget
        The whole dashboard (display it, or serve its notebook with Voila).
    timing : UpdateTiming
        Wall time of the last update.
    n_updates : int
        Number of updates so far (a slider change makes exactly one).
    """

    widget: widgets.Widget
    pane: FigurePane

    def __init__(self) -> None:
        self.timing = UpdateTiming()
        self.n_updates = 0
        self._held = 0
        self._pending = False
        self.status = widgets.HTML(layout=widgets.Layout(width=f"{CONTROLS_WIDTH - 10}px"))

    # -------------------------------------------------------------- to implement
    def compute(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def draw(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def after_redraw(self) -> None:
        """What follows the figure (e.g. a 3D view): sent after the figure's frame, so
        the browser paints the figure first."""

    # -------------------------------------------------------------- machinery
    def _run_from_button(self, button: widgets.Button) -> Any:
        """What a "run" button does for slow dashboards: disable it, update, re-enable it;
        returns what :meth:`compute` left in ``self.last``."""
        button.disabled = True
        try:
            self.update()
        finally:
            button.disabled = False
        assert getattr(self, "last", None) is not None
        return self.last

    def _watch(self, *controls: widgets.ValueWidget) -> None:
        for c in controls:
            c.observe(self._on_change, names="value")

    def _on_change(self, _change: Any = None) -> None:
        if self._held:
            self._pending = True
            return
        self.update()

    @contextlib.contextmanager
    def hold(self) -> Iterator[None]:
        """Change several controls, update once at the end::

            with dash.hold():
                dash.delta_max.value = 0.1
                dash.r.value = 0.02
        """
        self._held += 1
        try:
            yield
        finally:
            self._held -= 1
            if self._held == 0 and self._pending:
                self._pending = False
                self.update()

    def update(self) -> None:
        """Recompute, move the existing artists, request a redraw."""
        t0 = time.perf_counter()
        self.compute()
        t1 = time.perf_counter()
        # the status text leaves the kernel after the figure's frame: the page draws the
        # figure first, and the text's layout (in JupyterLab, of the whole notebook) goes
        # into the same rendering update
        with self.status.hold_sync():
            self.draw()
            t2 = time.perf_counter()
            self.pane.redraw()
        self.after_redraw()
        t3 = time.perf_counter()
        self.timing = UpdateTiming((t1 - t0) * 1e3, (t2 - t1) * 1e3, (t3 - t2) * 1e3)
        self.n_updates += 1

    def summary_of(self, result: Any) -> dict[str, Any]:
        """``result.summary()``, computed once per result object: moving a slider that
        re-runs no simulation (t_k, the class member's Delta^max) reuses it."""
        cache = self.__dict__.setdefault("_summaries", {})
        hit = cache.get(id(result))
        if hit is not None and hit[0] is result:
            return hit[1]
        if len(cache) >= 4:
            cache.clear()
        summ = result.summary()
        cache[id(result)] = (result, summ)
        return summ

    def _ipython_display_(self) -> None:  # pragma: no cover - needs a front end
        from IPython.display import display

        display(self.widget)


def finite_limits(*arrays: np.ndarray, pad: float = 0.1, clip: tuple[float, float] | None = None
                  ) -> tuple[float, float]:
    """Axis limits covering the finite values of ``arrays`` (padded), optionally clipped."""
    vals = np.concatenate([np.ravel(a)[np.isfinite(np.ravel(a))] for a in arrays])
    if vals.size == 0:
        return (-1.0, 1.0)
    lo, hi = float(vals.min()), float(vals.max())
    span = max(hi - lo, 1e-6)
    lo, hi = lo - pad * span, hi + pad * span
    if clip is not None:
        lo, hi = max(lo, clip[0]), min(hi, clip[1])
    return lo, hi


def html_status(items: list[tuple[str, str, bool | None]]) -> str:
    """Status lines for a dashboard: ``(label, value, ok)``, ok colours green/red/none."""
    out = []
    for label, value, ok in items:
        colour = {True: "#1a7f37", False: "#cf222e", None: "#24292f"}[ok]
        out.append(f"<div style='font-size:14px;line-height:1.35'><b>{label}</b>: "
                   f"<span style='color:{colour}'>{value}</span></div>")
    return "".join(out)

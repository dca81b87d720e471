"""Matplotlib figures of closed-loop results and of the method's ingredients.

Figures are sized and styled to read on a projector (large fonts, thick lines).
Every function returns the figure and draws into given axes when provided, so that
widgets can redraw in place.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: A :class:`~ismpc_edu.sim.result.SimulationResult` (or any object with its series): the
#: figures read the series only, so this module does not import the result module, whose
#: ``.plot()`` imports this one.
SimulationResult = Any

PROJECTOR_STYLE = {
    "font.size": 13, "axes.titlesize": 14, "axes.labelsize": 13, "legend.fontsize": 11,
    "lines.linewidth": 2.0, "axes.grid": True, "grid.alpha": 0.3,
}

COLOURS = {
    "com": "#1f77b4", "zmp": "#d62728", "bounds": "#7f7f7f", "region": "#2ca02c",
    "xu": "#6a3d9a", "w": "#ff7f0e", "w_hat": "#17becf", "infeasible": "#e377c2",
}


def _new_figure(nrows: int, ncols: int, figsize: tuple[float, float]):
    import matplotlib.pyplot as plt

    with plt.rc_context(PROJECTOR_STYLE):
        fig, axes = plt.subplots(nrows, ncols, figsize=figsize, squeeze=False)
    hide_figure_header(fig)
    return fig, axes


def hide_figure_header(fig) -> None:
    """With ipympl (``%matplotlib widget``) a pyplot figure shows a "Figure N" header above
    it (the stray "Figure 2" of notebook 07); hide it. No effect with other backends."""
    if getattr(fig.canvas, "header_visible", None) is not None:
        fig.canvas.header_visible = False


def draw_footsteps(ax, plan, size: float, colour: str = "#7f7f7f", label: str | None = None):
    """Draw the ZMP-constraint squares of the support feet on an x-y axis."""
    from matplotlib.patches import Rectangle

    h = size / 2
    feet = [plan.initial_left, plan.initial_right, *plan.supports]
    for i, f in enumerate(feet):
        ax.add_patch(Rectangle((f.x - h, f.y - h), size, size, fill=False, ec=colour, lw=1.5,
                               label=label if i == 0 else None))


def plot_result(result: SimulationResult, fig=None, axes=None, title: str | None = None):
    """The paper's kind of CoM/ZMP figure (Figs. 3-4, bottom) plus time plots.

    Panels: (a) x-y plane with the ZMP constraints of the footsteps, the ZMP and the CoM;
    (b) y(t) and (c) x(t) with the unrestricted ZMP bounds, ZMP, CoM, x_u and the
    (robust) feasibility region; (d) the true disturbance w and the estimate w_hat /
    mid-range w_m. Infeasible QPs are marked, the push start is a red tick.
    """
    if axes is None:
        fig, ax_grid = _new_figure(2, 2, (14, 8.5))
        axes = ax_grid.ravel()
    else:
        axes = np.asarray(axes).ravel()
        for ax in axes:
            ax.cla()
    r = result
    g = r.gait
    ax = axes[0]
    draw_footsteps(ax, r.plan, g.zmp_box, label="ZMP constraint")
    ax.plot(r.zmp[:, 0], r.zmp[:, 1], color=COLOURS["zmp"], label="ZMP")
    ax.plot(r.com[:, 0], r.com[:, 1], color=COLOURS["com"], label="CoM")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper left")
    ax.set_title(title or r.label)
    push = r.extra.get("push_start")
    for k, axis_name in ((1, "y"), (2, "x")):
        ax = axes[k]
        j = 1 if axis_name == "y" else 0
        ax.fill_between(r.t, r.zmp_lower[:, j], r.zmp_upper[:, j], color=COLOURS["bounds"],
                        alpha=0.25, label="ZMP bounds (5)")
        ax.plot(r.t, r.region_lower[:, j], color=COLOURS["region"], lw=1, ls="--",
                label="feasibility region (21)")
        ax.plot(r.t, r.region_upper[:, j], color=COLOURS["region"], lw=1, ls="--")
        ax.plot(r.t, r.zmp[:, j], color=COLOURS["zmp"], label="ZMP")
        ax.plot(r.t, r.com[:, j], color=COLOURS["com"], label="CoM")
        ax.plot(r.t, r.x_u[:, j], color=COLOURS["xu"], lw=1.8, label="$x_u$")
        bad = ~r.feasible[:, j]
        if bad.any():
            lo, hi = np.nanmin(r.zmp_lower[:, j]), np.nanmax(r.zmp_upper[:, j])
            ax.plot(r.t[bad], np.full(bad.sum(), hi + 0.1 * (hi - lo)), "|",
                    color=COLOURS["infeasible"], label="infeasible QP")
        if push is not None:
            ax.axvline(push, color="red", lw=1.5)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{axis_name} [m]")
        _clip_ylim(ax, r, j)
        if k == 1:
            ax.legend(loc="upper left", ncol=2)
    ax = axes[3]
    ax.plot(r.t, r.w[:, 1], color=COLOURS["w"], label="w (y)")
    ax.plot(r.t, r.w[:, 0], color=COLOURS["w"], ls=":", label="w (x)")
    ax.plot(r.t, r.w_m[:, 1], color=COLOURS["w_hat"], label="$w_m$ (y)")
    ax.plot(r.t, r.w_m[:, 0], color=COLOURS["w_hat"], ls=":", label="$w_m$ (x)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("w [m/s$^2$]")
    ax.legend(loc="upper left", ncol=2)
    if fig is None:
        fig = axes[0].figure
    fig.tight_layout()
    return fig


def _clip_ylim(ax, r, j: int) -> None:
    lo, hi = np.nanmin(r.zmp_lower[:, j]), np.nanmax(r.zmp_upper[:, j])
    span = hi - lo
    ax.set_ylim(lo - 0.6 * span, hi + 0.6 * span)


#: line style of a run in comparisons, as in the DART dashboards: nominal dashed,
#: robust solid
RUN_STYLES = {"nominal": "--", "robust": "-"}


def comparison_style(label: str, index: int) -> str:
    """Line style for a run labelled ``label`` (``nominal`` dashed, ``robust`` solid;
    other labels by position)."""
    for key, ls in RUN_STYLES.items():
        if key in label.lower():
            return ls
    return [":", "-.", "--", "-"][index % 4]


def plot_comparison(results: list[SimulationResult], axis: int = 1, fig=None, ax=None):
    """Overlay CoM and ZMP of several runs on one axis against time (e.g. nominal vs
    robust, the paper's Fig. 3-4 bottom), with the unrestricted ZMP bounds of the longest
    run; nominal runs dashed, robust runs solid (as in the DART dashboards)."""
    if ax is None:
        fig, grid = _new_figure(1, 1, (12, 4.5))
        ax = grid[0, 0]
    else:
        ax.cla()
    # the ZMP band of the longest run: a run that stopped early (a fall) must not cut it
    base = max(results, key=lambda r: float(r.t[-1]) if r.t.size else -1.0)
    ax.fill_between(base.t, base.zmp_lower[:, axis], base.zmp_upper[:, axis],
                    color=COLOURS["bounds"], alpha=0.25, label="ZMP bounds (5)")
    for i, r in enumerate(results):
        ls = comparison_style(r.label, i)
        ax.plot(r.t, r.com[:, axis], color=COLOURS["com"], ls=ls, label=f"CoM {r.label}")
        ax.plot(r.t, r.zmp[:, axis], color=COLOURS["zmp"], ls=ls, lw=1.2,
                label=f"ZMP {r.label}")
    push = base.extra.get("push_start")
    if push is not None:
        ax.axvline(push, color="red", lw=1.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("xy"[axis] + " [m]")
    _clip_ylim(ax, base, axis)
    ax.legend(loc="upper left", ncol=2)
    fig = ax.figure
    fig.tight_layout()
    return fig

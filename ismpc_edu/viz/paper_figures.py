"""The paper's Figs. 3 and 4 from the DART runs, nominal and robust side by side.

* :func:`figure3` (Sim. 1, lateral push): per controller, the ground plane (footstep ZMP
  boxes, ZMP and CoM; the red tick marks the CoM at the push start) and the lateral CoM and
  ZMP against time with the unrestricted ZMP bounds (5) ("leaning against the push": the
  CoM on the right of the box centre, -y).
* :func:`figure4` (Sim. 2, unknown ramps): per controller, the terrain under the walk
  (top; the slope the robot met, from the referee's record) and the sagittal CoM and ZMP
  against time with the unrestricted bounds (bottom).

A fall ends a run: it is marked with a black dotted line.  Both functions take the two
:class:`~ismpc_edu.sim.result.SimulationResult` of the DART runs and return the figure;
:func:`save_paper_figure` writes one for ``ismpc-edu simulate ... --figure FILE.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ismpc_edu.sim.plots import COLOURS, PROJECTOR_STYLE, draw_footsteps, hide_figure_header

if TYPE_CHECKING:  # pragma: no cover
    from ismpc_edu.sim.result import SimulationResult

__all__ = ["figure3", "figure4", "save_paper_figure"]


def _panels(fig, size: tuple[float, float]):
    """A 2 x 2 grid of panels: a new figure of ``size``, or in ``fig``."""
    import matplotlib.pyplot as plt

    if fig is not None:
        return fig, np.array(fig.subplots(2, 2, squeeze=False))
    with plt.rc_context(PROJECTOR_STYLE):
        fig, axes = plt.subplots(2, 2, figsize=size, squeeze=False)
    hide_figure_header(fig)
    return fig, axes


def _title(res: SimulationResult) -> str:
    s = res.summary()
    end = f"falls at {s['fall_time']:.2f} s" if s.get("fell") else "walks"
    return (f"{res.extra.get('controller', res.label)} IS-MPC: {end}, "
            f"{s['infeasible_steps']} infeasible QPs")


def _time_panel(ax, res: SimulationResult, j: int, push_start: float | None) -> None:
    t = res.t
    ax.plot(t, res.zmp_lower[:, j], color=COLOURS["bounds"], lw=1.2, label="ZMP bounds (5)")
    ax.plot(t, res.zmp_upper[:, j], color=COLOURS["bounds"], lw=1.2)
    ax.plot(t, res.zmp[:, j], color=COLOURS["zmp"], lw=1.3, label="ZMP (measured)")
    ax.plot(t, res.com[:, j], color=COLOURS["com"], lw=2.2, label="CoM")
    if push_start is not None:
        ax.axvline(push_start, color="r", lw=1.5, label="push starts")
    if res.extra.get("fell"):
        ax.axvline(res.extra["fall_time"], color="k", ls=":", lw=2, label="falls")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{'xy'[j]} [m]")
    ax.legend(loc="best", fontsize=9)


def figure3(nominal: SimulationResult, robust: SimulationResult, fig=None):
    """Fig. 3 (lateral push) from the DART runs: nominal (left) and robust (right)."""
    fig, axes = _panels(fig, (15, 9))
    for col, res in enumerate((nominal, robust)):
        top, bottom = axes[0, col], axes[1, col]
        draw_footsteps(top, res.plan, res.gait.zmp_box, label="ZMP constraint (5)")
        top.plot(res.zmp[:, 0], res.zmp[:, 1], color=COLOURS["zmp"], lw=1.0, label="ZMP")
        top.plot(res.com[:, 0], res.com[:, 1], color=COLOURS["com"], lw=2.2, label="CoM")
        start = res.extra.get("push_start")
        if start is not None and res.t.size and res.t[-1] >= start:
            k = int(np.searchsorted(res.t, start))
            top.plot(res.com[k, 0], res.com[k, 1], marker="|", ms=22, mew=3, color="r",
                     label="push starts")
        top.set_aspect("equal", adjustable="datalim")
        top.set_xlabel("x [m]")
        top.set_ylabel("y [m]")
        top.set_title(_title(res), fontsize=12)
        top.legend(loc="upper left", fontsize=9)
        _time_panel(bottom, res, 1, start)
        bottom.set_title("lateral CoM and ZMP", fontsize=12)
    fig.suptitle(f"Fig. 3 in DART: lateral push of {nominal.extra.get('push_force_n', 0):.2f} N"
                 f" at {nominal.extra.get('push_point', 'com')}", fontsize=14)
    fig.tight_layout()
    return fig


def figure4(nominal: SimulationResult, robust: SimulationResult, terrain=None, fig=None):
    """Fig. 4 (unknown ramps) from the DART runs: nominal (left) and robust (right).

    ``terrain`` (a :class:`~ismpc_edu.dart.world.RampTerrain`) draws the profile; without
    it the slope under the CoM recorded by the referee is drawn against x.
    """
    fig, axes = _panels(fig, (15, 8.5))
    for col, res in enumerate((nominal, robust)):
        top, bottom = axes[0, col], axes[1, col]
        xw = res.extra.get("com_world", np.column_stack([res.com, np.zeros(len(res.t))]))[:, 0]
        lo, hi = float(np.nanmin(xw)) - 0.1, float(np.nanmax(xw)) + 0.2
        if terrain is not None:
            xs = np.linspace(lo, hi, 400)
            top.fill_between(xs, terrain.height(xs) - 0.01, terrain.height(xs),
                             color="#b5a27a", label="terrain (unknown to the robot)")
            top.set_ylabel("z [m]")
        else:
            top.plot(xw, np.degrees(res.extra["slope_under_com"]), color="#8c564b")
            top.set_ylabel("slope under CoM [deg]")
        top.axvspan(float(np.nanmin(xw)), float(np.nanmax(xw)), color=COLOURS["com"],
                    alpha=0.12, label="covered by the CoM")
        top.set_xlim(lo, hi)
        top.set_xlabel("x [m]")
        top.set_title(_title(res), fontsize=12)
        top.legend(loc="best", fontsize=9)
        _time_panel(bottom, res, 0, None)
        bottom.set_title("sagittal CoM and ZMP (support-sole frame)", fontsize=12)
    fig.suptitle("Fig. 4 in DART: ramps of unknown slope", fontsize=14)
    fig.tight_layout()
    return fig


def save_paper_figure(path: str | Path, scenario: str, nominal: SimulationResult,
                      robust: SimulationResult, terrain=None, dpi: int = 110) -> Path:
    """Fig. 3 (``scenario="push"``) or Fig. 4 (``"ramps"``) written to ``path`` (PNG, PDF
    or SVG, by suffix)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig = (figure3(nominal, robust) if scenario == "push"
           else figure4(nominal, robust, terrain=terrain))
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path

"""The paper's Figs. 3 and 4 from the DART runs, nominal and robust side by side.

Each column is one controller; three rows:

* top: :func:`figure3` (Sim. 1, lateral push) the ground plane (footstep ZMP boxes, ZMP
  and CoM; the red tick marks the CoM at the push start); :func:`figure4` (Sim. 2,
  unknown ramps) the terrain, height against x **with one scale on both axes**, over every
  ramp of the course, with the robot's touch-downs (the soles where they landed) and the
  CoM path on it;
* middle: the CoM and ZMP against time on the scenario's axis (y for the push, x for the
  ramps): the unrestricted ZMP box (5), the QP's restricted bounds (18) on its last
  control sample (box minus R(T_c), drawn at the time t_k + C delta they bound), IS-MPC's
  own ZMP (the ZMP state it was fed, ``extra["zmp_ref"]``: with the default
  ``feedback="estimate"`` the ZMP it commanded at the previous tick) and the measured
  contact ZMP;
* bottom: the disturbance on that axis, true ``w``, the observer's estimate ``w_hat``
  and the mid-range ``w_m`` the controller used.

Ticks with an infeasible QP (either axis, as ``infeasible_steps`` counts them) are marked
on the time axis of the middle and bottom panels; a fall ends a run (black dotted line).
Both functions take the two :class:`~ismpc_edu.sim.result.SimulationResult` of the DART
runs and return the figure; :func:`save_paper_figure` writes one for
``ismpc-edu simulate ... --figure FILE.png``.  Every artist the tests read carries a
``gid`` (:data:`GIDS`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ismpc_edu.sim.plots import COLOURS, PROJECTOR_STYLE, draw_footsteps, hide_figure_header

if TYPE_CHECKING:  # pragma: no cover
    from ismpc_edu.sim.result import SimulationResult

__all__ = ["GIDS", "SOLE_HEEL_M", "SOLE_TOE_M", "figure3", "figure4", "restricted_bounds",
           "save_paper_figure"]

#: The gid of each artist drawn from a run's series (middle, bottom and terrain panels).
GIDS = ("box_lower", "box_upper", "restricted_lower", "restricted_upper", "zmp_mpc",
        "restricted_crossed", "zmp_measured", "com", "infeasible", "w", "w_hat", "w_m",
        "terrain", "com_path", "footprint")

#: Sole extent about the sole frame along x, m (heel behind, toe in front: the 0.14 m
#: sole box centred 0.02 m in front of the ankle, ``robots/README.md``).
SOLE_HEEL_M = -0.05
SOLE_TOE_M = 0.09

_RESTRICTED = "#2ca02c"
_ZMP_MPC = "#9467bd"


def _panels(fig, size: tuple[float, float], ratios: tuple[float, float, float] = (3, 3, 2)):
    """A 3 x 2 grid of panels (heights ``ratios``): a new figure of ``size``, or in
    ``fig``."""
    import matplotlib.pyplot as plt

    kw = dict(squeeze=False, gridspec_kw={"height_ratios": ratios})
    if fig is not None:
        return fig, np.array(fig.subplots(3, 2, **kw))
    with plt.rc_context(PROJECTOR_STYLE):
        fig, axes = plt.subplots(3, 2, figsize=size, **kw)
    hide_figure_header(fig)
    return fig, axes


def _title(res: SimulationResult) -> str:
    s = res.summary()
    end = f"falls at {s['fall_time']:.2f} s" if s.get("fell") else "walks"
    return (f"{res.extra.get('controller', res.label)} IS-MPC: {end}, "
            f"{s['infeasible_steps']} infeasible QPs")


def restricted_bounds(res: SimulationResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The QP's restricted ZMP bounds (18) on its last control sample, and when they apply.

    Returns ``(t, lower, upper)``: ``t = t_k + C delta`` (the time the bound of the QP
    solved at ``t_k`` applies to), ``lower``/``upper`` of shape ``(n, 2)``: the box (5)
    at that time shrunk by R(T_c) on each side (crossed, lower > upper, where R exceeds
    d/2: the QP is then posed infeasible and on its fallback). Empty arrays for a result
    without the record (not a DART run).
    """
    e = res.extra
    if "qp_end_lower" not in e:
        empty = np.zeros((0, 2))
        return np.zeros(0), empty, empty
    return res.t + res.gait.C * res.gait.delta, e["qp_end_lower"], e["qp_end_upper"]


def _infeasible_ticks(res: SimulationResult) -> np.ndarray:
    return res.t[~np.asarray(res.feasible, dtype=bool).all(axis=1)]


def _mark_infeasible(ax, res: SimulationResult) -> None:
    """A rug of ticks along the bottom of ``ax`` at every infeasible QP."""
    ti = _infeasible_ticks(res)
    (rug,) = ax.plot(ti, np.zeros_like(ti), ls="none", marker="|", ms=14, mew=1.2,
                     color=COLOURS["infeasible"], transform=ax.get_xaxis_transform(),
                     label=f"infeasible QP ({ti.size})", gid="infeasible", clip_on=False)
    rug.set_in_layout(False)  # unclipped (and possibly empty): not part of tight_layout


def _fall_line(ax, res: SimulationResult) -> None:
    if res.extra.get("fell"):
        ax.axvline(res.extra["fall_time"], color="k", ls=":", lw=2, label="falls")


def _time_panel(ax, res: SimulationResult, j: int, push_start: float | None) -> None:
    t = res.t
    ax.plot(t, res.zmp_lower[:, j], color=COLOURS["bounds"], lw=1.2, label="ZMP box (5)",
            gid="box_lower")
    ax.plot(t, res.zmp_upper[:, j], color=COLOURS["bounds"], lw=1.2, gid="box_upper")
    tr, lo, hi = restricted_bounds(res)
    if tr.size:
        ax.plot(tr, lo[:, j], color=_RESTRICTED, lw=1.0, ls="--",
                label="QP bounds (18) at t + T_c (box minus R)", gid="restricted_lower")
        ax.plot(tr, hi[:, j], color=_RESTRICTED, lw=1.0, ls="--", gid="restricted_upper")
        crossed = lo[:, j] > hi[:, j]
        if crossed.any():  # R(T_c) > d/2: the restricted box is empty, the QP on its fallback
            ax.fill_between(tr, hi[:, j], lo[:, j], where=crossed, color="#d62728",
                            alpha=0.18, lw=0, gid="restricted_crossed",
                            label="QP bounds crossed (R > d/2: empty, fallback)")
    if "zmp_ref" in res.extra:
        ax.plot(t, res.extra["zmp_ref"][:, j], color=_ZMP_MPC, lw=1.6,
                label="IS-MPC's ZMP (its state x_z)", gid="zmp_mpc")
    ax.plot(t, res.zmp[:, j], color=COLOURS["zmp"], lw=0.8, alpha=0.8,
            label="contact ZMP (measured)", gid="zmp_measured")
    ax.plot(t, res.com[:, j], color=COLOURS["com"], lw=2.2, label="CoM", gid="com")
    if push_start is not None:
        ax.axvline(push_start, color="r", lw=1.5, label="push starts")
    _fall_line(ax, res)
    _mark_infeasible(ax, res)
    ax.set_xlim(t[0] if t.size else 0.0, t[-1] if t.size else 1.0)
    ax.set_ylabel(f"{'xy'[j]} [m]")
    ax.legend(loc="best", fontsize=8)


def _disturbance_panel(ax, res: SimulationResult, j: int) -> None:
    t = res.t
    ax.plot(t, res.w[:, j], color=COLOURS["w"], lw=2.0, label="w (true)", gid="w")
    ax.plot(t, res.w_hat[:, j], color=COLOURS["w_hat"], lw=2.6, alpha=0.7,
            label="ŵ (observer)",
            gid="w_hat")
    ax.plot(t, res.w_m[:, j], color="k", lw=1.4, ls="--", label="w_m (used by IS-MPC)",
            gid="w_m")
    _fall_line(ax, res)
    _mark_infeasible(ax, res)
    ax.set_xlim(t[0] if t.size else 0.0, t[-1] if t.size else 1.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"w_{'xy'[j]} [m/s²]")
    ax.legend(loc="best", fontsize=8, ncol=3)


def figure3(nominal: SimulationResult, robust: SimulationResult, fig=None):
    """Fig. 3 (lateral push) from the DART runs: nominal (left) and robust (right)."""
    fig, axes = _panels(fig, (15, 12))
    for col, res in enumerate((nominal, robust)):
        top, mid, bottom = axes[0, col], axes[1, col], axes[2, col]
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
        _time_panel(mid, res, 1, start)
        mid.set_title("lateral CoM and ZMP", fontsize=12)
        _disturbance_panel(bottom, res, 1)
    fig.suptitle(f"Fig. 3 in DART: lateral push of {nominal.extra.get('push_force_n', 0):.2f} N"
                 f" at {nominal.extra.get('push_point', 'com')}", fontsize=14)
    fig.tight_layout()
    return fig


def _terrain_span(terrain, xs: np.ndarray) -> tuple[float, float]:
    """x range of the terrain panel: every ramp of ``terrain`` and what the robot covered."""
    lo, hi = float(np.nanmin(xs)) - 0.1, float(np.nanmax(xs)) + 0.1
    if terrain is not None:
        k = terrain.knots
        lo, hi = min(lo, float(k[0, 0]) - 0.1), max(hi, float(k[-1, 0]) + 0.1)
    return lo, hi


def _terrain_panel(ax, res: SimulationResult, terrain) -> None:
    """Height against x, equal aspect: the ramps, the CoM path and the touch-downs."""
    cw = res.extra.get("com_world")
    if cw is None:  # a result without the world record: the plan-frame CoM at z = h
        cw = np.column_stack([res.com, np.full(len(res.t), res.gait.com_height)])
    lo, hi = _terrain_span(terrain, cw[:, 0])
    xs = np.linspace(lo, hi, 800)
    if terrain is not None:
        z = np.asarray(terrain.height(xs), dtype=float)
        ax.fill_between(xs, z - 0.03, z, color="#b5a27a", lw=0)
        ax.plot(xs, z, color="#6b5b3a", lw=1.2, label="terrain (unknown to the robot)",
                gid="terrain")
        for x, zk in terrain.knots:
            ax.plot([x, x], [zk - 0.03, zk], color="#6b5b3a", lw=0.6)
    ax.plot(cw[:, 0], cw[:, 2], color=COLOURS["com"], lw=2.0, label="CoM path",
            gid="com_path")
    for i, td in enumerate(res.extra.get("touchdowns", [])):
        p = np.asarray(td["position"], dtype=float)
        ax.plot([p[0] + SOLE_HEEL_M, p[0] + SOLE_TOE_M], [p[2], p[2]],
                color="#d62728" if td["side"] == "R" else "#2ca02c", lw=3.0,
                solid_capstyle="butt", gid="footprint",
                label="touch-downs (L green, R red)" if i == 0 else None)
    zs = [cw[:, 2], [0.0]] if terrain is None else [cw[:, 2], terrain.knots[:, 1] - 0.03]
    zlo, zhi = float(np.nanmin(np.concatenate(zs))), float(np.nanmax(np.concatenate(zs)))
    ax.set_xlim(lo, hi)
    ax.set_ylim(zlo - 0.02, zhi + 0.04)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m] (world)")
    ax.set_ylabel("z [m]")


def figure4(nominal: SimulationResult, robust: SimulationResult, terrain=None, fig=None):
    """Fig. 4 (unknown ramps) from the DART runs: nominal (left) and robust (right).

    ``terrain`` (a :class:`~ismpc_edu.dart.world.RampTerrain`) draws the profile over all
    its ramps; without it only the robot's CoM path and touch-downs are drawn.
    """
    fig, axes = _panels(fig, (15, 10.5), ratios=(1.2, 3, 2))
    for col, res in enumerate((nominal, robust)):
        top, mid, bottom = axes[0, col], axes[1, col], axes[2, col]
        _terrain_panel(top, res, terrain)
        top.set_title(_title(res), fontsize=12)
        top.legend(loc="upper right", fontsize=8)
        _time_panel(mid, res, 0, None)
        mid.set_title("sagittal CoM and ZMP (support-sole frame)", fontsize=12)
        _disturbance_panel(bottom, res, 0)
    fig.suptitle("Fig. 4 in DART: ramps of unknown slope (terrain: same scale on both axes)",
                 fontsize=14)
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

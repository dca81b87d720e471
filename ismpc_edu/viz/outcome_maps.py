"""Draw an outcome map of :mod:`ismpc_edu.dart.outcome_maps`: nominal and robust side
by side, one square per run.

Colours: green, walked 10 s with every QP feasible; yellow, walked with some QP
infeasible (the count is written in the square); red, fell (the fall time in s is
written).  Every square carries the ``gid`` ``"cell:<controller>:<row>:<col>"`` so that
tests can read what is drawn.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.patches import Rectangle

from ismpc_edu.dart.outcome_maps import cell_kind, outcome_counts

__all__ = ["plot_outcome_map", "COLOURS", "AXIS_LABELS"]

#: Square colours: walked clean, walked with infeasible QPs, fell.
COLOURS = {"clean": "#4caf50", "infeasible": "#fdd835", "fell": "#e53935"}
#: Axis names as the notebooks say them.
AXIS_LABELS = {"phase": "push phase (0 lift-off, 0.8 mid double support)",
               "noise_seed": "sensor-noise seed", "course_seed": "ramps course seed",
               "loop": "loop (estimate, or blend gain per tick)",
               "setting": "loop setting (--set)", "force": "push force (N), 0.3 s"}


def plot_outcome_map(entry: dict, fig=None, title: str | None = None):
    """Draw the map ``entry`` (one value of :func:`~ismpc_edu.dart.outcome_maps.load_maps`);
    returns the figure."""
    spec = entry["spec"]
    rows, cols = list(spec["row_values"]), list(spec["col_values"])
    if fig is None:
        fig = plt.figure(figsize=(7.6, 0.55 * len(rows) + 1.6), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    for ax, ctrl in zip(axes, ("nominal", "robust"), strict=True):
        for c in entry["cells"]:
            if c["controller"] != ctrl:
                continue
            i, j = rows.index(c["row"]), cols.index(c["col"])
            kind = cell_kind(c)
            ax.add_patch(Rectangle((j - 0.45, i - 0.45), 0.9, 0.9, color=COLOURS[kind],
                                   gid=f"cell:{ctrl}:{c['row']}:{c['col']}"))
            if kind == "fell":
                text = f"{c['fall_time']:.1f}"
            else:
                text = str(c["infeasible"]) if c["infeasible"] else ""
            ax.text(j, i, text, ha="center", va="center", fontsize=8)
        ax.set_xlim(-0.5, len(cols) - 0.5)
        ax.set_ylim(len(rows) - 0.5, -0.5)
        ax.set_xticks(range(len(cols)), [str(v) for v in cols])
        ax.set_yticks(range(len(rows)), [str(v) for v in rows])
        ax.set_xlabel(AXIS_LABELS.get(spec["cols"], spec["cols"]), fontsize=8)
        n = outcome_counts(entry, ctrl)
        ax.set_title(f"{ctrl}: {n['clean'] + n['infeasible']}/{sum(n.values())} walk",
                     fontsize=9)
        ax.set_aspect("equal")
    axes[0].set_ylabel(AXIS_LABELS.get(spec["rows"], spec["rows"]), fontsize=8)
    fig.suptitle(title or f"{spec['config']}, {spec['scenario']}: green walks, yellow "
                 "walks with infeasible QPs (count), red falls (time, s)", fontsize=9)
    return fig

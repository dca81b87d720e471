"""Maps from a sweep table: a metric over two parameters, one panel per facet value.

:func:`map_table` aggregates a metric over the runs of each ``(x, y)`` cell of a facet
(mean over seeds and any other axis; a boolean metric becomes the fraction of runs where
it is true), and :func:`plot_map` draws it as a heat map with the value written in each
cell, one panel per value of ``facet`` (the controller by default). Only runs with
``status == "ok"`` enter a map; the panels say how many runs failed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ismpc_edu.core.exceptions import ParameterError

AGGREGATES = ("mean", "max", "min", "median", "sum")
#: Metrics where a high value is good (drawn green); the others are drawn red when high.
HIGH_IS_GOOD = ("internally_stable", "feasible", "steps_completed")


def is_boolean(col: pd.Series) -> bool:
    """Whether a column holds booleans (with holes for failed runs)."""
    vals = col.dropna()
    return len(vals) > 0 and all(isinstance(v, (bool, np.bool_)) for v in vals)


def _check_columns(table: pd.DataFrame, names: Sequence[str | None]) -> None:
    for n in names:
        if n is not None and n not in table.columns:
            raise ParameterError(f"column {n!r} is not in the table; columns: "
                                 f"{sorted(map(str, table.columns))}")


def _numeric(col: pd.Series, metric: str) -> pd.Series:
    vals = col.map(lambda v: float(v) if v is not None and not isinstance(v, str) else np.nan)
    if col.notna().any() and vals.isna().all():
        raise ParameterError(f"metric {metric!r} is not numeric or boolean "
                             f"(e.g. {col.dropna().iloc[0]!r})")
    return vals.astype(float)


def map_table(table: pd.DataFrame, x: str, y: str, metric: str,
              facet: str | None = "controller", agg: str = "mean") -> dict[object, pd.DataFrame]:
    """Per facet value, a DataFrame indexed by ``y`` with one column per ``x`` value: the
    ``agg`` of ``metric`` over the ok runs of each cell (NaN where no run is ok).

    Raises
    ------
    ParameterError
        For a column not in the table, a non-numeric metric, or an unknown ``agg``.
    """
    if agg not in AGGREGATES:
        raise ParameterError(f"agg must be one of {AGGREGATES}, got {agg!r}")
    _check_columns(table, (x, y, metric, facet, "status"))
    ok = table[table["status"] == "ok"].copy()
    ok["_v"] = _numeric(ok[metric], metric)
    xs = sorted(table[x].dropna().unique())
    ys = sorted(table[y].dropna().unique())
    facets = [None] if facet is None else list(pd.unique(table[facet]))
    out: dict[object, pd.DataFrame] = {}
    for fv in facets:
        sub = ok if facet is None else ok[ok[facet] == fv]
        grid = sub.groupby([y, x])["_v"].agg(agg).unstack(x) if len(sub) else pd.DataFrame()
        out[fv] = grid.reindex(index=ys, columns=xs)
    return out


def plot_map(table: pd.DataFrame, x: str, y: str, metric: str,
             facet: str | None = "controller", agg: str = "mean", cmap: str | None = None,
             vmin: float | None = None, vmax: float | None = None, annotate: bool = True,
             title: str | None = None):
    """Heat map of ``metric`` over ``(x, y)``, one panel per ``facet`` value.

    Cells are the ``agg`` (default: mean) of the metric over the ok runs with that x and y
    (over seeds and any other axis); a boolean metric is the fraction of runs where it is
    true (scale 0 to 1). One colour scale for all panels: green is good (low values, or
    high ones for :data:`HIGH_IS_GOOD`). Returns the matplotlib Figure.
    """
    import matplotlib.pyplot as plt

    from ismpc_edu.sim.plots import PROJECTOR_STYLE, hide_figure_header

    grids = map_table(table, x, y, metric, facet, agg)
    boolean = metric in table.columns and is_boolean(table[metric])
    if boolean and agg == "mean":
        vmin = 0.0 if vmin is None else vmin
        vmax = 1.0 if vmax is None else vmax
    cmap = cmap or ("RdYlGn" if metric in HIGH_IS_GOOD else "RdYlGn_r")
    allv = np.concatenate([g.to_numpy(dtype=float).ravel() for g in grids.values()])
    finite = allv[np.isfinite(allv)]
    lo = vmin if vmin is not None else (float(finite.min()) if finite.size else 0.0)
    hi = vmax if vmax is not None else (float(finite.max()) if finite.size else 1.0)
    if hi <= lo:
        hi = lo + 1.0
    n = len(grids)
    with plt.rc_context(PROJECTOR_STYLE):
        fig, axes = plt.subplots(1, n, figsize=(5.2 * n + 1.2, 4.6), squeeze=False,
                                 layout="constrained")
        hide_figure_header(fig)
        im = None
        for ax, (fv, g) in zip(axes[0], grids.items(), strict=True):
            data = g.to_numpy(dtype=float)
            ax.grid(False)
            im = ax.imshow(data, origin="lower", aspect="auto", cmap=cmap, vmin=lo, vmax=hi,
                           interpolation="nearest")
            ax.set_xticks(range(g.shape[1]), [f"{v:g}" if isinstance(v, float) else str(v)
                                              for v in g.columns])
            ax.set_yticks(range(g.shape[0]), [f"{v:g}" if isinstance(v, float) else str(v)
                                              for v in g.index])
            ax.set_xlabel(x)
            ax.set_ylabel(y)
            sub = table if facet is None else table[table[facet] == fv]
            bad = int((sub["status"] != "ok").sum())
            head = "all runs" if facet is None else f"{facet} = {fv}"
            ax.set_title(head + (f" ({bad} failed)" if bad else ""))
            if annotate and data.size <= 400:
                for (i, j), v in np.ndenumerate(data):
                    if np.isfinite(v):
                        ax.text(j, i, f"{v:.3g}", ha="center", va="center", fontsize=10,
                                color="k")
        what = (f"fraction of runs with {metric}" if boolean and agg == "mean"
                else f"{metric} ({agg} per cell)")
        fig.colorbar(im, ax=list(axes[0]), label=what)
        fig.suptitle(title or f"{metric} over {x} x {y}")
    return fig

"""The map of where Eq. (20) and the exact (22)/(23) can hold, with the measured band.

For each ``delta`` (the controller re-solved every delta) the largest band of disturbance
``Delta`` for which one ``r <= d / (2 T_c)`` satisfies (A12), against ``T_c``
(:func:`ismpc_edu.dart.certification.satisfiability_map`, ``band_tolerable``: w_m constant,
Prop. 2; dashed: w_m rate-limited). Horizontal lines: the band the DART loop was
measured to inject, times the margin, for the certified loop and (if given) another.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ismpc_edu.core.params import preset
from ismpc_edu.dart.certification import MARGIN, certified_gait, satisfiability_map

__all__ = ["plot_certification_map"]


def plot_certification_map(ax=None, deltas=(0.01, 0.02, 0.05, 0.1),
                           other_band: tuple[str, float] | None = None,
                           nominal_rows: list[dict] | None = None):
    """Draw the map on ``ax`` (a new figure if None); returns the figure.

    ``other_band``: ``(label, measured band in m/s^2)`` of another loop to mark.
    ``nominal_rows``: :func:`~ismpc_edu.dart.certification.nominal_infeasible_by_horizon`;
    the control horizons where nominal IS-MPC cannot walk undisturbed on the exact LIP
    (delta 0.01 s) are shaded grey (``gid`` ``"nominal-infeasible"``).
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    else:
        fig = ax.figure
    rows = satisfiability_map(preset("nao_dart"), deltas=deltas, delta_max_values=(0.08,))
    for de in deltas:
        sel = sorted((r for r in rows if r["delta"] == de), key=lambda r: r["control_horizon"])
        tc = np.array([r["control_horizon"] for r in sel])
        line, = ax.plot(tc, [r["band_tolerable"] for r in sel], marker="o", ms=3,
                        label=f"delta = control_dt = {de:g} s")
        ax.plot(tc, [r["band_tolerable_limited"] for r in sel], ls="--", lw=1,
                color=line.get_color())
    g, cert = certified_gait()
    ax.axhline(cert.delta_ramps, color="k", lw=1.2,
               label=f"ramps band measured x {MARGIN:g} (certified loop)")
    ax.axhline(cert.delta_push, color="0.4", lw=1.0, ls=":",
               label=f"push band measured x {MARGIN:g} (certified loop)")
    if other_band is not None:
        ax.axhline(MARGIN * other_band[1], color="tab:red", lw=1.2,
                   label=f"{other_band[0]} x {MARGIN:g}")
    ax.plot([g.control_horizon], [cert.delta_ramps], "k*", ms=12, label="certified preset")
    if nominal_rows:
        bad = [r["control_horizon"] for r in nominal_rows if r["infeasible_steps"] > 0]
        for i, tc in enumerate(bad):
            ax.axvspan(tc - 0.025, tc + 0.025, color="0.85", zorder=0,
                       gid="nominal-infeasible",
                       label="nominal infeasible undisturbed (LIP)" if i == 0 else None)
        one = preset("one_gait")
        ax.axvline(one.control_horizon, color="k", ls="-.", lw=1.2,
                   label=f"one_gait preset, T_c = {one.control_horizon:g} s")
    ax.set_xlabel("control horizon T_c (s)")
    ax.set_ylabel("largest band Delta (m/s^2)")
    ax.set_title("where (20) and the exact (22)/(23) hold, d = 0.05 m (dashed: w_m "
                 "rate-limited)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig

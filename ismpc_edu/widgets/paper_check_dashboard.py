"""Notebook 06 dashboard: the paper check, recomputed for other d, T_c and delta.

The table of :func:`ismpc_edu.studies.paper_check.section_iv_checks` is recomputed for the gait
parameters the sliders set, so a student can see what it would take for the paper's
slopes (r = 0.071 and 0.035) to respect Eq. (20), and how the bounds (22)-(23) move.
"""

from __future__ import annotations

from dataclasses import dataclass

import ipywidgets as widgets

from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.params import GaitParams, preset
from ismpc_edu.sim.tables import checks_html, details_html
from ismpc_edu.widgets.dashboard import CONTROLS_WIDTH, dashboard_layout, html_status, slider


@dataclass
class PaperCheckSnapshot:
    """Last recomputation: the gait, the checks, and the two bounds of Sect. IV."""

    gait: GaitParams
    checks: list
    r_push: float
    r_ramps: float
    r_max: float


class PaperCheckExplorer:
    """Sliders for d, T_c and delta; the checks table and the bounds, recomputed.

    Attributes
    ----------
    zmp_box, control_horizon, delta : FloatSlider
    last : PaperCheckSnapshot
    error : str or None
    """

    def __init__(self) -> None:
        base = preset("paper")
        self.zmp_box = slider("d [m]", base.zmp_box, 0.02, 0.2, 0.005, ".3f", False)
        self.control_horizon = slider("T_c [s]", base.control_horizon, 0.2, 2.0, 0.05, ".2f",
                                      False)
        self.delta = widgets.Dropdown(options=[0.025, 0.05, 0.1], value=base.delta,
                                      description="δ [s]",
                                      style={"description_width": "105px"},
                                      layout=widgets.Layout(width=f"{CONTROLS_WIDTH - 10}px"))
        self.table = widgets.HTML()
        self.status = widgets.HTML()
        self.error: str | None = None
        self._baseline: list | None = None
        self.changed: list = []
        self.n_updates = 0
        for c in (self.zmp_box, self.control_horizon, self.delta):
            c.observe(lambda _ch: self.update(), names="value")
        self.widget = dashboard_layout([self.zmp_box, self.control_horizon, self.delta],
                                       self.table, self.status)
        self.update()

    def gait(self) -> GaitParams:
        d = float(self.delta.value)
        tc = round(round(float(self.control_horizon.value) / d) * d, 6)
        box = float(self.zmp_box.value)
        base = preset("paper")
        # a larger ZMP box needs a larger sole (the box must fit in it)
        return base.replace(zmp_box=box, sole_length=max(base.sole_length, box),
                            sole_width=max(base.sole_width, box), delta=d,
                            control_horizon=tc, control_dt=min(0.01, d),
                            preview_horizon=max(2.0, tc))

    def update(self) -> None:
        from ismpc_edu.studies.paper_check import section_iv_checks

        try:
            g = self.gait()
        except Exception as exc:  # noqa: BLE001 - shown to the user
            self.error = str(exc)
            self.status.value = html_status([("parameters", self.error, False)])
            return
        self.error = None
        checks = section_iv_checks(g)
        b1 = restriction_slope_bounds(g, 0.08, 1)
        b2 = restriction_slope_bounds(g, 0.28, 2)
        self.last = PaperCheckSnapshot(g, checks, b1.r_min, b2.r_min, b1.r_max)
        # only what the sliders change: the rows that differ from the paper's setting
        # (the notebook shows that table above); the whole table stays one click away
        if self._baseline is None:
            self._baseline = section_iv_checks(preset("paper"))
        changed = [c for c, b in zip(checks, self._baseline, strict=True)
                   if (c.ours, c.agrees) != (b.ours, b.agrees)]
        self.changed = changed
        head = (checks_html(changed) if changed else
                "<p><i>the paper's setting: every row as in the table above; move a "
                "slider</i></p>")
        self.table.value = head + details_html(f"all {len(checks)} rows for these values",
                                               checks_html(checks))
        self.status.value = html_status([
            ("r_min push (22)", f"{b1.r_min:.4f} m/s", b1.satisfiable),
            ("r_min ramps (23)", f"{b2.r_min:.4f} m/s", b2.satisfiable),
            ("r_max = d/(2T_c) (20)", f"{b1.r_max:.4f} m/s", None),
            ("rows agreeing with the paper", f"{sum(c.agrees for c in checks)} of {len(checks)}",
             None),
        ])
        self.n_updates += 1

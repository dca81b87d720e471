"""Notebook 05 dashboard: Props. 1-2 put to the test over many LIP runs.

A button runs :func:`ismpc_edu.studies.lip_runs.infeasibility_sweep` over a grid of
(Delta^max, r) for random and worst-case members of the class (11)-(12), with a progress
bar; the figure (fraction of runs with an infeasible QP, one panel per kind, with r_min
of (22)/(23) and r_max of (20) on top) and the table (below / at / above r_min) are
updated in place.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import ipywidgets as widgets
import numpy as np

from ismpc_edu.core.feasibility import restriction_slope_bounds
from ismpc_edu.core.params import GaitParams, preset
from ismpc_edu.sim.tables import rows_html
from ismpc_edu.studies.lip_runs import SweepResult, infeasibility_sweep
from ismpc_edu.widgets.dashboard import (
    CONTROLS_WIDTH,
    Dashboard,
    FigurePane,
    dashboard_layout,
    figure_size,
    html_status,
    new_figure,
    set_limits,
)

#: The settings a teacher can pick: the paper's, and the one where (22)-(23) can be met
#: and the MPC is re-solved every delta as in the proof (see ismpc_edu.studies.paper_check).
SETTINGS: dict[str, dict[str, float]] = {
    "paper: T_c = 1 s, MPC at 100 Hz": {},
    "short: T_c = 0.2 s, MPC every δ": {"control_horizon": 0.2, "control_dt": 0.05,
                                        "initial_double_support": 2.0},
    "short: T_c = 0.2 s, MPC at 100 Hz": {"control_horizon": 0.2,
                                          "initial_double_support": 2.0},
}


def setting_gait(name: str) -> GaitParams:
    """The gait parameters of a :data:`SETTINGS` entry."""
    return preset("paper").replace(**SETTINGS[name])


class SweepDashboard(Dashboard):
    """Run the sweep from a button; see the infeasible QPs below, at and above r_min.

    Parameters
    ----------
    dm_factors : sequence of float
        Delta^max values as multiples of the tolerable Delta^max of the chosen
        proposition (printed form), so that the grid straddles the satisfiable range.
    r_factors : sequence of float
        Slopes as multiples of r_min.
    seeds : int
        Seeds per grid point and kind.
    duration : float
        Length of each run (s).

    Attributes
    ----------
    setting, proposition, form : ToggleButtons / Dropdown
    n_seeds : IntSlider
    run_button : Button
    progress : IntProgress
    last : SweepResult or None
    """

    def __init__(self, dm_factors: Sequence[float] = (0.25, 0.5, 1.0, 1.5, 3.0),
                 r_factors: Sequence[float] = (0.0, 0.5, 0.9, 1.0, 1.1, 1.5),
                 seeds: int = 2, duration: float = 8.0) -> None:
        super().__init__()
        self.dm_factors = tuple(dm_factors)
        self.r_factors = tuple(r_factors)
        self.duration = float(duration)
        self.setting = widgets.Dropdown(options=list(SETTINGS), value=list(SETTINGS)[1],
                                        description="setting",
                                        style={"description_width": "80px"},
                                        layout=widgets.Layout(width=f"{CONTROLS_WIDTH - 10}px"))
        half = {"button_width": f"{CONTROLS_WIDTH // 2 - 12}px"}
        self.proposition = widgets.ToggleButtons(
            options=[("Prop. 1", 1), ("Prop. 2", 2)], value=2,
            tooltips=["varying mid-range w_m (Eq. 22)", "constant mid-range w_m (Eq. 23)"],
            style=half)
        self.form = widgets.ToggleButtons(options=[("r_min as printed", "paper"),
                                                   ("r_min exact", "exact")], value="paper",
                                           style=half)
        self.n_seeds = widgets.IntSlider(value=int(seeds), min=1, max=10, description="seeds",
                                         style={"description_width": "80px"},
                                         layout=widgets.Layout(width=f"{CONTROLS_WIDTH - 10}px"))
        self.run_button = widgets.Button(description="Run sweep", button_style="success",
                                         icon="play")
        self.run_button.on_click(lambda _b: self.run())
        self.progress = widgets.IntProgress(value=0, min=0, max=1, description="runs",
                                            style={"description_width": "50px"})
        self.table = widgets.HTML()
        self.last: SweepResult | None = None
        fig, axes = new_figure(figure_size(840, 360), 1, 2)
        self.fig, self.axes = fig, axes
        self.scatters = {}
        self.rmin_lines = {}
        self.rmax_lines = {}
        for ax, kind in zip(axes[0], ("random", "worst"), strict=True):
            sc = ax.scatter([], [], c=[], cmap="RdYlGn_r", vmin=0, vmax=1, s=160,
                            edgecolors="k",
                            label="runs (colour: fraction infeasible; blue edge: guaranteed)")
            self.scatters[kind] = sc
            self.rmin_lines[kind], = ax.plot([], [], "b-", lw=2.5, label="$r_{min}$")
            self.rmax_lines[kind] = ax.axhline(0.025, color="k", ls="--", lw=2,
                                               label="$r_{max}$ (20)")
            ax.set_title(f"{kind} class members: runs with an infeasible QP")
            ax.set_xlabel(r"$\Delta^{max}$ [m/s$^2$]")
            ax.set_ylabel("r [m/s]")
            ax.legend(loc="upper left", fontsize=8)
        fig.colorbar(self.scatters["worst"], ax=axes[0, 1], label="fraction of runs")
        fig.tight_layout(pad=0.4)
        self.pane = FigurePane(fig, [*self.scatters.values(), *self.rmin_lines.values(),
                                     *self.rmax_lines.values()], legends=True)
        self.progress.layout = widgets.Layout(width=f"{CONTROLS_WIDTH - 10}px")
        self.widget = dashboard_layout(
            [self.setting, self.n_seeds, self.proposition, self.form, self.run_button,
             self.progress], self.pane.widget, self.status, [self.table])
        self.status.value = html_status([("sweep", "press Run sweep", None)])

    def grid(self) -> tuple[GaitParams, np.ndarray]:
        """Gait of the setting and the Delta^max grid for the chosen proposition."""
        g = setting_gait(self.setting.value)
        tol = restriction_slope_bounds(g, 0.1, int(self.proposition.value)).delta_max_tolerable
        return g, np.round(tol * np.asarray(self.dm_factors), 4)

    def _on_progress(self, done: int, total: int) -> None:
        self.progress.max = total
        self.progress.value = done

    def run(self) -> SweepResult:
        """Run the sweep now (what the button does) and redraw."""
        return self._run_from_button(self.run_button)

    def compute(self) -> None:
        g, dm = self.grid()
        self.last = infeasibility_sweep(
            g, delta_max=dm, r_factors=self.r_factors, seeds=tuple(range(self.n_seeds.value)),
            proposition=int(self.proposition.value), duration=self.duration,
            form=self.form.value, progress=self._on_progress)

    def draw(self) -> None:
        s = self.last
        assert s is not None
        dm = np.repeat(s.delta_max[:, None], s.r.shape[1], axis=1)
        for kind in ("random", "worst"):
            sc = self.scatters[kind]
            if kind in s.kinds:
                sc.set_offsets(np.column_stack([dm.ravel(), s.r.ravel()]))
                sc.set_array(s.fraction_infeasible(kind).ravel())
                # points where the proposition guarantees feasibility: thick blue edge
                gu = s.guaranteed().ravel()
                sc.set_edgecolors(np.where(gu[:, None], [[0.0, 0.2, 1.0, 1.0]],
                                           [[0.0, 0.0, 0.0, 1.0]]))
                sc.set_linewidths(np.where(gu, 3.5, 1.0))
            self.rmin_lines[kind].set_data(s.delta_max, s.r_min)
            self.rmax_lines[kind].set_ydata([s.r_max, s.r_max])
        x_hi = float(s.delta_max.max()) * 1.1
        y_hi = max(float(np.max(s.r)), s.r_max) * 1.1
        for ax in self.axes[0]:
            set_limits(self.pane, ax, xlim=(0.0, x_hi), ylim=(0.0, y_hi))
        ce = s.counterexamples()
        tab = s.table()
        self.table.value = rows_html(tab)
        eq = "22" if s.proposition == 1 else "23"
        self.status.value = html_status([
            ("runs", f"{s.n_runs} in {s.wall_s:.1f} s", None),
            (f"r_min (Eq. {eq}, {s.form})", ", ".join(f"{x:.4f}" for x in s.r_min), None),
            ("r_max (Eq. 20)", f"{s.r_max:.4f}", None),
            ("guaranteed runs losing feasibility", str(len(ce)), len(ce) == 0),
            ("runs with an infeasible QP", str(int((s.infeasible > 0).sum())), None),
        ])

    def _ipython_display_(self) -> None:  # pragma: no cover - needs a front end
        from IPython.display import display

        display(self.widget)


def summary_rows(result: SweepResult) -> list[dict[str, Any]]:
    """The table of :meth:`SweepResult.table` (kept for the notebook's text)."""
    return result.table()

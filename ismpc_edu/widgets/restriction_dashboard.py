"""Notebook 04 dashboard: ZMP constraint restriction, robust region (21), Props. 1-2.

Sliders ``delta_max`` (Delta^max), ``r`` (slope of R(t) = r t), ``w_m`` (known constant
mid-range, e.g. a push), the restriction kind and the proposition drive four panels:

(a) Fig. 2 of the paper at ``t_k``: unrestricted ZMP bounds (5), the restricted bounds
    (18) of the QP at t_k (solid) and at t_{k+1} (dashed), and the ZMP the QP predicts;
(b) the bounds of Props. 1-2 on r, Eqs. (22)-(23), against Delta^max, with r_max of
    (20) and the current (Delta^max, r);
(c) the LIP closed loop on the lateral axis: ZMP bounds, ZMP, CoM, x_u and the robust
    feasibility region (21) (shifted by -w_m / eta^2), with every infeasible QP marked;
(d) the disturbance w, its mid-range w_m and the band w_m +- Delta^max of Eqs. (11)-(12).

Optionally a MeshCat view (:class:`~ismpc_edu.widgets.lip3d.LipScene`) shows the CoM,
ZMP, bounds and push at ``t_k``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import ipywidgets as widgets
import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import (
    RestrictionBounds,
    RestrictionMargin,
    feasibility_region,
    restriction_margin,
    restriction_slope_bounds,
)
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.sim.plots import COLOURS
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.sim.scenario_disturbances import MidrangeDisturbance
from ismpc_edu.sim.simulate import LoopOptions, simulate_lip
from ismpc_edu.widgets.dashboard import (
    CONTROLS_WIDTH,
    Dashboard,
    FigurePane,
    dashboard_layout,
    figure_size,
    html_status,
    new_figure,
    nice_limits,
    set_limits,
    slider,
)

AXIS = 1  # the lateral (y) axis: the push of Sim. 1 acts on it
FIGURE_W = 840  # figure width in pixels (fits beside the controls at 1280 x 720)
GOOD, BAD = "#2ca02c", "#d62728"  # the current point: guarantee holds / does not


@dataclass
class RestrictionSnapshot:
    """What the dashboard computed last (for tests and for the notebook text).

    Attributes
    ----------
    bounds : RestrictionBounds
        Eq. (22) or (23) for the current Delta^max and proposition.
    margin : RestrictionMargin
        Inequality (24) checked numerically for the current restriction (any kind).
    guaranteed : bool
        The proposition's sufficient condition holds for the current restriction.
    region_at_tk : (2,) ndarray
        Robust feasibility region (21) on y at ``t_k`` (lower, upper).
    region_shift : float
        ``-w_m^k / eta^2`` with the mid-range the controller used at ``t_k``
        (``w_m_at_tk``): how the mid-range moves the region (m).
    region_at_tk_without_wm : (2,) ndarray
        The same region for the same state with ``w_m = 0`` (library
        :func:`~ismpc_edu.core.feasibility.feasibility_region`): the difference is the shift.
    restricted_tk, restricted_tk1 : (C, 2) ndarrays
        Restricted bounds (lower, upper columns) on y at the samples of the QPs at t_k
        and t_{k+1}.
    result : SimulationResult
        The closed loop.
    infeasible_steps : int
        Ticks with an infeasible QP.
    """

    bounds: RestrictionBounds
    margin: RestrictionMargin
    guaranteed: bool
    region_at_tk: np.ndarray
    region_shift: float
    region_at_tk_without_wm: np.ndarray
    w_m_at_tk: float
    restricted_tk: np.ndarray
    restricted_tk1: np.ndarray
    predicted_zmp: np.ndarray
    result: SimulationResult
    infeasible_steps: int


class RestrictionDashboard(Dashboard):
    """ZMP restriction, robust feasibility region and Props. 1-2, live.

    Parameters
    ----------
    gait : GaitParams
        Defaults to the paper's preset.
    duration : float
        Length of the LIP closed loop (s).
    show_3d : bool
        Add a MeshCat view of the LIP at t_k.
    meshcat_backend : str
        ``"widget"`` (live, over the kernel connection) or ``"memory"`` (tests).
    continuous : bool
        Update while a slider is dragged (True) or on release.

    Attributes
    ----------
    delta_max, r, w_m, t_k : ipywidgets.FloatSlider
    kind : ipywidgets.Dropdown
    proposition : ipywidgets.ToggleButtons
    worst_case : ipywidgets.Checkbox
    last : RestrictionSnapshot
    """

    def __init__(self, gait: GaitParams | None = None, duration: float = 5.0,
                 show_3d: bool = True, meshcat_backend: str = "widget",
                 continuous: bool = True, seed: int = 0) -> None:
        super().__init__()
        self.gait = gait or preset("paper")
        self.duration = float(duration)
        self.seed = int(seed)
        self.plan = FootstepPlan.generate(self.gait)
        self.v_max = float(self.plan.max_centre_speed().max())
        g = self.gait
        self.r_max = g.zmp_box / (2 * g.control_horizon)
        b0 = restriction_slope_bounds(g, 0.02, 1, self.v_max)
        self.delta_max = slider("Δmax [m/s²]", 0.02, 0.0, 0.3, 0.005, continuous=continuous)
        self.r = slider("r [m/s]", round(b0.r_min, 3), 0.0, 0.08, 0.001, ".3f", continuous)
        # the mid-range the class member starts from; with Prop. 1 it then varies by up
        # to Delta^max per delta (12), so w_m^k at t_k differs from this value
        self.w_m = slider("w_m(0) [m/s²]", 0.0, -1.0, 1.0, 0.01, ".2f", continuous)
        self.t_k = slider("t_k [s]", 3.0, 0.0, self.duration - g.delta, 0.01, ".2f",
                          continuous)
        self.kind = widgets.Dropdown(options=["linear", "saturated", "exponential", "none"],
                                     value="linear", description="R(t)",
                                     style={"description_width": "105px"},
                                     layout=widgets.Layout(width=f"{CONTROLS_WIDTH - 10}px"))
        half = {"button_width": f"{CONTROLS_WIDTH // 2 - 12}px"}
        self.proposition = widgets.ToggleButtons(
            options=[("Prop. 1 · Eq. 22", 1), ("Prop. 2 · Eq. 23", 2)], value=1,
            tooltips=["varying mid-range w_m", "constant mid-range w_m"], style=half)
        self.worst_case = widgets.Checkbox(value=True, description="worst-case Δw",
                                           indent=False)
        self.form = widgets.ToggleButtons(
            options=[("bound as printed", "paper"), ("exact bound", "exact")],
            tooltips=["Eqs. (22)-(23) as printed", "x_z^k a state of the QP "
                      "(docs/paper_check.md)"], value="paper", style=half)
        self.set_r_min = widgets.Button(description="r ← r_min", button_style="info")
        self.set_r_min.on_click(self._on_set_r_min)
        self._watch(self.delta_max, self.r, self.w_m, self.t_k, self.kind, self.proposition,
                    self.worst_case, self.form)
        self._build_figure()
        self.scene3d = None
        if show_3d:
            from ismpc_edu.widgets.lip3d import LipScene

            self.scene3d = LipScene(backend=meshcat_backend, height=320)
            self.scene3d.set_plan(self.plan, g)
        controls = [self.delta_max, self.r, self.set_r_min, self.w_m, self.t_k, self.kind,
                    self.worst_case, self.proposition, self.form]
        below = []
        if self.scene3d is not None and meshcat_backend == "widget":
            # 560 x 320: the browser renders it in software where there is no GPU, and
            # its cost grows with the pixels (measured: 840 px wide delayed the figure)
            self.scene3d.widget.layout = widgets.Layout(width="560px")
            below.append(self.scene3d.panel)
        self.widget = dashboard_layout(controls, self.pane.widget, self.status, below)
        self._loop_key: tuple | None = None
        self._path_stale = True
        self.update()

    # ------------------------------------------------------------------ figure
    def _build_figure(self) -> None:
        g = self.gait
        fig, axes = new_figure(figure_size(FIGURE_W, 560), 2, 2)
        self.fig, self.axes = fig, axes
        ax_a, ax_b, ax_c, ax_d = axes.ravel()
        # (a) Fig. 2
        ax_a.set_title("(a) restricted ZMP constraint (18) at $t_k$, $t_{k+1}$ (Fig. 2)")
        self.a_lo, = ax_a.plot([], [], color="#1f4e9c", lw=2.5, label="bounds (5)")
        self.a_hi, = ax_a.plot([], [], color="#1f4e9c", lw=2.5)
        self.a_rlo, = ax_a.plot([], [], color="#d62728", lw=2.5, label="restricted at $t_k$")
        self.a_rhi, = ax_a.plot([], [], color="#d62728", lw=2.5)
        self.a_rlo1, = ax_a.plot([], [], color="#d62728", lw=1.8, ls="--",
                                 label="restricted at $t_{k+1}$")
        self.a_rhi1, = ax_a.plot([], [], color="#d62728", lw=1.8, ls="--")
        self.a_pred, = ax_a.plot([], [], color="k", lw=1.8, marker=".", label="predicted ZMP")
        ax_a.set_xlabel(r"$t - t_k$ [s]")
        ax_a.set_ylabel("y [m]")
        ax_a.set_xlim(-0.2, g.control_horizon + 0.3)
        half = g.step_width / 2 + g.zmp_box / 2
        ax_a.set_ylim(-half - 0.015, half + 0.03)
        ax_a.legend(loc="upper right", fontsize=8, ncol=2)
        # (b) bounds of Props. 1-2
        self._dm_grid = np.linspace(0.0, 0.3, 61)
        ax_b.set_title("(b) bounds on r: Props. 1-2")
        self.b_p1, = ax_b.plot([], [], color="#1f77b4", label="$r_{min}$ (22)")
        self.b_p2, = ax_b.plot([], [], color="#2ca02c", label="$r_{min}$ (23)")
        ax_b.axhline(self.r_max, color="k", ls="--", label="$r_{max}=d/(2T_c)$ (20)")
        self.b_tol = ax_b.axvline(0.0, color="#7f7f7f", ls=":", lw=2,
                                  label="tolerable Δmax")
        # the current (Delta^max, r) is green when the guarantee holds, red when not: one
        # legend entry for each colour (a legend in the cached background cannot change
        # colour without a full redraw)
        for colour, what in ((GOOD, "holds"), (BAD, "fails")):
            ax_b.plot([], [], "o", ms=11, mec="k", color=colour,
                      label=f"current (Δmax, r): guarantee {what}")
        self.b_point, = ax_b.plot([], [], "o", ms=12, mec="k", color=GOOD)
        ax_b.set_xlim(0, 0.3)
        ax_b.set_ylim(0, 0.08)
        ax_b.set_xlabel(r"$\Delta^{max}$ [m/s$^2$]")
        ax_b.set_ylabel("r [m/s]")
        self.b_legend = ax_b.legend(loc="upper left", fontsize=8)
        # (c) closed loop, lateral axis
        t = np.arange(0.0, self.duration, g.control_dt)
        lo, hi = self.plan.zmp_bounds(t)
        ax_c.set_title("(c) LIP closed loop (y): $x_u$ in the robust region (21)?")
        ax_c.plot(t, lo[:, AXIS], color=COLOURS["bounds"], lw=1.5, label="ZMP bounds (5)")
        ax_c.plot(t, hi[:, AXIS], color=COLOURS["bounds"], lw=1.5)
        self.c_rlo, = ax_c.plot([], [], color=COLOURS["region"], lw=1.5, ls="--",
                                label="region (21)")
        self.c_rhi, = ax_c.plot([], [], color=COLOURS["region"], lw=1.5, ls="--")
        self.c_zmp, = ax_c.plot([], [], color=COLOURS["zmp"], lw=2, label="ZMP")
        self.c_com, = ax_c.plot([], [], color=COLOURS["com"], lw=2, label="CoM")
        self.c_xu, = ax_c.plot([], [], color=COLOURS["xu"], lw=1.8, label="$x_u$")
        # infeasible QPs: ticks along the bottom edge, away from the legend (top)
        self.c_bad, = ax_c.plot([], [], "|", color=COLOURS["infeasible"], ms=10, mew=2,
                                label="infeasible QP")
        self.c_tk = ax_c.axvline(0.0, color="k", lw=1, alpha=0.6)
        span = g.step_width / 2 + g.zmp_box
        ax_c.set_ylim(-span - 0.08, span + 0.08)
        ax_c.set_xlim(0, self.duration)
        ax_c.set_xlabel("t [s]")
        ax_c.set_ylabel("y [m]")
        ax_c.legend(loc="upper left", ncol=3, fontsize=8)
        # (d) disturbance
        ax_d.set_title("(d) disturbance (11)-(12) on y")
        self.d_band_lo, = ax_d.plot([], [], color=COLOURS["w_hat"], lw=1, ls=":")
        self.d_band_hi, = ax_d.plot([], [], color=COLOURS["w_hat"], lw=1, ls=":",
                                    label=r"$w_m \pm \Delta^{max}$")
        self.d_w, = ax_d.plot([], [], color=COLOURS["w"], lw=1.2, label="w")
        self.d_wm, = ax_d.plot([], [], color=COLOURS["w_hat"], lw=2, label="$w_m$ (known)")
        ax_d.set_xlim(0, self.duration)
        ax_d.set_xlabel("t [s]")
        ax_d.set_ylabel("w [m/s$^2$]")
        ax_d.set_ylim(-0.5, 0.5)
        ax_d.legend(loc="upper left", fontsize=9, ncol=3)
        fig.tight_layout(pad=0.4)
        self.pane = FigurePane(fig, [
            self.a_lo, self.a_hi, self.a_rlo, self.a_rhi, self.a_rlo1, self.a_rhi1,
            self.a_pred, self.b_p1, self.b_p2, self.b_tol, self.b_point, self.c_rlo,
            self.c_rhi, self.c_zmp, self.c_com, self.c_xu, self.c_bad, self.c_tk,
            self.d_band_lo, self.d_band_hi, self.d_w, self.d_wm], legends=True)

    # ------------------------------------------------------------------ callbacks
    def _on_set_r_min(self, _button: Any = None) -> None:
        b = restriction_slope_bounds(self.gait, self.delta_max.value, self.proposition.value,
                                     self.v_max, form=self.form.value)
        self.r.value = min(max(b.r_min, self.r.min), self.r.max)

    def robust_params(self) -> RobustParams:
        """The RobustParams the sliders describe."""
        return RobustParams(delta_max=float(self.delta_max.value), restriction=self.kind.value,
                            r=float(self.r.value), proposition=int(self.proposition.value))

    def disturbance(self) -> MidrangeDisturbance:
        """The class member the sliders describe (mid-range known to the controller)."""
        return MidrangeDisturbance(
            w_m=float(self.w_m.value), delta_max=float(self.delta_max.value),
            delta=self.gait.delta, axis=AXIS, start=self.gait.initial_double_support,
            worst_case=bool(self.worst_case.value), varying=self.proposition.value == 1,
            seed=self.seed, duration=self.duration + 1.0, midrange_bound=0.5)

    def _loop_inputs(self) -> tuple:
        """Everything the closed loop depends on (all controls but t_k)."""
        return (float(self.delta_max.value), float(self.r.value), float(self.w_m.value),
                self.kind.value, int(self.proposition.value), bool(self.worst_case.value),
                self.form.value)

    def _compute_loop(self) -> None:
        """Bounds (22)/(23), margin (24) and the LIP closed loop for the current controls."""
        g = self.gait
        prop = int(self.proposition.value)
        dmax = float(self.delta_max.value)
        form = self.form.value
        bounds = restriction_slope_bounds(g, dmax, prop, self.v_max, form=form)
        # r_min is linear in Delta^max: two evaluations give the whole curve of panel (b)
        curves = {}
        for p in (1, 2):
            r0 = restriction_slope_bounds(g, 0.0, p, self.v_max, form=form).r_min
            r1 = restriction_slope_bounds(g, 1.0, p, self.v_max, form=form).r_min
            curves[p] = r0 + (r1 - r0) * self._dm_grid
        self._curves = curves
        rp = self.robust_params()
        # the previous loop's horizon store if this restriction has the same samples (a
        # move of Delta^max or w_m changes the disturbance only), else a new one
        prev = self._loop[4].builder if getattr(self, "_loop", None) is not None else None
        try:
            ctrl = ISMPC(g, self.plan, rp, builder=prev)
        except ParameterError:
            ctrl = ISMPC(g, self.plan, rp)
        margin = restriction_margin(g, ctrl.restriction, dmax, prop, self.v_max)
        beta = margin.beta
        if form == "exact":
            # only the samples after t_{k+1} can absorb the disturbance once x_z^{k+1} is
            # fixed by the model: the share (1 - e^{-eta delta}) / (eta delta) of beta
            # (see ismpc_edu.core.feasibility.beta_per_unit_slope)
            ed = g.eta * g.delta
            beta *= (1.0 - np.exp(-ed)) / ed
        self._beta = beta
        self._cover = margin.gamma_max + margin.mu_max
        self._beta_how = "integrated for R(t)"
        if self.kind.value == "linear":
            # the proposition itself: r_min (22)/(23) in the chosen form <= r <= r_max (20);
            # (24) is shown with the same beta (r times the closed form of (22)/(23)), so
            # that its colour and the guarantee's always agree
            r = float(self.r.value)
            guaranteed = bool(bounds.r_min <= r * (1 + 1e-9) and r <= bounds.r_max * (1 + 1e-9))
            self._beta = r * bounds.beta_per_r
            self._cover = bounds.gamma_max + bounds.mu_max
            self._beta_how = f"r × the β/r of ({'22' if prop == 1 else '23'})"
        else:
            # inequality (24) with beta integrated for this R(t), and Eq. (17)
            guaranteed = bool(beta >= margin.gamma_max + margin.mu_max and margin.respects_17)
        res = simulate_lip(g, ctrl, self.disturbance(),
                           LoopOptions(duration=self.duration, midrange_source="oracle"),
                           label="robust")
        self._loop = (bounds, margin, guaranteed, res, ctrl)
        self._path_stale = True  # the 3D view's CoM path must be sent again

    def compute(self) -> None:
        """The closed loop (only when a control other than t_k changed), then the QPs at
        t_k and t_{k+1}: moving t_k alone re-runs no simulation."""
        g = self.gait
        key = self._loop_inputs()
        if key != self._loop_key:
            self._compute_loop()
            self._loop_key = key
        bounds, margin, guaranteed, res, ctrl = self._loop
        tk = float(self.t_k.value)
        k = int(np.clip(round(tk / g.control_dt), 0, res.t.size - 1))
        tk = float(k * g.control_dt)
        hz = ctrl.builder.at(tk)
        hz1 = ctrl.builder.at(tk + g.delta)
        state = np.array([res.com[k], res.com_velocity[k], res.zmp[k]])
        if np.all(np.isfinite(state)):
            out = ctrl.step(tk, state, res.w_m[k])
            z_pred = state[2, AXIS] + ctrl.mats.integrator @ out.solution[:, AXIS]
            region = np.array([out.x_u_lower[AXIS], out.x_u_upper[AXIS]])
            free = feasibility_region(ctrl.builder, hz, state[2], np.zeros(2))
            region0 = np.array([free.lower[AXIS], free.upper[AXIS]])
        else:
            z_pred = np.full(g.C, np.nan)
            region = np.full(2, np.nan)
            region0 = np.full(2, np.nan)
        w_m_tk = float(res.w_m[k, AXIS]) if np.isfinite(res.w_m[k, AXIS]) else 0.0
        shift = -w_m_tk / g.eta**2
        self.last = RestrictionSnapshot(
            bounds=bounds, margin=margin, guaranteed=guaranteed, region_at_tk=region,
            region_shift=shift, region_at_tk_without_wm=region0, w_m_at_tk=w_m_tk,
            restricted_tk=np.column_stack([hz.lower[:, AXIS], hz.upper[:, AXIS]]),
            restricted_tk1=np.column_stack([hz1.lower[:, AXIS], hz1.upper[:, AXIS]]),
            predicted_zmp=np.concatenate([[state[2, AXIS]], z_pred]),
            result=res, infeasible_steps=int((~res.feasible.all(axis=1)).sum()))
        self._tk = tk
        self._ctrl = ctrl

    def draw(self) -> None:
        g, s = self.gait, self.last
        res = s.result
        tk = self._tk
        C, delta = g.C, g.delta
        # (a)
        tt = np.linspace(-0.2, g.control_horizon + 0.3, 150)
        lo, hi = self.plan.zmp_bounds(tk + tt)
        self.a_lo.set_data(tt, lo[:, AXIS])
        self.a_hi.set_data(tt, hi[:, AXIS])
        ts = delta * np.arange(1, C + 1)
        self.a_rlo.set_data(ts, s.restricted_tk[:, 0])
        self.a_rhi.set_data(ts, s.restricted_tk[:, 1])
        self.a_rlo1.set_data(ts + delta, s.restricted_tk1[:, 0])
        self.a_rhi1.set_data(ts + delta, s.restricted_tk1[:, 1])
        self.a_pred.set_data(delta * np.arange(C + 1), s.predicted_zmp)
        # (b)
        prop = s.bounds.proposition
        self.b_p1.set_data(self._dm_grid, self._curves[1])
        self.b_p2.set_data(self._dm_grid, self._curves[2])
        self.b_p1.set_linewidth(4 if prop == 1 else 1.5)
        self.b_p2.set_linewidth(4 if prop == 2 else 1.5)
        self.b_tol.set_xdata([s.bounds.delta_max_tolerable] * 2)
        self.b_point.set_data([self.delta_max.value], [min(self.r.value, 0.079)])
        self.b_point.set_color(GOOD if s.guaranteed else BAD)
        self.b_point.set_markeredgecolor("k")
        # (c)
        t = res.t
        self.c_rlo.set_data(t, res.region_lower[:, AXIS])
        self.c_rhi.set_data(t, res.region_upper[:, AXIS])
        self.c_zmp.set_data(t, res.zmp[:, AXIS])
        self.c_com.set_data(t, res.com[:, AXIS])
        self.c_xu.set_data(t, res.x_u[:, AXIS])
        bad = ~res.feasible[:, AXIS]
        ybottom = self.axes[1, 0].get_ylim()[0] + 0.012
        self.c_bad.set_data(t[bad], np.full(int(bad.sum()), ybottom))
        self.c_tk.set_xdata([tk, tk])
        # (d)
        wm = res.w_m[:, AXIS]
        dm = float(self.delta_max.value)
        self.d_w.set_data(t, res.w[:, AXIS])
        self.d_wm.set_data(t, wm)
        self.d_band_lo.set_data(t, wm - dm)
        self.d_band_hi.set_data(t, wm + dm)
        # symmetric limits in steps of 0.5: moving Delta^max or w_m rarely changes them
        # (a limit change re-renders and re-sends the background instead of lines only)
        wabs = max(abs(np.nanmin(res.w[:, AXIS])), abs(np.nanmax(res.w[:, AXIS])),
                   abs(float(self.w_m.value)) + dm) + 0.05
        set_limits(self.pane, self.axes[1, 1], ylim=nice_limits(-wabs, wabs, 0.5))
        # status
        b = s.bounds
        stable = res.internally_stable()  # the rest of summary() costs its convex hulls
        eq = "22" if b.proposition == 1 else "23"
        self.status.value = html_status([
            (f"r_min (Eq. {eq}, {self.form.value})", f"{b.r_min:.4f} m/s", None),
            ("r_max = d/(2T_c) (Eq. 20)", f"{b.r_max:.4f} m/s", None),
            ("tolerable Δmax", f"{b.delta_max_tolerable:.4f} m/s²", None),
            (f"β ({self._beta_how}) ≥ γmax + μmax (24)",
             f"{self._beta * 1e3:.4f} vs {self._cover * 1e3:.4f} mm",
             bool(self._beta >= self._cover * (1 - 1e-9))),
            ("R(t) ≤ d/2 (17)", "yes" if s.margin.respects_17 else "NO: box empty",
             s.margin.respects_17),
            ("guarantee of Prop. " + str(b.proposition), "holds" if s.guaranteed else
             "does not hold", s.guaranteed),
            ("region shift −w_m^k/η² at t_k", f"{s.region_shift * 1e3:+.1f} mm (w_m^k = "
             f"{s.w_m_at_tk:+.3f} m/s²" + (": Prop. 1's mid-range varies from w_m(0) by "
                                            "up to Δmax per δ, Eq. (12))" if b.proposition == 1
                                            else ", constant: Prop. 2)"), None),
            ("infeasible QPs", f"{s.infeasible_steps} of {res.t.size}",
             s.infeasible_steps == 0),
            ("internally stable", str(stable), stable),
            ("update", f"{self.timing.total_ms:.0f} ms (previous)", None),
        ])
        if self.VIEW_3D_FIRST:
            self._show_3d()

    #: send the 3D view's update before the figure's frame (True) or after it (False):
    #: measured in chromium (ismpc-edu bench --browser), sent after the figure the 3D
    #: message reached the page 14-42 ms after the figure's frame (the page draws and
    #: paints the figure first); sent before it, 3-16 ms before the figure, which it
    #: delays by the 3D update's kernel time (~1 ms) only
    VIEW_3D_FIRST = True

    def after_redraw(self) -> None:
        """The 3D view's update if it goes after the figure's frame, and its caption."""
        if self.scene3d is None:
            return
        if not self.VIEW_3D_FIRST:
            self._show_3d()
        self.scene3d.update_caption()

    def _show_3d(self) -> None:
        """The MeshCat view at t_k (the CoM path only when the closed loop changed), as
        one message; the caption follows in :meth:`after_redraw`."""
        if self.scene3d is None:
            return
        res, tk = self.last.result, self._tk
        hz = self._ctrl.builder.at(tk)
        with self.scene3d.batch(defer_caption=True):
            if self._path_stale:
                self.scene3d.set_path(res)
                self._path_stale = False
            self.scene3d.show(res, tk, (hz.lower[0], hz.upper[0]))


def restriction_dashboard(**kwargs: Any) -> RestrictionDashboard:
    """Build the notebook-04 dashboard (see :class:`RestrictionDashboard`)."""
    return RestrictionDashboard(**kwargs)

"""Notebook 02 dashboard: nominal IS-MPC, Eqs. (4)-(8), with sliders for T_c, T_p and timing.

Panels: (a) the QP at ``t_k`` on y: ZMP bounds (5), the predicted ZMP in the control
horizon T_c and the anticipative tail up to T_p (the conjectured ZMP of the stability
constraint (7)); (b) the closed loop on y with x_u and the feasibility region (8);
(c) the footsteps, ZMP and CoM in the ground plane; (d) the closed loop on x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.disturbances import Disturbance
from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import GaitParams, preset
from ismpc_edu.core.qp import stability_rhs
from ismpc_edu.sim.plots import COLOURS, draw_footsteps
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.sim.simulate import LoopOptions, simulate_lip
from ismpc_edu.widgets.dashboard import (
    Dashboard,
    FigurePane,
    dashboard_layout,
    figure_size,
    html_status,
    new_figure,
    nice_limits,
    slider,
)


@dataclass
class NominalSnapshot:
    """Last computed nominal IS-MPC run and QP.

    Attributes
    ----------
    gait : GaitParams
        Parameters of the run (T_c, T_p, timing from the sliders).
    result : SimulationResult
        Closed loop without disturbance.
    predicted_zmp : (C+1,) ndarray
        ZMP on y at t_k + i delta, i = 0..C, from the QP solution.
    tail_zmp : ndarray
        Conjectured ZMP on y from T_c to T_p (anticipative tail).
    rhs : float
        Right-hand side of (7) on y at t_k.
    infeasible_steps : int
        Ticks with an infeasible QP.
    """

    gait: GaitParams
    result: SimulationResult
    predicted_zmp: np.ndarray
    tail_t: np.ndarray
    tail_zmp: np.ndarray
    rhs: float
    region_tk: np.ndarray
    infeasible_steps: int


class NominalDashboard(Dashboard):
    """Nominal IS-MPC on the LIP; what T_c, T_p and the step timing change.

    Attributes
    ----------
    control_horizon, preview_horizon, single_support, double_support, t_k : FloatSlider
    last : NominalSnapshot
    error : str or None
        The parameter error of the last attempt (e.g. T_p < T_c), shown in the status.
    """

    def __init__(self, gait: GaitParams | None = None, duration: float = 6.0,
                 continuous: bool = False) -> None:
        super().__init__()
        self.base = gait or preset("paper")
        self.duration = float(duration)
        b = self.base
        self.control_horizon = slider("T_c [s]", b.control_horizon, 0.2, 2.0, 0.05, ".2f",
                                      continuous)
        self.preview_horizon = slider("T_p [s]", b.preview_horizon, 0.2, 4.0, 0.05, ".2f",
                                      continuous)
        self.single_support = slider("single support [s]", b.single_support, 0.2, 0.8, 0.05,
                                     ".2f", continuous)
        self.double_support = slider("double support [s]", b.double_support, 0.05, 0.5, 0.05,
                                     ".2f", continuous)
        self.t_k = slider("t_k [s]", 2.5, 0.0, self.duration - 0.05, 0.01, ".2f", continuous)
        self.error: str | None = None
        self._watch(self.control_horizon, self.preview_horizon, self.single_support,
                    self.double_support, self.t_k)
        self._build()
        self.widget = dashboard_layout(
            [self.control_horizon, self.preview_horizon, self.single_support,
             self.double_support, self.t_k], self.pane.widget, self.status)
        self._loop_key: GaitParams | None = None
        self.update()

    def _build(self) -> None:
        fig, axes = new_figure(figure_size(840, 560), 2, 2)
        self.fig, self.axes = fig, axes
        a, b, c, d = axes.ravel()
        a.set_title("(a) QP at $t_k$ (y): prediction in $T_c$, tail to $T_p$")
        self.a_lo, = a.plot([], [], color="#1f4e9c", lw=2.5, label="ZMP bounds (5)")
        self.a_hi, = a.plot([], [], color="#1f4e9c", lw=2.5)
        self.a_pred, = a.plot([], [], "k.-", lw=2, label="predicted ZMP (QP)")
        self.a_tail, = a.plot([], [], color="#ff7f0e", lw=2.5, ls=":",
                              label="anticipative tail")
        self.a_tc = a.axvline(1.0, color="k", ls="--", lw=1.2)
        self.a_tp = a.axvline(2.0, color="#ff7f0e", ls="--", lw=1.2)
        a.set_xlim(-0.2, 4.2)
        half = self.base.step_width / 2 + self.base.zmp_box
        a.set_ylim(-half - 0.01, half + 0.04)
        a.set_xlabel(r"$t - t_k$ [s]   (dashed: $T_c$ black, $T_p$ orange)")
        a.set_ylabel("y [m]")
        a.legend(loc="upper right", fontsize=8, ncol=2)
        self.axis_lines = {}
        for ax, j, name in ((b, 1, "y"), (d, 0, "x")):
            ax.set_title(f"({'b' if j else 'd'}) closed loop ({name}): $x_u$ in region (8)")
            lines = {
                "lo": ax.plot([], [], color=COLOURS["bounds"], lw=1.5, label="ZMP bounds (5)")[0],
                "hi": ax.plot([], [], color=COLOURS["bounds"], lw=1.5)[0],
                "rlo": ax.plot([], [], color=COLOURS["region"], lw=1.3, ls="--",
                               label="region (8)")[0],
                "rhi": ax.plot([], [], color=COLOURS["region"], lw=1.3, ls="--")[0],
                "zmp": ax.plot([], [], color=COLOURS["zmp"], lw=2, label="ZMP")[0],
                "com": ax.plot([], [], color=COLOURS["com"], lw=2, label="CoM")[0],
                "xu": ax.plot([], [], color=COLOURS["xu"], lw=1.8, label="$x_u$")[0],
                "bad": ax.plot([], [], "|", color=COLOURS["infeasible"], ms=10, mew=2,
                               label="infeasible QP")[0],
                "tk": ax.axvline(0.0, color="k", lw=1, alpha=0.6),
            }
            self.axis_lines[j] = lines
            ax.set_xlim(0, self.duration)
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"{name} [m]")
        b.set_ylim(-half - 0.06, half + 0.06)
        b.legend(loc="upper left", ncol=3, fontsize=8)
        x_lo, x_hi = self.forward_limits()
        d.set_ylim(x_lo, x_hi)
        c.set_title("(c) ground plane")
        plan0 = FootstepPlan.generate(self.base)
        draw_footsteps(c, plan0, self.base.zmp_box, label="ZMP constraint")
        self.c_zmp, = c.plot([], [], color=COLOURS["zmp"], lw=2, label="ZMP")
        self.c_com, = c.plot([], [], color=COLOURS["com"], lw=2, label="CoM")
        c.set_xlim(x_lo, x_hi)
        c.set_ylim(-half - 0.05, half + 0.05)
        c.set_xlabel("x [m]")
        c.set_ylabel("y [m]")
        c.legend(loc="upper left", fontsize=9)
        fig.tight_layout(pad=0.4)
        animated = [self.a_lo, self.a_hi, self.a_pred, self.a_tail, self.a_tc, self.a_tp,
                    self.c_zmp, self.c_com]
        for lines in self.axis_lines.values():
            animated.extend(lines.values())
        self.pane = FigurePane(fig, animated, legends=True)

    def forward_limits(self) -> tuple[float, float]:
        """Limits of the forward (x) axis of panels (c) and (d), fixed for every slider value.

        The ZMP box on x (5) as far as the plan takes it within ``duration`` with the
        fastest timing the sliders allow (shortest single and double support: the most
        steps in the run; T_c and T_p do not move the plan), with a margin of 0.05 m,
        rounded out to 0.05 m. The ZMP stays in its
        box while the QP is feasible and the CoM follows it, so no slider move needs other
        limits: the figure's background is never redrawn by a slider (a limit change
        costs a full redraw and re-send of the background: limits following the CoM's
        reach in 0.5 m steps made one press in eight of the single-support slider take
        ~310 ms against ~80 ms in the browser benchmark).
        """
        fastest = self.base.replace(single_support=float(self.single_support.min),
                                    double_support=float(self.double_support.min))
        lo, hi = FootstepPlan.generate(fastest).zmp_bounds(
            np.linspace(0.0, self.duration, 2001))
        return nice_limits(float(lo[:, 0].min()) - 0.05, float(hi[:, 0].max()) + 0.05, 0.05)

    def gait(self) -> GaitParams:
        """The GaitParams the sliders describe (validated; may raise ParameterError)."""
        return self.base.replace(
            control_horizon=round(float(self.control_horizon.value), 6),
            preview_horizon=round(float(self.preview_horizon.value), 6),
            single_support=round(float(self.single_support.value), 6),
            double_support=round(float(self.double_support.value), 6))

    def compute(self) -> None:
        try:
            g = self.gait()
        except ParameterError as exc:
            self.error = str(exc)
            return
        self.error = None
        if g != self._loop_key:  # moving t_k alone re-runs no simulation
            plan = FootstepPlan.generate(g)
            ctrl = ISMPC(g, plan, None)
            res = simulate_lip(g, ctrl, Disturbance(),
                               LoopOptions(duration=self.duration, midrange_source="zero"),
                               label="nominal")
            self._loop = (plan, ctrl, res)
            self._loop_key = g
        plan, ctrl, res = self._loop
        k = int(np.clip(round(float(self.t_k.value) / g.control_dt), 0, res.t.size - 1))
        tk = k * g.control_dt
        state = np.array([res.com[k], res.com_velocity[k], res.zmp[k]])
        j = 1
        if np.all(np.isfinite(state)):
            out = ctrl.step(tk, state, np.zeros(2))
            pred = state[2, j] + ctrl.mats.integrator @ out.solution[:, j]
            pred = np.concatenate([[state[2, j]], pred])
            rhs = float(stability_rhs(ctrl.mats, out.x_u, state[2], np.zeros(2),
                                      out.horizon.tail)[j])
            region = np.array([out.x_u_lower[j], out.x_u_upper[j]])
        else:
            pred = np.full(g.C + 1, np.nan)
            rhs, region = float("nan"), np.full(2, np.nan)
        tail_t = np.linspace(g.control_horizon, 4.2, 120)
        c = plan.zmp_centre(tk + np.minimum(tail_t, g.preview_horizon))[:, j]
        tail = pred[-1] + (c - c[0])
        self._plan = plan
        self._tk = tk
        self.last = NominalSnapshot(gait=g, result=res, predicted_zmp=pred, tail_t=tail_t,
                                    tail_zmp=tail, rhs=rhs, region_tk=region,
                                    infeasible_steps=int((~res.feasible.all(axis=1)).sum()))

    def draw(self) -> None:
        if self.error is not None:
            self.status.value = html_status([("parameters", self.error, False)])
            return
        s = self.last
        g, res, tk = s.gait, s.result, self._tk
        tt = np.linspace(-0.2, 4.2, 300)
        lo, hi = self._plan.zmp_bounds(tk + tt)
        self.a_lo.set_data(tt, lo[:, 1])
        self.a_hi.set_data(tt, hi[:, 1])
        self.a_pred.set_data(g.delta * np.arange(g.C + 1), s.predicted_zmp)
        self.a_tail.set_data(s.tail_t, s.tail_zmp)
        self.a_tc.set_xdata([g.control_horizon] * 2)
        self.a_tp.set_xdata([g.preview_horizon] * 2)
        t = res.t
        for j, lines in self.axis_lines.items():
            lines["lo"].set_data(t, res.zmp_lower[:, j])
            lines["hi"].set_data(t, res.zmp_upper[:, j])
            lines["rlo"].set_data(t, res.region_lower[:, j])
            lines["rhi"].set_data(t, res.region_upper[:, j])
            lines["zmp"].set_data(t, res.zmp[:, j])
            lines["com"].set_data(t, res.com[:, j])
            lines["xu"].set_data(t, res.x_u[:, j])
            bad = ~res.feasible[:, j]
            ax = lines["zmp"].axes
            # along the bottom edge, away from the legend
            lines["bad"].set_data(t[bad], np.full(int(bad.sum()), ax.get_ylim()[0] + 0.01))
            lines["tk"].set_xdata([tk, tk])
        self.c_zmp.set_data(res.zmp[:, 0], res.zmp[:, 1])
        self.c_com.set_data(res.com[:, 0], res.com[:, 1])
        summ = self.summary_of(res)
        self.status.value = html_status([
            ("C = T_c/δ, P = T_p/δ", f"{g.C}, {g.P}", None),
            ("infeasible QPs", f"{s.infeasible_steps} of {res.t.size}",
             s.infeasible_steps == 0),
            ("internally stable", str(summ["internally_stable"]),
             bool(summ["internally_stable"])),
            ("steps completed", str(summ["steps_completed"]), None),
            ("rhs of (7) on y at t_k", f"{s.rhs:.4f} m/s", None),
            ("region (8) on y at t_k", f"[{s.region_tk[0]:.3f}, {s.region_tk[1]:.3f}] m", None),
            ("update", f"{self.timing.total_ms:.0f} ms (previous)", None),
        ])

"""Notebook 03 dashboard: the disturbance class (11)-(12) and the robust stability
constraint (15): indirect compensation, "leaning against the disturbance".

Panels: (a) a member of the class (the paper's Fig. 1): w, its mid-range w_m^k and the
band ``w_m^k +- Delta^max``, with the membership check; (b) a constant lateral push of
``w_m`` from ``push_start``: CoM and ZMP with nominal IS-MPC (7) and with the robust
stability constraint (15) (no restriction); (c) x_u against the feasibility region of
each; (d) the steady lateral lean of the CoM, ``-w_m / eta^2``, against the measured one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import ipywidgets as widgets
import numpy as np

from ismpc_edu.core.disturbances import (
    MembershipReport,
    RandomClassDisturbance,
    check_membership,
)
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import GaitParams, RobustParams, preset
from ismpc_edu.core.qp import HorizonBuilder
from ismpc_edu.sim.plots import COLOURS
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.sim.scenario_disturbances import ConstantPush
from ismpc_edu.sim.simulate import LoopOptions, LoopPrefix, loop_prefix, simulate_lip
from ismpc_edu.widgets.dashboard import (
    CONTROLS_WIDTH,
    Dashboard,
    FigurePane,
    dashboard_layout,
    figure_size,
    html_status,
    new_figure,
    nice_limits,
    slider,
)

AXIS = 1


def _stride_window(result: SimulationResult, start: float, settle: float) -> np.ndarray | None:
    """Ticks of the whole strides (two steps: the sway averages out) from ``start +
    settle`` on; None if the run diverged or no whole stride fits."""
    g = result.gait
    stride = 2 * (g.single_support + g.double_support)
    t0 = start + settle
    n = int((float(result.t[-1]) - t0) // stride) if result.t.size else 0
    if result.diverged_at is not None or n < 1:
        return None
    return (result.t >= t0) & (result.t < t0 + n * stride)


def lean_offset(result: SimulationResult, start: float, settle: float = 1.0) -> float:
    """Mean lateral ``x_c - x_z`` over whole strides from ``start + settle`` on (m).

    Any gait that stays up under a constant push w has ``-w / eta^2`` here: (9) averaged
    over a stride, where the mean CoM acceleration is 0. NaN if the run diverged or is
    too short (no whole stride after settling)."""
    sel = _stride_window(result, start, settle)
    if sel is None:
        return float("nan")
    return float(np.mean(result.com[sel, AXIS] - result.zmp[sel, AXIS]))


def zmp_offset(result: SimulationResult, start: float, settle: float = 1.0) -> float:
    """Mean lateral offset of the ZMP from the ZMP-box centre over the same strides (m):
    where in the box the controller keeps the ZMP (NaN as :func:`lean_offset`)."""
    sel = _stride_window(result, start, settle)
    if sel is None:
        return float("nan")
    centre = 0.5 * (result.zmp_lower[sel, AXIS] + result.zmp_upper[sel, AXIS])
    return float(np.mean(result.zmp[sel, AXIS] - centre))


def offset_text(value: float, result: SimulationResult) -> str:
    """A measured offset for the status: mm, or why there is none (fell, too short)."""
    if math.isfinite(value):
        return f"{value * 1e3:+.1f} mm"
    if result.diverged_at is not None:
        return f"— (fell at {result.diverged_at:.2f} s)"
    return "— (run too short: no whole stride after settling)"


@dataclass
class DisturbanceSnapshot:
    """Last computed class member and push runs.

    Attributes
    ----------
    t_class, w_class, wm_class : ndarray
        The class member of panel (a) (sampled every 5 ms).
    membership : MembershipReport
        Eqs. (11)-(12) checked on it.
    nominal, robust : SimulationResult
        Push runs with (7) and with (15).
    lean_theory : float
        ``-w_m / eta^2`` (m).
    lean_nominal, lean_robust : float
        Measured mean ``x_c - x_z`` (NaN if diverged or too short).
    zmp_nominal, zmp_robust : float
        Measured mean offset of the ZMP from the box centre (NaN likewise).
    """

    t_class: np.ndarray
    w_class: np.ndarray
    wm_class: np.ndarray
    membership: MembershipReport
    nominal: SimulationResult
    robust: SimulationResult
    lean_theory: float
    lean_nominal: float
    lean_robust: float
    zmp_nominal: float = float("nan")
    zmp_robust: float = float("nan")


class DisturbanceDashboard(Dashboard):
    """Class (11)-(12), and what the robust stability constraint (15) does with w_m.

    Attributes
    ----------
    delta_max, w_m : FloatSlider
    seed : IntSlider
    varying, worst_case : Checkbox
    source : ToggleButtons
        Where the controller's w_m comes from: ``"oracle"`` (known) or ``"observer"``.
    last : DisturbanceSnapshot
    """

    def __init__(self, gait: GaitParams | None = None, duration: float = 6.0,
                 push_start: float = 2.5, continuous: bool = False) -> None:
        super().__init__()
        self.gait = gait or preset("paper")
        self.duration, self.push_start = float(duration), float(push_start)
        self.plan = FootstepPlan.generate(self.gait)
        self._horizons = HorizonBuilder(self.gait, self.plan)
        self.delta_max = slider("Δmax [m/s²]", 0.08, 0.0, 0.5, 0.01, ".2f", continuous)
        self.seed = widgets.IntSlider(value=0, min=0, max=20, description="seed",
                                      continuous_update=continuous,
                                      style={"description_width": "105px"},
                                      layout=widgets.Layout(width=f"{CONTROLS_WIDTH - 10}px"))
        self.varying = widgets.Checkbox(value=True, description="varying w_m (12)",
                                        indent=False)
        self.worst_case = widgets.Checkbox(value=False, description="worst case",
                                           indent=False)
        # the push w of panels (b)-(d) (the paper's w); the controller's w_m is w itself
        # ("w_m = w known") or the observer's estimate ŵ
        self.w_m = slider("w (push) [m/s²]", 0.71, -1.5, 1.5, 0.01, ".2f", continuous)
        self.source = widgets.ToggleButtons(options=[("w_m = w known", "oracle"),
                                                     ("w_m = ŵ observer", "observer")],
                                            value="oracle",
                                            style={"button_width": f"{CONTROLS_WIDTH // 2 - 12}px"})
        #: panel (a)'s member keeps its varying mid-range within +-this (m/s^2): as far as
        #: the w_m slider reaches (the walk is reflected, each jump stays <= Delta^max, Eq.
        #: (12); at Delta^max = 0.5 an unbounded 2 s walk leaves any fixed frame)
        self.midrange_bound = max(abs(float(self.w_m.min)), abs(float(self.w_m.max)))
        self._watch(self.delta_max, self.seed, self.varying, self.worst_case, self.w_m,
                    self.source)
        self._build()
        self.widget = dashboard_layout(
            [self.delta_max, self.seed, widgets.HBox([self.varying, self.worst_case]),
             self.w_m, self.source], self.pane.widget, self.status)
        self._push_key: tuple | None = None
        self._member_key: tuple | None = None
        self._prefixes: dict[str, tuple[LoopPrefix, LoopPrefix]] = {}
        self._primed: dict[str, tuple[ISMPC, ISMPC]] = {}  # see after_redraw
        self.update()

    def _style_lateral(self, ax, half: float) -> None:
        """Push line, limits, labels and legend of a lateral (y) time plot."""
        ax.axvline(self.push_start, color="red", lw=1.5)
        ax.set_xlim(0, self.duration)
        ax.set_ylim(-half - 0.08, half + 0.08)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("y [m]")
        ax.legend(loc="upper left", fontsize=8, ncol=2)

    def _build(self) -> None:
        g = self.gait
        fig, axes = new_figure(figure_size(840, 560), 2, 2)
        self.fig, self.axes = fig, axes
        a, b, c, d = axes.ravel()
        a.set_title("(a) a member of the class (11)-(12) (Fig. 1)")
        self.a_lo, = a.plot([], [], color=COLOURS["w_hat"], lw=1.2, ls=":")
        self.a_hi, = a.plot([], [], color=COLOURS["w_hat"], lw=1.2, ls=":",
                            label=r"$w_m^k \pm \Delta^{max}$")
        self.a_w, = a.plot([], [], color="#d62728", lw=1.5, label="w")
        self.a_wm, = a.plot([], [], color=COLOURS["w_hat"], lw=2.5, label="$w_m^k$")
        a.set_xlim(0, 2.0)
        # fixed, symmetric, in steps of 0.5 and as wide as the sliders' extremes: the
        # member's mid-range is kept within +-midrange_bound (the w_m slider's reach) and
        # its deviation within +-Delta^max, so no slider move changes them (a limit change
        # costs a full redraw and re-send of the background instead of lines only: in the
        # idle browser bench it made one press in eight of Delta^max and of the seed take
        # ~210 ms against ~40 ms; limits following w_m made its drags settle in up to
        # 335 ms)
        wabs = self.midrange_bound + float(self.delta_max.max) + 0.05
        a.set_ylim(*nice_limits(-wabs, wabs, 0.5))
        a.set_xlabel("t [s]")
        a.set_ylabel("w [m/s$^2$]")
        a.legend(loc="upper left", fontsize=9, ncol=3)
        t = np.arange(0.0, self.duration, g.control_dt)
        lo, hi = self.plan.zmp_bounds(t)
        half = g.step_width / 2 + g.zmp_box
        b.set_title(f"(b) push $w_m$ from t = {self.push_start:g} s (y)")
        b.plot(t, lo[:, AXIS], color=COLOURS["bounds"], lw=1.2, label="ZMP bounds")
        b.plot(t, hi[:, AXIS], color=COLOURS["bounds"], lw=1.2)
        self.b_cn, = b.plot([], [], color=COLOURS["com"], lw=2, ls="--", label="CoM nominal (7)")
        self.b_cr, = b.plot([], [], color=COLOURS["com"], lw=2.5, label="CoM robust (15)")
        self.b_zn, = b.plot([], [], color=COLOURS["zmp"], lw=1.2, ls="--", label="ZMP nominal")
        self.b_zr, = b.plot([], [], color=COLOURS["zmp"], lw=1.5, label="ZMP robust")
        self._style_lateral(b, half)
        c.set_title("(c) $x_u$ and its feasibility region (y)")
        self.c_xn, = c.plot([], [], color=COLOURS["xu"], lw=1.8, ls="--", label="$x_u$ nominal")
        self.c_xr, = c.plot([], [], color=COLOURS["xu"], lw=2.2, label="$x_u$ robust")
        self.c_nlo, = c.plot([], [], color="#7f7f7f", lw=1, ls="--", label="region (8) nominal")
        self.c_nhi, = c.plot([], [], color="#7f7f7f", lw=1, ls="--")
        self.c_rlo, = c.plot([], [], color=COLOURS["region"], lw=1.3,
                             label="region with $w_m$ (15)")
        self.c_rhi, = c.plot([], [], color=COLOURS["region"], lw=1.3)
        self._style_lateral(c, half)
        d.set_title("(d) leaning against the disturbance")
        wgrid = np.linspace(-1.5, 1.5, 2)
        d.plot(wgrid, -wgrid / g.eta**2 * 1e3, color="k", lw=2, label=r"$-w/\eta^2$")
        self.d_r, = d.plot([], [], "o", color=COLOURS["com"], ms=12, label="robust (15)")
        self.d_n, = d.plot([], [], "s", color="#d62728", ms=10, label="nominal (7)")
        d.set_xlim(-1.5, 1.5)
        d.set_ylim(-60, 60)
        d.set_xlabel("$w_m$ [m/s$^2$]")
        d.set_ylabel("mean $x_c - x_z$ [mm]")
        d.legend(loc="upper right", fontsize=9)
        fig.tight_layout(pad=0.4)
        self.pane = FigurePane(fig, [
            self.a_lo, self.a_hi, self.a_w, self.a_wm, self.b_cn, self.b_cr, self.b_zn,
            self.b_zr, self.c_xn, self.c_xr, self.c_nlo, self.c_nhi, self.c_rlo, self.c_rhi,
            self.d_r, self.d_n], legends=True)

    def _controllers(self) -> tuple[ISMPC, ISMPC]:
        """Nominal (7) and robust (15) controllers, as built. Both have the unrestricted
        box (5): one horizon store, shared by all of them and kept from move to move (it
        depends on the plan only)."""
        g = self.gait
        return (ISMPC(g, self.plan, None, builder=self._horizons),
                ISMPC(g, self.plan, RobustParams(delta_max=0.0, restriction="none"),
                      builder=self._horizons))

    def _push_prefixes(self, source: str) -> tuple[LoopPrefix, LoopPrefix]:
        """The two loops up to ``push_start`` (nominal, robust), the same for every w_m:
        computed once per mid-range source, then each w_m move runs only the ticks from
        the push on (the same numbers as whole loops: :class:`LoopPrefix`)."""
        hit = self._prefixes.get(source)
        if hit is None:
            opts = LoopOptions(duration=self.duration, midrange_source=source)
            before = ConstantPush(acceleration=0.0, start=self.push_start, axis=AXIS)
            nominal, robust = self._controllers()
            until = min(self.push_start, self.duration)
            hit = (loop_prefix(self.gait, nominal, before, until, opts),
                   loop_prefix(self.gait, robust, before, until, opts))
            self._prefixes[source] = hit
        return hit

    def after_redraw(self) -> None:
        """Once the figure is sent: prime the controllers of the next w_m move (replay
        the prefixes' solver calls, most of a continuation's overhead), so that the next
        move starts its loops at once."""
        source = self.source.value
        if source not in self._primed:
            before_n, before_r = self._push_prefixes(source)
            nominal, robust = self._controllers()
            self._primed[source] = (before_n.prime(nominal), before_r.prime(robust))

    def _class_member(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, MembershipReport]:
        """Panel (a)'s class member, sampled every 5 ms, and its membership check; kept
        while Delta^max, the seed and the two check boxes stay (a w_m move reuses it)."""
        dm = float(self.delta_max.value)
        key = (dm, int(self.seed.value), bool(self.varying.value),
               bool(self.worst_case.value))
        if key != self._member_key:
            member = RandomClassDisturbance(
                delta_max=dm, delta=self.gait.delta, duration=2.5, seed=key[1],
                step_fraction=1.0 if key[2] else 0.0, hold=0.02, worst_case=key[3],
                midrange_bound=self.midrange_bound)
            tc = np.arange(0.0, 2.0, 0.005)
            wc = np.array([member.value(x)[0] for x in tc])
            wmc = np.array([member.midrange(x)[0] for x in tc])
            self._member = (tc, wc, wmc,
                            check_membership(tc, wc, dm, self.gait.delta, w_m=wmc))
            self._member_key = key
        return self._member

    def compute(self) -> None:
        g = self.gait
        tc, wc, wmc, report = self._class_member()
        key = (float(self.w_m.value), self.source.value)
        if key != self._push_key:  # the push runs depend on w_m and the source only
            push = ConstantPush(acceleration=key[0], start=self.push_start, axis=AXIS)
            opts = LoopOptions(duration=self.duration, midrange_source=key[1])
            before_n, before_r = self._push_prefixes(key[1])
            nominal_c, robust_c = self._primed.pop(key[1], None) or self._controllers()
            nominal = simulate_lip(g, nominal_c, push, opts, label="nominal (7)",
                                   prefix=before_n)
            robust = simulate_lip(g, robust_c, push, opts, label="robust stability (15)",
                                  prefix=before_r)
            self._push_runs = (nominal, robust)
            self._push_key = key
        nominal, robust = self._push_runs
        self.last = DisturbanceSnapshot(
            t_class=tc, w_class=wc, wm_class=wmc, membership=report, nominal=nominal,
            robust=robust, lean_theory=-float(self.w_m.value) / g.eta**2,
            lean_nominal=lean_offset(nominal, self.push_start),
            lean_robust=lean_offset(robust, self.push_start),
            zmp_nominal=zmp_offset(nominal, self.push_start),
            zmp_robust=zmp_offset(robust, self.push_start))

    def draw(self) -> None:
        s = self.last
        dm = float(self.delta_max.value)
        self.a_w.set_data(s.t_class, s.w_class)
        self.a_wm.set_data(s.t_class, s.wm_class)
        self.a_lo.set_data(s.t_class, s.wm_class - dm)
        self.a_hi.set_data(s.t_class, s.wm_class + dm)
        n, r = s.nominal, s.robust
        self.b_cn.set_data(n.t, n.com[:, AXIS])
        self.b_zn.set_data(n.t, n.zmp[:, AXIS])
        self.b_cr.set_data(r.t, r.com[:, AXIS])
        self.b_zr.set_data(r.t, r.zmp[:, AXIS])
        self.c_xn.set_data(n.t, n.x_u[:, AXIS])
        self.c_xr.set_data(r.t, r.x_u[:, AXIS])
        self.c_nlo.set_data(n.t, n.region_lower[:, AXIS])
        self.c_nhi.set_data(n.t, n.region_upper[:, AXIS])
        self.c_rlo.set_data(r.t, r.region_lower[:, AXIS])
        self.c_rhi.set_data(r.t, r.region_upper[:, AXIS])
        w = float(self.w_m.value)
        self.d_r.set_data([w], [s.lean_robust * 1e3])
        self.d_n.set_data([w], [s.lean_nominal * 1e3])
        sn, sr = self.summary_of(n), self.summary_of(r)
        m = s.membership
        self.status.value = html_status([
            ("class member (11)-(12)", "yes" if m.member else
             f"no (first violation at {m.first_violation_time:.2f} s)", m.member),
            ("max |w − w_m^k| (11)", f"{m.max_deviation:.3f} ≤ {dm:.3f}", None),
            ("max |w_m^(k+1) − w_m^k| (12)", f"{m.max_midrange_jump:.3f} ≤ {dm:.3f}", None),
            ("nominal (7): stable", f"{sn['internally_stable']} "
             f"({sn['infeasible_steps']} infeasible QPs)", bool(sn["internally_stable"])),
            ("robust (15): stable", f"{sr['internally_stable']} "
             f"({sr['infeasible_steps']} infeasible QPs)", bool(sr["internally_stable"])),
            ("mean x_c − x_z of any gait that stays up, −w/η²",
             f"{s.lean_theory * 1e3:+.1f} mm", None),
            ("measured x_c − x_z", f"nominal {offset_text(s.lean_nominal, n)}, robust "
             f"{offset_text(s.lean_robust, r)}", None),
            ("ZMP from box centre", f"nominal {offset_text(s.zmp_nominal, n)}, robust "
             f"{offset_text(s.zmp_robust, r)}", None),
            ("update", f"{self.timing.total_ms:.0f} ms (previous)", None),
        ])

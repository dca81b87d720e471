"""Notebook 01 dashboard: the LIP (1) and its divergent / convergent components (2)-(3).

The ZMP is held still at ``x_z``; the CoM starts at ``x_c0`` with velocity ``xdot_c0``.
Panels: (a) ``x_c``, ``x_u``, ``x_s`` and ``x_z`` against time; (b) the phase plane
``(x_c - x_z, xdot_c / eta)`` with the two eigen-directions: along ``x_u = x_z`` the CoM
converges to the ZMP, along ``x_s = x_z`` it runs away. The button puts the ZMP on
``x_u``: the capture point, where the CoM comes to rest.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import ipywidgets as widgets
import numpy as np

from ismpc_edu.core.lip import (
    DiscreteLIP,
    convergent_component,
    divergent_component,
    natural_frequency,
)
from ismpc_edu.sim.plots import COLOURS
from ismpc_edu.widgets.dashboard import (
    Dashboard,
    FigurePane,
    dashboard_layout,
    figure_size,
    html_status,
    new_figure,
    slider,
)


@dataclass
class LipSnapshot:
    """Last computed LIP response.

    Attributes
    ----------
    eta : float
        Natural frequency (1/s).
    t, x_c, xdot_c, x_u, x_s : ndarray
        Time series.
    x_u0, x_s0 : float
        Initial divergent / convergent components.
    final_gap : float
        ``|x_c(T) - x_z|`` (m): small iff the ZMP sits on x_u0.
    """

    eta: float
    t: np.ndarray
    x_c: np.ndarray
    xdot_c: np.ndarray
    x_u: np.ndarray
    x_s: np.ndarray
    x_u0: float
    x_s0: float
    final_gap: float


class LipDashboard(Dashboard):
    """LIP with a still ZMP: why the CoM runs away from it.

    Attributes
    ----------
    com_height, x_c0, xdot_c0, x_z : ipywidgets.FloatSlider
    capture : ipywidgets.Button
        Puts ``x_z`` on ``x_u0``.
    last : LipSnapshot
    """

    def __init__(self, horizon: float = 1.5, dt: float = 0.005, continuous: bool = True
                 ) -> None:
        super().__init__()
        self.horizon, self.dt = float(horizon), float(dt)
        self.com_height = slider("z_c [m]", 0.33, 0.15, 1.2, 0.01, ".2f", continuous)
        self.x_c0 = slider("x_c(0) [m]", 0.0, -0.1, 0.1, 0.001, ".3f", continuous)
        self.xdot_c0 = slider("ẋ_c(0) [m/s]", 0.1, -0.5, 0.5, 0.005, ".3f", continuous)
        self.x_z = slider("x_z [m]", 0.0, -0.15, 0.15, 0.001, ".3f", continuous)
        self.capture = widgets.Button(description="x_z ← x_u(0)", button_style="info")
        self.capture.on_click(self._on_capture)
        self._xz_exact: float | None = None
        self._watch(self.com_height, self.x_c0, self.xdot_c0, self.x_z)
        fig, axes = new_figure(figure_size(840, 360), 1, 2)
        self.fig, self.axes = fig, axes
        ax, ph = axes[0]
        ax.set_title("(a) LIP with the ZMP held still")
        self.l_xc, = ax.plot([], [], color=COLOURS["com"], lw=2.5, label="$x_c$ (CoM)")
        self.l_xu, = ax.plot([], [], color=COLOURS["xu"], lw=2.2, label="$x_u$ (2)")
        self.l_xs, = ax.plot([], [], color=COLOURS["region"], lw=2, ls="--", label="$x_s$ (3)")
        self.l_xz, = ax.plot([], [], color=COLOURS["zmp"], lw=2.5, label="$x_z$ (ZMP)")
        ax.set_xlim(0, self.horizon)
        ax.set_ylim(-0.3, 0.3)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("x [m]")
        ax.legend(loc="upper left", fontsize=10)
        ph.set_title(r"(b) phase plane: $x_c - x_z$ vs $\dot x_c / \eta$")
        s = np.linspace(-0.3, 0.3, 2)
        ph.plot(s, -s, color=COLOURS["region"], lw=1.5, ls="--",
                label="$x_u = x_z$: converges")
        ph.plot(s, s, color=COLOURS["xu"], lw=1.5, ls="--", label="$x_s = x_z$: diverges")
        self.l_ph, = ph.plot([], [], color=COLOURS["com"], lw=2.5, label="trajectory")
        self.l_ph0, = ph.plot([], [], "o", color="k", ms=9, label="start")
        ph.set_xlim(-0.2, 0.2)
        ph.set_ylim(-0.2, 0.2)
        ph.set_aspect("equal")
        ph.set_xticks([-0.2, -0.1, 0.0, 0.1, 0.2])
        ph.set_yticks([-0.2, -0.1, 0.0, 0.1, 0.2])
        ph.set_xlabel("$x_c - x_z$ [m]")
        ph.set_ylabel(r"$\dot x_c / \eta$ [m]")
        ph.legend(loc="upper left", fontsize=9)
        fig.tight_layout(pad=0.4)
        self.pane = FigurePane(fig, [self.l_xc, self.l_xu, self.l_xs, self.l_xz, self.l_ph,
                                     self.l_ph0], legends=True)
        self.widget = dashboard_layout(
            [self.com_height, self.x_z, self.capture, self.x_c0, self.xdot_c0],
            self.pane.widget, self.status)
        self.update()

    def _on_capture(self, _b: Any = None) -> None:
        """x_z on x_u(0) exactly: the slider shows it rounded to its step (the front end
        snaps a value to the step and sends the rounded one back), and any rounding
        would grow by e^(eta t), so the exact value is kept while the slider stays
        within half a step of it."""
        eta = natural_frequency(self.com_height.value)
        x_u0 = float(divergent_component(self.x_c0.value, self.xdot_c0.value, eta))
        exact = float(np.clip(x_u0, self.x_z.min, self.x_z.max))
        with self.hold():
            self._xz_exact = exact
            self.x_z.value = round(exact / self.x_z.step) * self.x_z.step
            self._pending = True  # update with the exact value even if the slider is unmoved

    def zmp(self) -> float:
        """The ZMP used: the captured exact x_u(0), or the slider's value once moved."""
        exact = getattr(self, "_xz_exact", None)
        value = float(self.x_z.value)
        if exact is not None and abs(value - exact) <= 0.5 * self.x_z.step + 1e-12:
            return exact
        self._xz_exact = None
        return value

    def compute(self) -> None:
        eta = natural_frequency(float(self.com_height.value))
        n = int(round(self.horizon / self.dt)) + 1
        lip = DiscreteLIP.build(eta, self.dt)
        # exact discretisation, ZMP still: (x_c, xdot_c, x_z) with zero ZMP velocity
        state = np.array([self.x_c0.value, self.xdot_c0.value, self.zmp()], dtype=float)
        Ad = lip.Ad
        traj = np.empty((n, 3))
        traj[0] = state
        for k in range(1, n):
            traj[k] = Ad @ traj[k - 1]
        t = self.dt * np.arange(n)
        x_c, xdot_c = traj[:, 0], traj[:, 1]
        self.last = LipSnapshot(
            eta=eta, t=t, x_c=x_c, xdot_c=xdot_c,
            x_u=np.asarray(divergent_component(x_c, xdot_c, eta)),
            x_s=np.asarray(convergent_component(x_c, xdot_c, eta)),
            x_u0=float(divergent_component(state[0], state[1], eta)),
            x_s0=float(convergent_component(state[0], state[1], eta)),
            final_gap=float(abs(x_c[-1] - state[2])))

    def draw(self) -> None:
        s = self.last
        xz = self.zmp()
        self.l_xc.set_data(s.t, s.x_c)
        self.l_xu.set_data(s.t, s.x_u)
        self.l_xs.set_data(s.t, s.x_s)
        self.l_xz.set_data([0, self.horizon], [xz, xz])
        self.l_ph.set_data(s.x_c - xz, s.xdot_c / s.eta)
        self.l_ph0.set_data([s.x_c[0] - xz], [s.xdot_c[0] / s.eta])
        gap0 = s.x_u0 - xz
        self.status.value = html_status([
            ("η = √(g/z_c)", f"{s.eta:.3f} 1/s", None),
            ("x_z", f"{xz * 1e3:+.2f} mm" + (" (= x_u(0), exact)" if self._xz_exact is not None
                                              else ""), None),
            ("x_u(0) − x_z", f"{gap0 * 1e3:+.1f} mm, grows as e^(ηt)", abs(gap0) < 1e-3),
            (f"x_u({self.horizon:g} s) − x_z", _length(s.x_u[-1] - xz, signed=True), None),
            ("x_s − x_z", f"{(s.x_s0 - xz) * 1e3:+.1f} mm → 0 as e^(−ηt)", None),
            (f"|x_c({self.horizon:g} s) − x_z|", _length(s.final_gap),
             s.final_gap < 5e-3),
        ])


def _length(x: float, signed: bool = False) -> str:
    """A length for the status: mm below 1 m, m above (a diverging CoM reads "32.7 m",
    not "32676.1 mm")."""
    sign = "+" if signed else ""
    if abs(x) < 1.0:
        return f"{x * 1e3:{sign}.1f} mm"
    return f"{x:{sign}.1f} m"

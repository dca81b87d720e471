"""Closed-loop results: time series, events, metrics, plotting and export.

Metrics (``SimulationResult.summary()``), with the thresholds they use:

``feasible``
    No infeasible QP at all (every QP was feasible as posed).
``infeasible_steps`` / ``first_infeasible_time``
    Number of controller ticks with an infeasible QP on any axis / time of the first.
``internally_stable``
    ``max_t |x_u - x_z| <= gait.divergence_threshold`` (default 0.25 m) on both axes
    and no non-finite value: the CoM stayed bounded with respect to the ZMP.
``max_zmp_violation``
    Largest distance (m) of the ZMP outside the *unrestricted* ZMP box (5), at the ticks.
``zmp_outside_box_ticks``
    Ticks with the ZMP more than :data:`ZMP_TOL` outside the box (5). A run without an
    infeasible QP can still have some: the QP bounds the ZMP at the prediction samples
    ``t_k + i delta`` (and at the next tick when that keeps it feasible), not at every tick.
``zmp_left_foot`` / ``zmp_outside_sole_ticks`` / ``max_zmp_outside_sole``
    The ZMP left the *real* support polygon (sole rectangle(s) of size
    ``gait.sole_length x gait.sole_width``; convex hull in double support) at a tick / at
    how many ticks / by at most how much (m).
``tick_bound_missing_ticks``
    Ticks with a QP feasible as posed on some axis but solved without the next tick's ZMP
    bound, because that bound would have made it infeasible (:meth:`ISMPC.axis_qp
    <ismpc_edu.core.ismpc.ISMPC.axis_qp>`); 0 for a controller built without the tick bound
    is not meaningful (all feasible ticks then count).
``steps_completed``
    Single-support phases that ended before the run ended or diverged.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import InfeasibilityEvent
from ismpc_edu.core.params import GaitParams

#: Per-tick (n, 2) series that every plant records (see :func:`record_tick` and
#: :func:`fill_derived_series`).
SERIES = ("com", "com_velocity", "zmp", "x_u", "zmp_lower", "zmp_upper", "region_lower",
          "region_upper", "w", "w_hat", "w_m", "relaxation", "tick_bound")

#: A ZMP farther than this outside a bound counts as outside (m): far above the float64
#: rounding of the positions, far below what a sole or a plot can show.
ZMP_TOL = 1e-6


def record_tick(rec: dict[str, np.ndarray], k: int, com, com_velocity, zmp, out, w, w_hat,
                w_m) -> None:
    """Store tick k of a closed loop (measured CoM/ZMP, controller output, disturbances)
    into the (n, 2) arrays of ``rec`` (keys :data:`SERIES`). The series that follow from
    these (x_u, the ZMP box) are filled after the loop by :func:`fill_derived_series`."""
    rec["com"][k] = com
    rec["com_velocity"][k] = com_velocity
    rec["zmp"][k] = zmp
    rec["region_lower"][k] = out.x_u_lower
    rec["region_upper"][k] = out.x_u_upper
    rec["w"][k] = w
    rec["w_hat"][k] = w_hat
    rec["w_m"][k] = w_m
    rec["relaxation"][k] = out.relaxation
    rec["tick_bound"][k] = out.tick_bound


def fill_derived_series(rec: dict[str, np.ndarray], eta: float, plan: FootstepPlan,
                        zmp_box: float, t: np.ndarray) -> None:
    """After a loop, fill ``x_u`` (Eq. (2), from the recorded CoM) and the unrestricted
    ZMP box (Eq. (5)) at the recorded ticks ``t``, vectorised."""
    n = t.size
    rec["x_u"][:n] = rec["com"][:n] + rec["com_velocity"][:n] / eta
    centre = plan.zmp_centre(t)
    rec["zmp_lower"][:n] = centre - zmp_box / 2.0
    rec["zmp_upper"][:n] = centre + zmp_box / 2.0


def stance_feet(plan: FootstepPlan, t: float) -> dict[str, np.ndarray]:
    """Planned (x, y) of the stance feet at time t, by side (the swing foot is omitted)."""
    ph = next((p for p in plan.phases if t < p.t_end), plan.phases[-1])
    idx = max(ph.support, 0)
    cur = plan.supports[idx]
    feet = {cur.side: np.array([cur.x, cur.y])}
    if ph.kind == "ds":
        if ph.target >= 0 and ph.target != idx:
            other = plan.supports[ph.target]
        elif idx >= 1:
            other = plan.supports[idx - 1]
        else:  # leaving the initial stance: the initial foot that is not s_0
            other = plan.initial_left if cur.side == "R" else plan.initial_right
        feet[other.side] = np.array([other.x, other.y])
    return feet


def support_polygon(plan: FootstepPlan, t: float) -> np.ndarray:
    """Vertices (k, 2) of the real support polygon at t: the sole rectangles
    (``gait.sole_length x gait.sole_width``) of the stance feet, their convex hull."""
    from scipy.spatial import ConvexHull

    hl, hw = plan.gait.sole_length / 2, plan.gait.sole_width / 2
    pts = np.array([p + corner for p in stance_feet(plan, t).values()
                    for corner in ([-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw])])
    return pts[ConvexHull(pts).vertices]


@dataclass
class SimulationResult:
    """Time series and events of one closed-loop run (LIP or DART plant).

    Arrays have one row per controller tick and a trailing axis (x, y) where relevant.
    """

    label: str
    plant: str
    gait: GaitParams
    plan: FootstepPlan
    t: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    zmp: np.ndarray
    x_u: np.ndarray
    zmp_lower: np.ndarray
    zmp_upper: np.ndarray
    region_lower: np.ndarray
    region_upper: np.ndarray
    w: np.ndarray
    w_hat: np.ndarray
    w_m: np.ndarray
    feasible: np.ndarray
    relaxation: np.ndarray
    tick_bound: np.ndarray | None = None
    events: list[InfeasibilityEvent] = field(default_factory=list)
    other_events: list[dict[str, Any]] = field(default_factory=list)
    wall_s: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)
    diverged_at: float | None = None

    # ------------------------------------------------------------------ metrics
    @property
    def sim_time_s(self) -> float:
        return float(self.t[-1] - self.t[0] + self.gait.control_dt) if self.t.size else 0.0

    def zmp_box_violation(self) -> np.ndarray:
        """Per tick, distance of the ZMP outside the unrestricted box (m), max over axes."""
        out = np.maximum(self.zmp_lower - self.zmp, 0.0) + np.maximum(self.zmp - self.zmp_upper,
                                                                       0.0)
        return out.max(axis=1)

    def outside_real_foot(self) -> np.ndarray:
        """Per tick, True where the ZMP is outside the real support polygon."""
        return self.outside_real_foot_distance() > 1e-9

    def outside_real_foot_distance(self) -> np.ndarray:
        """Per tick, how far the ZMP is outside the real support polygon (m; 0 inside):
        the largest signed distance to the polygon's edge lines, an upper bound within
        sqrt(2) of the Euclidean distance near a corner."""
        flags = np.zeros(self.t.size)
        cache: dict[int, np.ndarray] = {}
        from scipy.spatial import ConvexHull

        phases = self.plan.phases
        idx = np.searchsorted([p.t_end for p in phases], self.t, side="right")
        idx = np.minimum(idx, len(phases) - 1)
        for i in np.unique(idx):
            if i not in cache:
                poly = support_polygon(self.plan, 0.5 * (phases[i].t_start + phases[i].t_end))
                cache[i] = ConvexHull(poly).equations
            eq = cache[i]
            sel = idx == i
            pts = self.zmp[sel]
            dist = pts @ eq[:, :2].T + eq[:, 2]
            flags[sel] = np.maximum(dist.max(axis=1), 0.0)
        return flags

    def divergence(self) -> np.ndarray:
        """Per tick ``|x_u - x_z|`` max over axes (m)."""
        return np.abs(self.x_u - self.zmp).max(axis=1)

    def steps_completed(self) -> int:
        end = self.t[-1] if self.diverged_at is None else self.diverged_at
        return int(sum(1 for p in self.plan.phases if p.kind == "ss" and p.t_end <= end + 1e-9))

    def _finite(self) -> bool:
        return bool(np.all(np.isfinite(self.com)) and np.all(np.isfinite(self.zmp)))

    def internally_stable(self) -> bool:
        """Finite, and ``|x_u - x_z|`` never above the gait's divergence threshold (the
        ``internally_stable`` of :meth:`summary`, without the rest of it: a dashboard
        shows this one per update)."""
        return self._finite() and float(np.nanmax(self.divergence())) <= \
            self.gait.divergence_threshold

    def summary(self) -> dict[str, Any]:
        """The metrics above as a plain dict (what the CLI prints with ``--json``)."""
        infeas_ticks = ~self.feasible.all(axis=1)
        n_inf = int(infeas_ticks.sum())
        first = float(self.t[np.argmax(infeas_ticks)]) if n_inf else None
        div = self.divergence()
        finite = self._finite()
        stable = self.internally_stable()
        viol = self.zmp_box_violation()
        sole = self.outside_real_foot_distance()
        tick = self.tick_bound
        missing = (0 if tick is None or tick.shape != self.feasible.shape else
                   int((self.feasible.astype(bool) & (np.nan_to_num(tick) == 0)).any(axis=1).sum()))
        return {
            "label": self.label,
            "plant": self.plant,
            "feasible": n_inf == 0,
            "infeasible_steps": n_inf,
            "first_infeasible_time": first,
            "internally_stable": stable,
            "max_divergence": float(np.nanmax(div)),
            "max_zmp_violation": float(np.nanmax(viol)),
            "zmp_outside_box_ticks": int(np.sum(viol > ZMP_TOL)),
            "zmp_left_foot": bool((sole > 1e-9).any()) if finite else True,
            "zmp_outside_sole_ticks": int(np.sum(sole > 1e-9)),
            "max_zmp_outside_sole": float(np.nanmax(sole)) if sole.size else 0.0,
            "tick_bound_missing_ticks": missing,
            "steps_completed": self.steps_completed(),
            "diverged_at": self.diverged_at,
            "max_relaxation": float(np.nanmax(self.relaxation)) if self.relaxation.size else 0.0,
            "mean_lateral_com_offset": self._lateral_offset(),
            "wall_s": float(self.wall_s),
            "sim_time_s": self.sim_time_s,
            **{k: v for k, v in self.extra.items() if isinstance(v, (int, float, bool, str))
               or v is None},
        }

    def _lateral_offset(self) -> float:
        """Mean of (y_c - y of the box centre) after any push start (m)."""
        centre = 0.5 * (self.zmp_lower[:, 1] + self.zmp_upper[:, 1])
        start = self.extra.get("push_start", 0.0) or 0.0
        sel = self.t >= start
        if not sel.any():
            return 0.0
        return float(np.nanmean(self.com[sel, 1] - centre[sel]))

    # ------------------------------------------------------------------ export
    def to_dict(self) -> dict[str, Any]:
        """Time series and events as plain lists (JSON-ready)."""
        def arr(a: np.ndarray) -> list:
            return np.asarray(a).tolist()

        return {
            "summary": self.summary(),
            "t": arr(self.t), "com": arr(self.com), "com_velocity": arr(self.com_velocity),
            "zmp": arr(self.zmp), "x_u": arr(self.x_u), "zmp_lower": arr(self.zmp_lower),
            "zmp_upper": arr(self.zmp_upper), "region_lower": arr(self.region_lower),
            "region_upper": arr(self.region_upper), "w": arr(self.w), "w_hat": arr(self.w_hat),
            "w_m": arr(self.w_m), "feasible": arr(self.feasible),
            "events": [asdict(e) for e in self.events] + list(self.other_events),
        }

    def to_json(self, path: str | None = None) -> str:
        text = json.dumps(self.to_dict(), default=_json_default)
        if path:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)
        return text

    def to_npz(self, path: str) -> None:
        np.savez_compressed(
            path, t=self.t, com=self.com, com_velocity=self.com_velocity, zmp=self.zmp,
            x_u=self.x_u, zmp_lower=self.zmp_lower, zmp_upper=self.zmp_upper,
            region_lower=self.region_lower, region_upper=self.region_upper, w=self.w,
            w_hat=self.w_hat, w_m=self.w_m, feasible=self.feasible,
            relaxation=self.relaxation,
        )

    def to_csv(self, path: str) -> None:
        cols = {"t": self.t}
        for name in ("com", "zmp", "x_u", "zmp_lower", "zmp_upper", "region_lower",
                     "region_upper", "w", "w_hat", "w_m"):
            a = getattr(self, name)
            cols[f"{name}_x"], cols[f"{name}_y"] = a[:, 0], a[:, 1]
        header = ",".join(cols)
        np.savetxt(path, np.column_stack(list(cols.values())), delimiter=",", header=header,
                   comments="")

    # ------------------------------------------------------------------ plotting
    def plot(self, fig=None, axes=None, title: str | None = None):
        """Draw the paper's kind of CoM/ZMP figure (see :mod:`ismpc_edu.sim.plots`)."""
        from ismpc_edu.sim.plots import plot_result

        return plot_result(self, fig=fig, axes=axes, title=title)


def _json_default(o: Any) -> Any:
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, float) and math.isnan(o):
        return None
    return str(o)

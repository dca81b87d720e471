"""Nominal against robust IS-MPC on the DART NAO, side by side (the paper's video).

:func:`compare_dart` runs both controllers on the same scenario with MeshCat recording on
and returns the two results and a self-contained page with both robots in one scene
(nominal on the left, +y; robust on the right, -y).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..params import GaitParams, RobustParams
from ..result import SimulationResult
from .simulate_dart import DartOptions, run_dart_scenario


@dataclass
class ComparedRuns:
    """Results of :func:`compare_dart` and the side-by-side MeshCat page."""

    nominal: SimulationResult
    robust: SimulationResult
    html: str

    def table(self) -> list[dict]:
        """Per run: steps completed, distance, infeasible QPs, fall, lateral CoM offset."""
        rows = []
        for res in (self.nominal, self.robust):
            s = res.summary()
            rows.append({
                "controller": res.extra.get("controller"),
                "steps_completed": s["steps_completed"],
                "distance_m": round(float(res.extra["distance_m"]), 3),
                "infeasible_steps": s["infeasible_steps"],
                "fell": res.extra["fell"], "fall_time": res.extra["fall_time"],
                "mean_lateral_com_offset_mm": round(1000 * s["mean_lateral_com_offset"], 1),
            })
        return rows


def compare_dart(scenario: str = "push", duration: float = 10.0,
                 gait: GaitParams | None = None, robust: RobustParams | None = None,
                 seed: int = 0, record_every: int = 3, separation: float = 0.35,
                 progress: bool = False) -> ComparedRuns:
    """Run nominal and robust IS-MPC on the DART NAO and build the side-by-side page."""
    from ..viz.recording import animation_html

    opts = DartOptions(record_every=record_every)
    runs = {}
    for controller in ("nominal", "robust"):
        runs[controller] = run_dart_scenario(scenario, controller, gait=gait, robust=robust,
                                             duration=duration, seed=seed, options=opts,
                                             progress=progress)
    recs = [runs["nominal"].extra["recording"], runs["robust"].extra["recording"]]
    recs[0].name, recs[1].name = "nominal", "robust"
    html = animation_html(recs, offsets=[(0.0, separation / 2, 0.0),
                                         (0.0, -separation / 2, 0.0)],
                          title=f"nominal (left) vs robust (right) IS-MPC, {scenario}")
    return ComparedRuns(runs["nominal"], runs["robust"], html)

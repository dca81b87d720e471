"""Nominal against robust IS-MPC on the DART NAO, side by side (the paper's video).

:func:`compare_dart` runs both controllers on the same scenario and returns the two results
and, when a view supplies one, a page with both robots in one scene.  ``dart/`` imports no
view: :func:`ismpc_edu.viz.dart_recording.compare_dart_page` passes the MeshCat recorders
and the page builder (nominal on the left, +y; robust on the right, -y).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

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
                 seed: int = 0, progress: bool = False,
                 callbacks: dict[str, Callable[[Any, Any], None]] | None = None,
                 page: Callable[[dict[str, SimulationResult]], str] | None = None,
                 options: DartOptions | None = None) -> ComparedRuns:
    """Run nominal and robust IS-MPC on the DART NAO (same scenario, seed and options).

    ``callbacks`` maps a controller to its per-tick callback (e.g. a MeshCat recorder);
    ``page(runs)`` builds the side-by-side page from the two results (``html`` is ``""``
    without it).
    """
    runs = {}
    for controller in ("nominal", "robust"):
        cb = (callbacks or {}).get(controller)
        runs[controller] = run_dart_scenario(scenario, controller, gait=gait, robust=robust,
                                             duration=duration, seed=seed, options=options,
                                             progress=progress, callback=cb)
    html = page(runs) if page is not None else ""
    return ComparedRuns(runs["nominal"], runs["robust"], html)

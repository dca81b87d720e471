"""DART benchmarks: the closed loop's speed (``ismpc-edu bench --dart``) and the physics
options (time step and collision detector).

:func:`bench_dart` times the 10 s push scenario (robust IS-MPC, controller, observer and
kinematic control included) and reports how many times faster than real time it runs.

:func:`benchmark_physics` (``python -m ismpc_edu.bench.dart``) compares the physics
options.  For each option the NAO walks the 6-step demo
(:func:`ismpc_edu.dart.walker.lip_com_reference`, 0.1 m strides, 5 s) under the kinematic
controller at 100 Hz, and the benchmark reports the wall-clock rate (physics steps
per second and real-time factor, controller and measurements included) and the contact
quality: CoM tracking error, and the RMS distance between the measured ZMP and the LIP ZMP
reference in double support (where a stiff contact should give ~the reference).  A static
stance is not a useful test: every option keeps a standing robot still.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ismpc_edu.dart.plan import WalkPlan
from ismpc_edu.dart.walker import DartWalker, lip_com_reference
from ismpc_edu.dart.world import PhysicsOptions

__all__ = ["PhysicsBenchmark", "benchmark_physics", "bench_dart"]


@dataclass(frozen=True)
class PhysicsBenchmark:
    """One benchmark row."""

    time_step: float
    collision_detector: str
    steps_per_s: float
    realtime_factor: float
    fell: bool
    steps_completed: int
    com_error_max_mm: float
    zmp_ds_rms_mm: float
    zmp_ss_rms_mm: float


def benchmark_physics(time_steps: tuple[float, ...] = (0.0005, 0.001, 0.002, 0.005),
                      detectors: tuple[str, ...] = ("dart", "fcl", "bullet", "ode"),
                      n_steps: int = 6, step_length: float = 0.05) -> list[PhysicsBenchmark]:
    """Walk the demo plan once per (detector, time step) and measure speed and quality."""
    rows = []
    for det in detectors:
        for dt in time_steps:
            plan = WalkPlan.straight(n_steps, step_length)
            try:
                w = DartWalker(plan, physics=PhysicsOptions(time_step=dt, collision_detector=det))
            except (AttributeError, RuntimeError):  # detector not built into this dartpy
                continue
            t, com, vel = lip_com_reference(plan, w.height, com0=w.com0)
            zref = plan.zmp_reference(t)
            errs, ds, ss = [], [], []
            out = None
            t0 = time.perf_counter()
            for k in range(len(t) - 1):
                out = w.tick(com[k + 1], vel[k + 1])
                errs.append(np.linalg.norm(out.com[:2] - com[k + 1]))
                if out.zmp is not None:
                    e = out.zmp[:2] - 0.5 * (zref[k] + zref[k + 1])
                    (ss if plan.phase(t[k]).swing else ds).append(e)
                if out.fell:
                    break
            wall = time.perf_counter() - t0
            sim = w.time
            rows.append(PhysicsBenchmark(
                time_step=dt, collision_detector=det, steps_per_s=sim / dt / wall,
                realtime_factor=sim / wall, fell=bool(out.fell),
                steps_completed=plan.steps_completed(sim),
                com_error_max_mm=1e3 * float(np.max(errs)),
                zmp_ds_rms_mm=1e3 * float(np.sqrt(np.mean(np.square(ds)))) if ds else np.nan,
                zmp_ss_rms_mm=1e3 * float(np.sqrt(np.mean(np.square(ss)))) if ss else np.nan,
            ))
    return rows


def bench_dart(duration: float = 10.0, repeats: int = 1) -> dict[str, Any]:
    """Wall time of the DART push scenario (robust and nominal IS-MPC), best of ``repeats``.

    Returns a dict per controller with ``wall_s``, ``sim_time_s``, ``realtime_factor``,
    ``steps_completed``, ``fell``, plus the physics settings.
    """
    from ismpc_edu.dart.simulate_dart import run_dart_scenario

    out: dict[str, Any] = {}
    for ctrl in ("robust", "nominal"):
        best = None
        for _ in range(max(1, repeats)):
            t0 = time.perf_counter()
            res = run_dart_scenario("push", ctrl, duration=duration)
            total = time.perf_counter() - t0
            if best is None or total < best[0]:
                best = (total, res)
        total, res = best
        s = res.summary()
        out[f"push_{ctrl}"] = {
            "wall_s": total, "loop_wall_s": float(res.wall_s), "sim_time_s": s["sim_time_s"],
            "realtime_factor": s["sim_time_s"] / total,
            "steps_completed": s["steps_completed"], "fell": s["fell"],
        }
    ph = PhysicsOptions()
    out["physics"] = {"time_step": ph.time_step, "collision_detector": ph.collision_detector}
    return out


def _main() -> None:  # pragma: no cover - manual benchmark
    print(f"{'detector':8s} {'dt':>7s} {'steps/s':>8s} {'x RT':>5s} {'fell':>5s} {'steps':>5s} "
          f"{'CoM err mm':>10s} {'ZMP DS mm':>9s} {'ZMP SS mm':>9s}")
    for r in benchmark_physics():
        print(f"{r.collision_detector:8s} {r.time_step:7.4f} {r.steps_per_s:8.0f} "
              f"{r.realtime_factor:5.2f} {r.fell!s:>5s} {r.steps_completed:5d} "
              f"{r.com_error_max_mm:10.2f} {r.zmp_ds_rms_mm:9.2f} {r.zmp_ss_rms_mm:9.2f}")


if __name__ == "__main__":  # pragma: no cover
    _main()

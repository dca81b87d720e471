"""MeshCat recording of a DART closed loop, as a consumer of its per-tick callback.

The simulation (:mod:`ismpc_edu.dart`) knows nothing of the views: a
:class:`DartRecorder` is passed as the ``callback`` of
:meth:`~ismpc_edu.dart.closed_loop.DartClosedLoop.run` (or of
:func:`~ismpc_edu.dart.simulate_dart.run_dart_scenario`) and records one frame every
``every`` ticks: the robot, the CoM, the measured ZMP, the current ZMP box, the restricted
box at the middle of the control horizon, and the push arrow.
:func:`record_dart_scenario` runs a scenario with a recorder and puts the
:class:`~ismpc_edu.viz.recording.RecordedRun` in ``result.extra["recording"]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ismpc_edu.viz.meshcat_overlays import Rect, TerrainBox
from ismpc_edu.viz.recording import RecordedRun, RunRecorder

__all__ = ["DartRecorder", "record_dart_scenario", "compare_dart_page", "bench_recorded_page"]


class DartRecorder:
    """Per-tick callback ``recorder(loop, tick)`` that records MeshCat frames.

    Parameters
    ----------
    every : int
        Keep one tick in ``every``.
    rgba : (4,) floats or None
        Colour of the recorded robot (None: the model's own colours).
    name : str
        Robot name in the scene.
    """

    def __init__(self, every: int = 3, rgba: Sequence[float] | None = None,
                 name: str = "robot") -> None:
        self.every = max(int(every), 1)
        self.rgba = rgba
        self.name = name
        self._rec: RunRecorder | None = None
        self._loop: Any = None

    def __call__(self, loop: Any, tick: Any) -> None:
        if self._rec is None:
            self._loop = loop
            self._rec = RunRecorder(loop.walker.skel, name=self.name, every=self.every,
                                    rgba=self.rgba)
        gait = loop.gait
        hz = tick.output.horizon
        c0 = 0.5 * (hz.nominal_lower + hz.nominal_upper)
        i = hz.lower.shape[0] // 2
        lo, hi = hz.lower[i], hz.upper[i]
        restricted = None
        if np.all(hi > lo):
            mid = 0.5 * (lo + hi)
            restricted = Rect(float(mid[0]), float(mid[1]), float(hi[0] - lo[0]),
                              float(hi[1] - lo[1]))
        zmp = np.asarray(tick.zmp, dtype=float)
        zmp3 = np.array([zmp[0], zmp[1], zmp[2] if zmp.size > 2 else 0.0])
        pushed = bool(np.any(tick.force != 0.0))
        self._rec.record(
            tick.t, loop.walker.skel, com=np.asarray(tick.com, dtype=float)[:3], zmp=zmp3,
            zmp_bounds=Rect(float(c0[0]), float(c0[1]), gait.zmp_box, gait.zmp_box,
                            z=float(zmp3[2])),
            zmp_restricted=restricted,
            push_point=np.asarray(tick.com, dtype=float)[:3] if pushed else None,
            push_force=tick.force if pushed else np.zeros(3),
        )

    def finish(self, label: str = "run") -> RecordedRun:
        """The recorded run, with the footstep rectangles and the terrain boxes."""
        if self._rec is None:
            raise ValueError("nothing recorded: pass the recorder as the loop's callback")
        loop = self._loop
        return self._rec.finish(footsteps=footstep_rects(loop.plan, loop.gait, loop.terrain),
                                terrain=terrain_boxes(loop.terrain), label=label)


def record_dart_scenario(scenario: str = "push", controller: str = "robust",
                         every: int = 3, rgba: Sequence[float] | None = None,
                         **kwargs: Any):
    """:func:`~ismpc_edu.dart.simulate_dart.run_dart_scenario` with a :class:`DartRecorder`;
    the :class:`RecordedRun` is in ``result.extra["recording"]``."""
    from ismpc_edu.dart.simulate_dart import run_dart_scenario

    rec = DartRecorder(every=every, rgba=rgba)
    user_cb = kwargs.pop("callback", None)

    def both(loop: Any, tick: Any) -> None:
        rec(loop, tick)
        if user_cb is not None:
            user_cb(loop, tick)

    res = run_dart_scenario(scenario, controller, callback=both, **kwargs)
    res.extra["recording"] = rec.finish(label=res.label or "run")
    return res


def compare_dart_page(scenario: str = "push", duration: float = 10.0, record_every: int = 3,
                      separation: float = 0.35, **kwargs: Any):
    """:func:`ismpc_edu.dart.compare.compare_dart` with MeshCat recorders and the
    side-by-side page (nominal on the left, +y; robust on the right, -y)."""
    from ismpc_edu.core.exceptions import ParameterError, check_range
    from ismpc_edu.dart.compare import compare_dart
    from ismpc_edu.viz.recording import animation_html

    check_range("separation", separation, 0.0, 10.0, unit="m")
    if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
        raise ParameterError(f"record_every must be an integer >= 1, got {record_every!r}")

    recs = {c: DartRecorder(every=record_every, name=c) for c in ("nominal", "robust")}

    def page(runs: dict) -> str:
        recorded = []
        for c in ("nominal", "robust"):
            run = recs[c].finish(label=runs[c].label)
            run.name = c
            runs[c].extra["recording"] = run
            recorded.append(run)
        return animation_html(recorded, offsets=[(0.0, separation / 2, 0.0),
                                                 (0.0, -separation / 2, 0.0)],
                              title=f"nominal (left) vs robust (right) IS-MPC, {scenario}")

    return compare_dart(scenario, duration, callbacks=recs, page=page, **kwargs)


def bench_recorded_page(duration: float = 10.0, repeats: int = 3) -> dict[str, Any]:
    """Build time (median of ``repeats``) and size of the self-contained MeshCat page of a
    recorded DART run (robust push, a frame every 3 ticks), what ``simulate --html`` and
    :func:`compare_dart_page` write."""
    import statistics
    import time

    from ismpc_edu.viz.recording import animation_html

    res = record_dart_scenario("push", "robust", every=3, duration=duration)
    rec = res.extra["recording"]
    times, page = [], ""
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        page = animation_html([rec])
        times.append(time.perf_counter() - t0)
    return {"build_s": statistics.median(times), "mb": len(page.encode("utf-8")) / 1e6,
            "frames": rec.n_frames, "nodes": len(rec.node_names), "repeats": len(times)}


def footstep_rects(plan: Any, gait: Any, terrain: Any) -> list[Rect]:
    """ZMP-box rectangles of the plan's footsteps (at the terrain's height)."""
    feet = [plan.initial_left, plan.initial_right, *plan.supports]
    z = (lambda x: float(terrain.height(x))) if terrain is not None else (lambda x: 0.0)
    return [Rect(f.x, f.y, gait.zmp_box, gait.zmp_box, z=z(f.x)) for f in feet]


def terrain_boxes(terrain: Any) -> list[TerrainBox]:
    """MeshCat boxes of a :class:`~ismpc_edu.dart.world.RampTerrain` (none when flat)."""
    if terrain is None:
        return []
    k = terrain.knots
    boxes = []
    for (x0, z0), (x1, z1) in zip(k[:-1], k[1:], strict=True):
        length = float(np.hypot(x1 - x0, z1 - z0))
        slope = float(np.degrees(np.arctan2(z1 - z0, x1 - x0)))
        boxes.append(TerrainBox.ramp(float(x0), length, 0.4, slope, z_start=float(z0)))
    return boxes

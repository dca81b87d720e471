"""Benchmark of the DART dashboards: slider feedback, DART re-run, live walk pace.

``python -m ismpc_edu.bench.dart_widgets [--json]`` prints, measured side by side in one
run (medians of ``--repeat`` runs):

* ``bound_status_ms``: the immediate feedback of a slider change (Props. 1-2 status);
* ``rerun_robust_s``: what releasing the r slider costs: the robust 10 s DART run plus the
  recorded 3D page and the redraw (the nominal run is cached);
* ``rerun_both_s``: the same when w_m changes (both robots re-run);
* ``live_rtf_*``: simulated / wall time of the live walk run unpaced (``walk_for``, with
  the 3D frames and plot redraws of the live view), next to a bare DART closed loop.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any


def run(duration: float = 10.0, repeat: int = 3, live_s: float = 3.0) -> dict[str, Any]:
    """Measure (see the module docstring); returns plain numbers."""
    from ismpc_edu.dart.closed_loop import DartClosedLoop
    from ismpc_edu.dart.options import DartOptions
    from ismpc_edu.widgets.dart_dashboard import DartComparison
    from ismpc_edu.widgets.dart_live import DartLive

    d = DartComparison("push", duration=duration, fps=10)
    d.run()
    status, robust, both = [], [], []
    for i in range(repeat):
        t0 = time.perf_counter()
        d.show_bounds()
        status.append((time.perf_counter() - t0) * 1e3)
        t0 = time.perf_counter()
        d.r.value = 0.010 + 0.001 * i  # re-runs the robust robot (no event loop here)
        robust.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        d.w_m.value = 0.5 + 0.01 * i  # re-runs both
        both.append(time.perf_counter() - t0)
    out: dict[str, Any] = {
        "dart_duration_s": duration,
        "bound_status_ms": statistics.median(status),
        "rerun_robust_s": statistics.median(robust),
        "rerun_both_s": statistics.median(both),
    }
    opts = DartOptions(midrange_source="observer", record_joints=False)
    for mode in ("robust", "both"):
        rtf, bare = [], []
        for _ in range(repeat):
            live = DartLive(mode)
            rtf.append(live.walk_for(live_s).realtime_factor)
            loop = DartClosedLoop("none", "robust", duration=live_s, options=opts)
            t0 = time.perf_counter()
            loop.run()
            bare.append(live_s / (time.perf_counter() - t0))
        out[f"live_rtf_{mode}_unpaced"] = statistics.median(rtf)
        out[f"bare_dart_rtf_next_to_{mode}"] = statistics.median(bare)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--duration", type=float, default=10.0)
    args = p.parse_args(argv)
    data = run(duration=args.duration, repeat=args.repeat)
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        for k, v in data.items():
            print(f"{k:32s} {v:.3f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

"""How soon nominal IS-MPC fails under a constant push, read on the DART NAO
(``python -m ismpc_edu.studies.dart_drift``).

Notebook 03 derives, from Eq. (10), the time from the onset of a constant push ``w`` to
nominal IS-MPC's first infeasible QP (:func:`~ismpc_edu.studies.lip_runs.nominal_drift_time`)
and checks it on the LIP (:func:`~ismpc_edu.studies.lip_runs.nominal_drift`). Here the
same pushes act on the DART NAO (the ``nao_dart`` gait, the default loop, the push at the
whole-body CoM from 2.5 s, noise seed 0, 10 s) next to the LIP with the same gait. The
committed rows (:data:`DRIFT_PATH`, ``--write``) are read by notebook 07;
``tests/test_dart_drift.py`` re-runs one and asserts what the notebook says of them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

from ismpc_edu.sim.safe_files import write_json

__all__ = ["DRIFT_PATH", "WRITE_COMMAND", "PUSHES", "ONSET", "dart_drift_row", "drift_rows",
           "load_drift", "main"]

#: The committed rows.
DRIFT_PATH = Path(__file__).resolve().parents[1] / "share" / "dart_drift.json"
WRITE_COMMAND = "python -m ismpc_edu.studies.dart_drift --write"
#: Pushes (m/s^2) and their onset (s): notebook 03's, on the DART gait.
PUSHES = (0.05, 0.06, 0.1, 0.2, 0.4, 0.71, 1.0)
ONSET = 2.5


def dart_drift_row(w: float, duration: float = 10.0) -> dict:
    """Nominal IS-MPC on the DART NAO under a constant lateral push ``w`` from
    :data:`ONSET`: the first infeasible QP and the fall, in s after the onset (None if
    none)."""
    from ismpc_edu.core.params import preset
    from ismpc_edu.dart.simulate_dart import run_dart_scenario
    from ismpc_edu.sim.scenarios import DART_DEFAULTS

    opts = dataclasses.replace(DART_DEFAULTS, push_acceleration=float(w), push_start=ONSET)
    res = run_dart_scenario("push", "nominal", gait=preset("nao_dart"), duration=duration,
                            scenario_options=opts)
    s, e = res.summary(), res.extra
    first = s["first_infeasible_time"]
    return {"w": float(w),
            "dart_first_infeasible_s": None if first is None else round(first - ONSET, 2),
            "dart_fall_s": None if not e["fell"] else round(e["fall_time"] - ONSET, 2)}


def drift_rows(pushes=PUSHES, duration: float = 10.0) -> list[dict]:
    """Per push: Eq. (10)'s time, the LIP's first infeasible QP and DART's (s after the
    onset), all on the ``nao_dart`` gait."""
    from ismpc_edu.core.params import preset
    from ismpc_edu.studies.lip_runs import nominal_drift

    lip = nominal_drift(preset("nao_dart"), pushes, onset=ONSET, duration=duration)
    rows = []
    for p in lip.points:
        row = {"w": p.w, "predicted_s": round(p.predicted_s, 2),
               "lip_first_infeasible_s": None if p.measured_s is None
               else round(p.measured_s, 2)}
        row.update({k: v for k, v in dart_drift_row(p.w, duration).items() if k != "w"})
        rows.append(row)
    return rows


def load_drift(path: Path | str = DRIFT_PATH) -> list[dict]:
    """The committed rows of :func:`drift_rows`."""
    return json.loads(Path(path).read_text(encoding="utf-8"))["rows"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m ismpc_edu.studies.dart_drift",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--write", action="store_true", help=f"write {DRIFT_PATH.name}")
    a = p.parse_args(argv)
    rows = drift_rows()
    for r in rows:
        print(r, flush=True)
    if a.write:
        write_json(DRIFT_PATH, {"command": WRITE_COMMAND, "rows": rows})
        print(f"wrote {DRIFT_PATH}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

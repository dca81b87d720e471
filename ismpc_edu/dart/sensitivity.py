"""Does the outcome hinge on one gain?  Who walks with each loop gain moved around its
chosen value, nominal against robust (``python -m ismpc_edu.dart.sensitivity``).

For each gain of :data:`GAINS` the configuration's loop options
(:data:`~ismpc_edu.dart.outcomes.CONFIGS`) are run with the gain at ``0.5 x`` and
``1.5 x`` its value (the ``--set`` names of :mod:`ismpc_edu.dart.loop_sets`); a gain whose
chosen value is 0 (a stabilizer part that is off) is run at the value of
:data:`ON_VALUES` instead (the part on).  Each setting runs the scenario for both
controllers over the given noise seeds (and course seeds for the ramps) and prints who
walked.
"""

from __future__ import annotations

import argparse
import dataclasses

from ismpc_edu.dart.loop_sets import apply_loop_sets
from ismpc_edu.dart.outcomes import CONFIGS, run_outcome

__all__ = ["GAINS", "ON_VALUES", "settings", "sensitivity", "main"]

#: the loop gains moved (``--set`` names)
GAINS = ("observer_rate", "blend_gain", "dcm_gain", "cop_admittance", "force_admittance",
         "zmp_feedback")
#: the value a gain that is off (0) is tried at
ON_VALUES = {"dcm_gain": 1.5, "cop_admittance": 0.3, "force_admittance": 2e-5,
             "zmp_feedback": 0.5}


def _value(options, name: str) -> float:
    from ismpc_edu.core.observer import StateObserverParams

    if name == "observer_rate":
        return (options.observer or StateObserverParams()).disturbance_rate
    if name == "blend_gain":
        return options.blend_gains[0]
    return getattr(options.stabilizer, name)


def settings(config: str, gains=GAINS) -> list[tuple[str, float]]:
    """``(gain, value)`` pairs to run for ``config``: the chosen value's 0.5 x and 1.5 x,
    or the :data:`ON_VALUES` of a gain that is off.  ``blend_gain`` only where the
    configuration's feedback is ``"blend"``."""
    opt = CONFIGS[config].options()
    out = []
    for g in gains:
        if g == "blend_gain" and opt.feedback != "blend":
            continue
        v = _value(opt, g)
        out += [(g, ON_VALUES[g])] if v == 0.0 else [(g, 0.5 * v), (g, 1.5 * v)]
    return out


def sensitivity(config: str, scenario: str, noise_seeds=(0, 1, 2), course_seeds=(0,),
                gains=GAINS, echo=print) -> list[dict]:
    """Rows ``{gain, value, controller, walked, runs, fall_times, infeasible}``."""
    base = CONFIGS[config].options()
    rows = []
    for gain, value in [("chosen", None), *settings(config, gains)]:
        opt = base if gain == "chosen" else apply_loop_sets(base, {gain: repr(value)})
        for ctrl in ("nominal", "robust"):
            runs = [run_outcome(config, scenario, ctrl, cs, ns,
                                options=dataclasses.replace(opt))
                    for cs in (course_seeds if scenario == "ramps" else (0,))
                    for ns in noise_seeds]
            row = {"gain": gain, "value": value, "controller": ctrl,
                   "walked": sum(not o.fell for o in runs), "runs": len(runs),
                   "fall_times": sorted(o.fall_time for o in runs if o.fell),
                   "infeasible": sum(o.infeasible for o in runs)}
            rows.append(row)
            if echo is not None:
                ft = ", ".join(f"{t:.2f}" for t in row["fall_times"]) or "-"
                val = "chosen" if value is None else f"{value:g}"
                echo(f"{config:15s} {scenario:6s} {gain:17s} {val:>8s} {ctrl:8s} "
                     f"{row['walked']}/{row['runs']} falls [{ft}] infQP {row['infeasible']}")
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m ismpc_edu.dart.sensitivity",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--configs", nargs="+", default=["paper"], choices=list(CONFIGS))
    p.add_argument("--scenarios", nargs="+", default=["push", "ramps"],
                   choices=["none", "push", "ramps"])
    p.add_argument("--noise-seeds", nargs="+", type=int, default=[0, 1, 2])
    p.add_argument("--course-seeds", nargs="+", type=int, default=[0])
    p.add_argument("--gains", nargs="+", default=list(GAINS), choices=list(GAINS))
    a = p.parse_args(argv)
    for c in a.configs:
        for sc in a.scenarios:
            sensitivity(c, sc, a.noise_seeds, a.course_seeds, a.gains)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

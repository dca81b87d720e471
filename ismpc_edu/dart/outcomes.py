"""Who walks: nominal against robust IS-MPC on the DART NAO, per configuration, scenario
and seed, printed as a table (``python -m ismpc_edu.dart.outcomes``).

A configuration is a gait, the loop options and the robust parameters per scenario
(:data:`CONFIGS`):

* ``paper``: ``--preset paper`` of ``simulate --plant dart`` (the ``nao_dart`` gait,
  :class:`~ismpc_edu.dart.simulate_dart.DartOptions` defaults: ``feedback="estimate"``
  with the stabilizer), the scenarios' robust parameters;
* ``certified``: ``--preset certified`` (T_c 0.15 s, delta = control_dt = 0.01 s, the
  certified loop: ``feedback="blend"`` 0.02, w_m rate-limited, r of the certificate);
* ``one_gait``: the ``nao_dart`` gait re-solved every ``delta = control_dt = 0.01`` s with
  ``T_c = 0.45`` s, ``T_p = 1.45`` s (:func:`one_gait`): the shortest control horizon on the
  0.05 s grid for which nominal IS-MPC's QPs are feasible undisturbed on the exact LIP
  (T_c 0.15 / 0.3 / 0.4 s: 834 / 848 / 757 of 1000 infeasible), with
  ``r = R_FRACTION d / (2 T_c)`` = 0.0539 m/s, which satisfies Eq. (20) and the exact
  (22)/(23) for the paper's Delta^max (0.08 m/s^2 with the rate-limited w_m, 0.28 m/s^2);
  the loop of ``paper`` (``feedback="estimate"``) with the certified w_m rate limit;
* ``one_gait_blend``: the same with ``feedback="blend"`` at the certified 0.02.

Under ``--scenario none`` the robust controller is given the push's robust parameters
(the scenario's own are Delta^max = 0 without restriction, i.e. nominal IS-MPC).

Per run the table gives: fell, fall time, infeasible QPs, ticks with the contact ZMP
outside the support polygon and the largest excursion, ticks with it within 1 mm of the
polygon's edge (the sole rocking about it), and for robust the largest band of the
disturbance the controller saw (:func:`~ismpc_edu.dart.infeasibility.seen_disturbance`, the
quantity Eq. (11) bounds by Delta^max; "-" when no QP was feasible).  The polygon is the
hull of the soles touching the ground, the ZMP that of the exact contact forces (no
sensor noise) on the horizontal plane: exact on flat ground, an approximation on the
ramps (the contacts are not coplanar there).

Usage::

    python -m ismpc_edu.dart.outcomes                       # all configs, none/push/ramps
    python -m ismpc_edu.dart.outcomes --configs paper --scenarios none --noise-seeds 0 1
    python -m ismpc_edu.dart.outcomes --markdown docs/dart_outcomes.md   # the committed file

``--markdown FILE`` writes the per-run table and the summary as Markdown
(:func:`markdown_report`); ``docs/dart_outcomes.md`` is that file for the default
arguments, and ``tests/test_dart_outcomes_file.py`` re-runs a subset of its rows and fails
when they no longer match.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import GaitParams, RobustParams, preset

__all__ = ["Config", "CONFIGS", "MARKDOWN_COMMAND", "Outcome", "one_gait", "run_outcome",
           "outcome_table", "summarise", "markdown_row", "markdown_report", "main"]

#: The command that writes the committed outcome file.
MARKDOWN_COMMAND = "python -m ismpc_edu.dart.outcomes --markdown docs/dart_outcomes.md"

SCENARIOS = ("none", "push", "ramps")


def one_gait() -> GaitParams:
    """The ``one_gait`` preset (``nao_dart`` re-solved every 0.01 s, T_c 0.45 s)."""
    return preset("one_gait")


@dataclass(frozen=True)
class Config:
    """A gait, its loop options and its robust parameters per scenario."""

    name: str
    gait: Callable[[], GaitParams]
    options: Callable[[], object]
    robust: Callable[[str, GaitParams], RobustParams]


def _scenario_robust(scenario: str, gait: GaitParams) -> RobustParams:
    from ismpc_edu.sim.scenarios import make_scenario

    return make_scenario("push" if scenario == "none" else scenario, gait).robust


def _certified_robust(scenario: str, gait: GaitParams) -> RobustParams:
    from ismpc_edu.dart.certification import certified_robust

    return certified_robust("push" if scenario == "none" else scenario, gait)


def _paper_options():
    from ismpc_edu.dart.options import DartOptions

    return DartOptions()


def _certified_options():
    from ismpc_edu.dart.certification import certified_dart_options

    return certified_dart_options()


def _one_gait_options(feedback: str):
    def make():
        from ismpc_edu.dart.certification import one_gait_dart_options

        return one_gait_dart_options(feedback=feedback)
    return make


def _one_gait_robust(scenario: str, gait: GaitParams) -> RobustParams:
    from ismpc_edu.dart.certification import one_gait_robust

    return one_gait_robust(scenario, gait)


CONFIGS: dict[str, Config] = {
    "paper": Config("paper", lambda: preset("nao_dart"), _paper_options, _scenario_robust),
    "certified": Config("certified", lambda: preset("certified"), _certified_options,
                        _certified_robust),
    "one_gait": Config("one_gait", one_gait, _one_gait_options("estimate"),
                       _one_gait_robust),
    "one_gait_blend": Config("one_gait_blend", one_gait, _one_gait_options("blend"),
                             _one_gait_robust),
}


@dataclass(frozen=True)
class Outcome:
    """One DART run of :func:`run_outcome`."""

    config: str
    scenario: str
    controller: str
    course_seed: int
    noise_seed: int
    fell: bool
    fall_time: float | None
    infeasible: int
    outside_ticks: int
    outside_max_m: float
    edge_ticks: int
    band_max: float | None
    r: float | None
    wall_s: float


def run_outcome(config: str, scenario: str, controller: str, course_seed: int = 0,
                noise_seed: int = 0, duration: float = 10.0, options=None,
                scenario_options=None) -> Outcome:
    """One 10 s DART run of ``config`` (:data:`CONFIGS`); ``options`` overrides the
    configuration's loop options, ``scenario_options`` (a
    :class:`~ismpc_edu.sim.scenarios.ScenarioOptions`) the DART scenario defaults."""
    from ismpc_edu.dart.closed_loop import DartClosedLoop
    from ismpc_edu.dart.infeasibility import seen_disturbance

    if config not in CONFIGS:
        raise ParameterError(f"config must be one of {sorted(CONFIGS)}, got {config!r}")
    if scenario not in SCENARIOS:
        raise ParameterError(f"scenario must be one of {SCENARIOS}, got {scenario!r}")
    cfg = CONFIGS[config]
    gait = cfg.gait()
    opt = dataclasses.replace(options or cfg.options(), noise_seed=int(noise_seed))
    rp = cfg.robust(scenario, gait)
    t0 = time.perf_counter()
    loop = DartClosedLoop(scenario, controller, gait=gait, robust=rp, duration=duration,
                          seed=int(course_seed), options=opt,
                          scenario_options=scenario_options)
    res = loop.run()
    s, e = res.summary(), res.extra
    band = None
    if controller == "robust":
        b = seen_disturbance(res, loop.controller)["band"]
        b = b[np.isfinite(b)]
        band = float(b.max()) if b.size else None  # no feasible tick: nothing seen
    return Outcome(config, scenario, controller, int(course_seed), int(noise_seed),
                   bool(e["fell"]), e["fall_time"], int(s["infeasible_steps"]),
                   int(e["zmp_outside_polygon_ticks"]), float(e["zmp_outside_polygon_max_m"]),
                   int(e["zmp_at_polygon_edge_ticks"]), band,
                   e["r"] if controller == "robust" else None,
                   time.perf_counter() - t0)


def outcome_table(configs=tuple(CONFIGS), scenarios=SCENARIOS, controllers=("nominal",
                  "robust"), course_seeds=range(5), noise_seeds=range(5),
                  duration: float = 10.0, echo: Callable[[Outcome], None] | None = None
                  ) -> list[Outcome]:
    """All runs: per config, scenario and controller, the noise seeds (and for the ramps
    the course seeds too; push and none have one course)."""
    out = []
    for c in configs:
        for sc in scenarios:
            courses = course_seeds if sc == "ramps" else (0,)
            for ctrl in controllers:
                for cs in courses:
                    for ns in noise_seeds:
                        o = run_outcome(c, sc, ctrl, cs, ns, duration)
                        out.append(o)
                        if echo is not None:
                            echo(o)
    return out


def summarise(rows: list[Outcome]) -> list[dict]:
    """Per (config, scenario, controller): walked / runs, fall times, infeasible QPs,
    contact-ZMP-outside ticks (total and largest excursion), edge ticks, largest band."""
    keys = []
    for o in rows:
        k = (o.config, o.scenario, o.controller)
        if k not in keys:
            keys.append(k)
    out = []
    for k in keys:
        sel = [o for o in rows if (o.config, o.scenario, o.controller) == k]
        falls = sorted(o.fall_time for o in sel if o.fell)
        bands = [o.band_max for o in sel if o.band_max is not None]
        out.append({
            "config": k[0], "scenario": k[1], "controller": k[2],
            "walked": sum(not o.fell for o in sel), "runs": len(sel),
            "fall_times": falls,
            "infeasible_total": sum(o.infeasible for o in sel),
            "infeasible_max": max(o.infeasible for o in sel),
            "runs_with_infeasible": sum(o.infeasible > 0 for o in sel),
            "outside_ticks": sum(o.outside_ticks for o in sel),
            "outside_max_m": max(o.outside_max_m for o in sel),
            "edge_ticks_max": max(o.edge_ticks for o in sel),
            "band_max": max(bands) if bands else None,
        })
    return out


def _line(o: Outcome) -> str:
    ft = "-" if o.fall_time is None else f"{o.fall_time:.2f}"
    band = "-" if o.band_max is None else f"{o.band_max:.3f}"
    return (f"{o.config:15s} {o.scenario:6s} {o.controller:8s} {o.course_seed:4d} "
            f"{o.noise_seed:5d} {'fell' if o.fell else 'walk':5s} {ft:>6s} {o.infeasible:5d} "
            f"{o.outside_ticks:4d} {1000 * o.outside_max_m:6.2f} {o.edge_ticks:4d} "
            f"{band:>6s} {o.wall_s:5.1f}")


#: Columns of the per-run Markdown table (:func:`markdown_row`).
RUN_COLUMNS = ("config", "scenario", "controller", "course seed", "noise seed", "outcome",
               "fall (s)", "infeasible QPs", "ZMP outside polygon (ticks)",
               "largest outside (mm)", "edge ticks", "largest band (m/s²)")


def markdown_row(o: Outcome) -> str:
    """One run as a row of the per-run Markdown table (no wall time: it varies)."""
    cells = (o.config, o.scenario, o.controller, str(o.course_seed), str(o.noise_seed),
             "falls" if o.fell else "walks",
             "-" if o.fall_time is None else f"{o.fall_time:.2f}", str(o.infeasible),
             str(o.outside_ticks), f"{1000 * o.outside_max_m:.2f}", str(o.edge_ticks),
             "-" if o.band_max is None else f"{o.band_max:.3f}")
    return "| " + " | ".join(cells) + " |"


def _summary_row(s: dict) -> str:
    ft = s["fall_times"]
    falls = "-" if not ft else (f"{ft[0]:.2f}" if len(ft) == 1 else f"{ft[0]:.2f}-{ft[-1]:.2f}")
    band = "-" if s["band_max"] is None else f"{s['band_max']:.3f}"
    cells = (s["config"], s["scenario"], s["controller"], f"{s['walked']}/{s['runs']}", falls,
             f"{s['infeasible_total']} ({s['runs_with_infeasible']} runs)",
             f"{s['outside_ticks']} ({1000 * s['outside_max_m']:.2f})",
             str(s["edge_ticks_max"]), band)
    return "| " + " | ".join(cells) + " |"


def markdown_report(rows: list[Outcome], command: str = MARKDOWN_COMMAND,
                    duration: float = 10.0) -> str:
    """The summary and the per-run table of ``rows`` (runs of ``duration`` s) as a
    Markdown document."""
    head = ("# Who walks on the DART NAO: nominal against robust IS-MPC\n\n"
            f"Generated by `{command}` from the code of the commit it is committed with "
            "(do not edit by hand; `tests/test_dart_outcomes_file.py` re-runs the `paper` "
            "rows of `none` and `push`, noise seeds 0-1, and fails when they differ). "
            "The configurations are those of `ismpc_edu/dart/outcomes.py` (`CONFIGS`); "
            f"{duration:g} s runs; none/push: one course, the noise seeds; ramps: course seeds x "
            "noise seeds. \"ZMP outside polygon\": ticks with the exact contact ZMP "
            "outside the hull of the soles on the ground, and the largest distance; "
            "\"edge ticks\": ticks within 1 mm of its edge; \"largest band\": the largest "
            "disturbance band the robust controller saw (Eq. (11), "
            "`infeasibility.seen_disturbance`; \"-\": no feasible QP).\n")
    summary = ["## Summary", "",
               "| config | scenario | controller | walked | falls (s) | infeasible QPs "
               "(runs with any) | ZMP outside polygon (ticks, largest mm) | most edge ticks "
               "in a run | largest band (m/s²) |",
               "|" + "---|" * 9]
    summary += [_summary_row(s) for s in summarise(rows)]
    runs = ["## Per run", "", "| " + " | ".join(RUN_COLUMNS) + " |",
            "|" + "---|" * len(RUN_COLUMNS)]
    runs += [markdown_row(o) for o in rows]
    return "\n".join([head, *summary, "", *runs, ""])


def main(argv: list[str] | None = None) -> int:
    """Print the per-run table, then the summary per configuration/scenario/controller."""
    p = argparse.ArgumentParser(prog="python -m ismpc_edu.dart.outcomes",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    p.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), choices=SCENARIOS)
    p.add_argument("--controllers", nargs="+", default=["nominal", "robust"],
                   choices=["nominal", "robust"])
    p.add_argument("--course-seeds", nargs="+", type=int, default=list(range(5)))
    p.add_argument("--noise-seeds", nargs="+", type=int, default=list(range(5)))
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--markdown", metavar="FILE", default=None,
                   help="also write the summary and the per-run table as Markdown to FILE")
    a = p.parse_args(argv)
    print("config          scen   ctrl     crs  noise out    fall   infQP  out  max_mm edge"
          "   band  wall")
    rows = outcome_table(a.configs, a.scenarios, a.controllers, a.course_seeds,
                         a.noise_seeds, a.duration, echo=lambda o: print(_line(o), flush=True))
    print("\nsummary: walked/runs, fall times (s), infeasible QPs (total, max per run, runs "
          "with any), contact ZMP outside the polygon (ticks, largest mm), most edge ticks "
          "in a run, largest band seen (m/s^2)")
    for s in summarise(rows):
        ft = ", ".join(f"{t:.2f}" for t in s["fall_times"]) or "-"
        band = "-" if s["band_max"] is None else f"{s['band_max']:.3f}"
        print(f"{s['config']:15s} {s['scenario']:6s} {s['controller']:8s} "
              f"{s['walked']}/{s['runs']}  falls [{ft}]  infQP {s['infeasible_total']} "
              f"(max {s['infeasible_max']}, {s['runs_with_infeasible']} runs)  outside "
              f"{s['outside_ticks']} ({1000 * s['outside_max_m']:.2f} mm)  edge<= "
              f"{s['edge_ticks_max']}  band {band}")
    if a.markdown:
        from pathlib import Path

        cmd = "python -m ismpc_edu.dart.outcomes " + " ".join(
            argv if argv is not None else sys.argv[1:])
        Path(a.markdown).write_text(markdown_report(rows, command=cmd.strip(),
                                                    duration=a.duration))
        print(f"wrote {a.markdown}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

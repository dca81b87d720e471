"""How big a sweep is, before it is expanded: runs, estimated time, workers.

:func:`estimate` computes the number of runs and the simulated time from the axes alone
(the product of their lengths; the durations' mean), so a spec of ten million runs is
refused in microseconds instead of after minutes of expansion and gigabytes of memory.
The wall time is a rough guide from :data:`COST_PER_SIM_S` (wall seconds per simulated
second of one run on one worker; the engine measures the real cost on its first runs).

* more than :data:`MAX_RUNS` runs: refused, always (split the spec);
* more than :data:`CONFIRM_MINUTES` of estimated wall time: the CLI asks for ``--yes``;
* ``--workers`` above :data:`WORKERS_PER_CORE` times the cores: lowered, with a warning.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Protocol

from ismpc_edu.core.exceptions import ParameterError


class HasAxes(Protocol):
    """What :func:`estimate` reads of a :class:`~ismpc_edu.sweep.spec.SweepSpec` (the
    spec module imports this one: no import back)."""

    @property
    def axis_values(self) -> dict[str, list[Any]]: ...

#: Largest sweep that is expanded at all (an expanded run holds about a kilobyte).
MAX_RUNS = 1_000_000
#: Estimated wall time above which the CLI wants ``--yes`` (min).
CONFIRM_MINUTES = 30.0
#: Wall seconds per simulated second of one run, per plant (an upper guide: a LIP loop
#: runs about a hundred times faster than real time, the DART NAO a few times).
COST_PER_SIM_S = {"lip": 0.015, "dart": 0.4}
#: Worker processes allowed per core for a local cluster.
WORKERS_PER_CORE = 4


def cores() -> int:
    """The cores this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not Linux
        return max(os.cpu_count() or 1, 1)


@dataclass(frozen=True)
class Budget:
    """Size of a sweep: ``runs``, total simulated seconds and the estimated wall time
    (s) of all runs on one worker."""

    runs: int
    sim_seconds: float
    work_s: float

    def minutes(self, workers: int) -> float:
        """Estimated wall time on ``workers`` local workers (min): no faster than one run
        per core at a time."""
        return self.work_s / max(min(workers, self.runs, cores()), 1) / 60.0

    def describe(self, workers: int | None) -> str:
        """``"N runs, about T min on W workers"`` (``workers=None``: of one worker's work,
        for a cluster whose size is not known yet)."""
        if workers is None:
            return f"{self.runs} runs, about {_duration(self.minutes(1))} of one worker's work"
        return (f"{self.runs} runs, about {_duration(self.minutes(workers))} on {workers} "
                f"worker{'s' if workers != 1 else ''}")


def _duration(minutes: float) -> str:
    if minutes < 1.0:
        return f"{max(minutes * 60.0, 1.0):.0f} s"
    if minutes < 120.0:
        return f"{minutes:.0f} min"
    return f"{minutes / 60.0:.1f} h"


def estimate(spec: HasAxes) -> Budget:
    """The spec's size from its axes, without expanding it."""
    values = spec.axis_values
    n = 1
    for v in values.values():
        n *= len(v)
    durations = [float(d) for d in values["duration"]]
    mean_duration = sum(durations) / len(durations)
    plants = values["plant"]
    per_run = sum(COST_PER_SIM_S.get(p, max(COST_PER_SIM_S.values())) for p in plants) \
        / len(plants) * mean_duration
    return Budget(runs=n, sim_seconds=n * mean_duration, work_s=n * per_run)


def check_size(n_runs: int) -> None:
    """Refuse a sweep of more than :data:`MAX_RUNS` runs (before it is expanded)."""
    if n_runs > MAX_RUNS:
        raise ParameterError(
            f"the sweep has {n_runs} runs (the product of its axes); at most {MAX_RUNS} "
            f"are expanded at once: split it into several specs (e.g. one per value of "
            f"its longest axis) or use fewer values")


def check_budget(budget: Budget, workers: int | None, yes: bool) -> str:
    """The size line for the user; refuse a sweep above :data:`CONFIRM_MINUTES` unless
    ``yes``.

    Raises
    ------
    ParameterError
        For a sweep above :data:`MAX_RUNS` runs, or above the time limit without ``yes``.
    """
    check_size(budget.runs)
    line = budget.describe(workers)
    if not yes and budget.minutes(workers or 1) > CONFIRM_MINUTES:
        raise ParameterError(f"{line}: pass --yes to run a sweep estimated above "
                             f"{CONFIRM_MINUTES:g} min")
    return line


def bounded_workers(workers: int | None) -> tuple[int, str | None]:
    """Worker processes of a local cluster: ``workers`` (default: the cores), lowered to
    :data:`WORKERS_PER_CORE` per core; returns it and a warning when it was lowered."""
    n_cores = cores()
    if workers is None:
        return n_cores, None
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    top = WORKERS_PER_CORE * n_cores
    if workers > top:
        return top, (f"--workers {workers} is more than {WORKERS_PER_CORE} per core on "
                     f"{n_cores} core{'s' if n_cores != 1 else ''}: using {top}")
    return workers, None

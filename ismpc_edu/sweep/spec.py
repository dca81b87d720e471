"""What a sweep runs: :class:`SweepSpec` (a TOML file or the same as a dataclass) and the
runs it expands to (:class:`RunConfig`, one per point of the product of the axes).

A spec holds a base (plant, scenario, controller, preset, seed, duration) and axes. An
axis is any of

* the base fields themselves (``controller = ["nominal", "robust"]``, ``seed = [0, 1]``);
* any :class:`~ismpc_edu.core.params.GaitParams` / :class:`~ismpc_edu.core.params.RobustParams`
  field, or any name :func:`~ismpc_edu.sim.overrides.apply_overrides` accepts (as ``--set``);
* any :class:`~ismpc_edu.sim.scenarios.ScenarioOptions` field (found with
  :func:`dataclasses.fields`, so new scenario knobs are sweepable as soon as they exist).

A list is an axis, a scalar a fixed value; ``{start, stop, num}`` is ``numpy.linspace``
and ``{start, stop, step}`` an inclusive ``arange``. The runs are the product of all axes:
the base fields first (plant, scenario, controller, preset, seed, duration), then the
other axes in the order they are written; the last one varies fastest. Every value is checked
up front with the parameter's own validation, so a bad spec fails before any run with a
:class:`~ismpc_edu.core.exceptions.ParameterError` naming the field and its range.

The TOML form (the top level may also hold axes; ``[axes]`` is the usual place)::

    plant = "lip"                        # or "dart"
    scenario = "random"
    preset = "paper"                     # optional: "paper" (LIP) / "nao_dart" (DART);
                                         # "certified": its r, Delta and DART loop options
    controller = ["nominal", "robust"]   # a list at top level is an axis too
    duration = 10.0
    metrics = ["infeasible_steps", "internally_stable"]   # optional: default all
    [meta]                               # optional, ignored by the runs: provenance
    commit = "..."
    [axes]
    delta_max = [0.02, 0.05, 0.08]
    r = [0.02, 0.05]
    seed = [0, 1]
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ismpc_edu.core.exceptions import ParameterError, check_range
from ismpc_edu.core.params import PRESETS, GaitParams, RobustParams, preset
from ismpc_edu.sim.overrides import apply_overrides
from ismpc_edu.sim.scenarios import CONTROLLERS, SCENARIOS, ScenarioOptions, make_scenario

PLANTS = ("lip", "dart")
#: Fields of the spec that are not parameters of the gait, robust controller or scenario.
BASE_FIELDS = ("plant", "scenario", "controller", "preset", "seed", "duration")
#: Top-level keys of a spec file that are settings, never axes.
SETTINGS = ("name", "metrics", "batch_seconds", "axes", "meta")
#: Default preset per plant (the paper's z_c = 0.33 m is out of the DART NAO's reach).
DEFAULT_PRESET = {"lip": "paper", "dart": "nao_dart"}


def scenario_option_names() -> tuple[str, ...]:
    """Fields of :class:`~ismpc_edu.sim.scenarios.ScenarioOptions` (each one is sweepable)."""
    return tuple(f.name for f in dataclasses.fields(ScenarioOptions))


def parameter_names() -> tuple[str, ...]:
    """Fields of GaitParams and RobustParams (canonical ``--set`` names)."""
    return tuple(f.name for f in dataclasses.fields(GaitParams)) + tuple(
        f.name for f in dataclasses.fields(RobustParams))


@dataclass(frozen=True)
class RunConfig:
    """One run of a sweep, fully resolved: everything the closed loop is built from.

    ``values`` holds the axis values of this run under the names the spec used (an alias
    of ``--set`` stays an alias there), ``params_hash`` a hash of all the other fields.
    """

    plant: str
    scenario: str
    controller: str
    preset: str
    seed: int
    duration: float
    gait: GaitParams
    robust: RobustParams
    options: ScenarioOptions
    values: tuple[tuple[str, Any], ...] = ()
    params_hash: str = ""

    def full_parameters(self) -> dict[str, Any]:
        """Every parameter of the run, as a flat dict (the table's parameter columns)."""
        out: dict[str, Any] = {k: getattr(self, k) for k in BASE_FIELDS}
        out.update(dataclasses.asdict(self.gait))
        out.update(dataclasses.asdict(self.robust))
        out.update(dataclasses.asdict(self.options))
        for k, v in self.values:
            out.setdefault(k, v)
        return out

    @property
    def estimated_sim_seconds(self) -> float:
        """Simulated time, the basis of the cost estimate used for batching."""
        return float(self.duration)


def params_hash(plant: str, scenario: str, controller: str, preset_name: str, seed: int,
                duration: float, gait: GaitParams, robust: RobustParams,
                options: ScenarioOptions) -> str:
    """SHA-256 (first 16 hex digits) of the run's full parameters, in canonical JSON.

    It is the key of resume: a run whose hash is already in the table is not run again.
    The package version is not part of it (it is a column of its own).
    """
    doc = {"plant": plant, "scenario": scenario, "controller": controller,
           "preset": preset_name, "seed": int(seed), "duration": float(duration),
           "gait": dataclasses.asdict(gait), "robust": dataclasses.asdict(robust),
           "scenario_options": dataclasses.asdict(options)}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@lru_cache(maxsize=64)
def _scenario_robust(scenario: str) -> RobustParams:
    """The scenario's own robust parameters (what ``simulate`` starts from)."""
    return make_scenario(scenario, preset("paper")).robust


def _robust_overridden(over: Mapping[str, Any]) -> bool:
    """Whether any override names a RobustParams field (or its alias)."""
    from ismpc_edu.sim.overrides import canonical_name

    fields = {f.name for f in dataclasses.fields(RobustParams)}
    return any(canonical_name(k) in fields for k in over)


@lru_cache(maxsize=64)
def _certified_robust(scenario: str, gait: GaitParams) -> RobustParams:
    """The ``certified`` preset's robust parameters (its r and Delta, exact bounds), as
    ``simulate --preset certified`` takes them when no robust parameter is set."""
    from ismpc_edu.dart.certification import certified_robust

    return certified_robust(scenario, gait)


def _expand_values(name: str, value: Any) -> list[Any]:
    """An axis as a list: a list as is, a range table expanded, a scalar as one value."""
    if isinstance(value, Mapping):
        keys = set(value)
        if not ({"start", "stop"} <= keys and len(keys & {"num", "step"}) == 1
                and keys <= {"start", "stop", "num", "step"}):
            raise ParameterError(
                f"axis {name}: a range is {{start, stop, num}} or {{start, stop, step}}, "
                f"got {dict(value)!r}")
        start = check_range(f"{name}.start", value["start"])
        stop = check_range(f"{name}.stop", value["stop"])
        if "num" in value:
            num = value["num"]
            if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= 100000:
                raise ParameterError(f"{name}.num must be an integer in [1, 100000], got {num!r}")
            vals = np.linspace(start, stop, num)
        else:
            step = check_range(f"{name}.step", value["step"], 0.0, None, low_open=True)
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            if n < 1 or n > 100000:
                raise ParameterError(f"{name}: range gives {n} values; allowed [1, 100000]")
            vals = start + step * np.arange(n)
        out = [float(round(v, 12)) for v in vals]
        if all(isinstance(value[k], int) for k in value if k != "num"):
            out = [int(v) if float(v).is_integer() else v for v in out]
        return out
    if isinstance(value, (list, tuple)):
        if not value:
            raise ParameterError(f"axis {name} is empty: give at least one value")
        return list(value)
    return [value]


@dataclass
class SweepSpec:
    """A sweep: a base run and axes; the runs are the product of the axes.

    Parameters
    ----------
    plant, scenario, controller, preset, seed, duration : value or list of values
        The base of every run; a list makes that field an axis. ``preset=None`` takes
        ``"paper"`` on the LIP and ``"nao_dart"`` on DART.
    axes : dict
        Name -> list of values (an axis), range table or scalar (a fixed value). Names:
        the base fields above, any ``--set`` name (GaitParams / RobustParams fields) or any
        :class:`~ismpc_edu.sim.scenarios.ScenarioOptions` field.
    metrics : list of str or None
        Keys of ``simulate --json`` (``SimulationResult.summary()``) to keep; None keeps
        all of them. An unknown name is refused, with the closest known ones
        (:mod:`~ismpc_edu.sweep.metric_names`).
    name : str
        A label (shown by the CLI).
    batch_seconds : float
        Target length of one Dask task of LIP runs (s); DART runs are one task each.

    Raises
    ------
    ParameterError
        On construction, for an unknown name or any value out of its range (the message
        names the field and the allowed range, as ``--set`` does).
    """

    plant: str | Sequence[str] = "lip"
    scenario: str | Sequence[str] = "push"
    controller: str | Sequence[str] = "robust"
    preset: str | Sequence[str] | None = None
    seed: int | Sequence[int] = 0
    duration: float | Sequence[float] = 10.0
    axes: dict[str, Any] = field(default_factory=dict)
    metrics: Sequence[str] | None = None
    name: str = ""
    batch_seconds: float = 0.5

    def __post_init__(self) -> None:
        check_range("batch_seconds", self.batch_seconds, 0.0, 3600.0)
        if self.metrics is not None:
            if isinstance(self.metrics, str) or not all(isinstance(m, str)
                                                        for m in self.metrics):
                raise ParameterError(f"metrics must be a list of names, got {self.metrics!r}")
            self.metrics = list(self.metrics)
        self.axes = dict(self.axes)
        defaults = {f.name: f.default for f in dataclasses.fields(SweepSpec)}
        for k in [k for k in self.axes if k in BASE_FIELDS]:  # e.g. seed in [axes]
            if getattr(self, k) != defaults[k]:
                raise ParameterError(f"{k} is given both as a field and in axes")
            setattr(self, k, self.axes.pop(k))
        self._axes = self._collect_axes()
        self._check_each_value()
        from ismpc_edu.sweep.metric_names import check_metrics

        check_metrics(self.metrics, self._axes["plant"])
        self._runs: list[RunConfig] | None = None

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> SweepSpec:
        """Build a spec from a parsed TOML document (or any mapping of the same shape)."""
        doc = dict(doc)
        doc.pop("meta", None)  # provenance (e.g. the commit a table was made at): no run
        axes = dict(doc.pop("axes", {}) or {})
        kw: dict[str, Any] = {}
        for key in list(doc):
            if key in BASE_FIELDS or key in SETTINGS:
                kw[key] = doc.pop(key)
        for key, value in doc.items():  # other top-level names: axes or fixed values
            if key in axes:
                raise ParameterError(f"{key} is given both at the top level and in [axes]")
            axes[key] = value
        return cls(axes=axes, **kw)

    @classmethod
    def from_toml(cls, path: str | Path) -> SweepSpec:
        """Read a spec from a TOML file (see the module docstring for the form)."""
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib  # type: ignore[no-redef]
        p = Path(path)
        if not p.is_file():
            raise ParameterError(f"sweep spec {str(p)!r} does not exist")
        try:
            doc = tomllib.loads(p.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"sweep spec {str(p)!r} is not valid TOML: {exc}") from exc
        return cls.from_dict(doc)

    # ------------------------------------------------------------------ axes
    def _collect_axes(self) -> dict[str, list[Any]]:
        out: dict[str, list[Any]] = {}
        for k in BASE_FIELDS:
            out[k] = _expand_values(k, getattr(self, k))
        for k, v in self.axes.items():
            if not isinstance(k, str) or not k:
                raise ParameterError(f"axis names must be non-empty strings, got {k!r}")
            out[k] = _expand_values(k, v)
        return out

    @property
    def axis_values(self) -> dict[str, list[Any]]:
        """Every field with its values (one value: fixed; several: an axis)."""
        return {k: list(v) for k, v in self._axes.items()}

    @property
    def axis_names(self) -> list[str]:
        """The fields that really vary (more than one value)."""
        return [k for k, v in self._axes.items() if len(v) > 1]

    @property
    def n_runs(self) -> int:
        return math.prod(len(v) for v in self._axes.values())

    def _check_each_value(self) -> None:
        """Every value alone against the base: clear errors before any product."""
        ax = self._axes
        for v in ax["plant"]:
            if v not in PLANTS:
                raise ParameterError(f"plant must be one of {PLANTS}, got {v!r}")
        for v in ax["scenario"]:
            if v not in SCENARIOS:
                raise ParameterError(f"scenario must be one of {SCENARIOS}, got {v!r}")
        for v in ax["controller"]:
            if v not in CONTROLLERS:
                raise ParameterError(f"controller must be one of {CONTROLLERS}, got {v!r}")
        for v in ax["preset"]:
            if v is not None and v not in PRESETS:
                raise ParameterError(f"preset must be one of {sorted(PRESETS)}, got {v!r}")
        for v in ax["seed"]:
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ParameterError(f"seed must be an integer in [0, 4294967295], got {v!r}")
            check_range("seed", v, 0, 2**32 - 1)
        for v in ax["duration"]:
            check_range("duration", v, 0.01, 600.0, unit="s")
        opt_names = scenario_option_names()
        base_gait = preset("paper")
        base_robust = RobustParams()
        for name, values in ax.items():
            if name in BASE_FIELDS:
                continue
            for v in values:
                try:
                    if name in opt_names:
                        _scenario_options({name: v})
                    else:
                        apply_overrides(base_gait, base_robust, {name: _as_override(v)})
                except ParameterError as exc:
                    body = _body(exc)
                    if body.startswith("unknown parameter"):
                        raise ParameterError(
                            f"unknown sweep axis {name!r}; known: base fields "
                            f"{list(BASE_FIELDS)}, parameters {sorted(parameter_names())} "
                            f"(and the aliases of --set), scenario options "
                            f"{sorted(opt_names)}") from None
                    if not body.startswith(name):
                        continue  # about another field (a relative range): checked per run
                    raise ParameterError(f"axis {name}={v!r}: {body}") from None

    # ------------------------------------------------------------------ runs
    def runs(self) -> list[RunConfig]:
        """All runs (the product of the axes), resolved and validated.

        Raises
        ------
        ParameterError
            If a combination of axis values is invalid (e.g. a preview horizon shorter
            than the control horizon); the message names the run's axis values. For a
            spec of more than :data:`~ismpc_edu.sweep.budget.MAX_RUNS` runs, before
            expanding it.
        """
        if self._runs is None:
            from ismpc_edu.sweep.budget import check_size

            check_size(self.n_runs)
            self._runs = list(self._iter_runs())
        return self._runs

    def _iter_runs(self) -> Iterator[RunConfig]:
        names = list(self._axes)
        opt_names = set(scenario_option_names())
        varying = set(self.axis_names)
        for combo in itertools.product(*(self._axes[k] for k in names)):
            point = dict(zip(names, combo, strict=True))
            plant = point["plant"]
            preset_name = point["preset"] or DEFAULT_PRESET[plant]
            over = {k: _as_override(v) for k, v in point.items()
                    if k not in BASE_FIELDS and k not in opt_names}
            opts = {k: v for k, v in point.items() if k in opt_names}
            try:
                gait, robust = apply_overrides(preset(preset_name),
                                               _scenario_robust(point["scenario"]), over)
                if preset_name == "certified" and not _robust_overridden(over):
                    robust = _certified_robust(point["scenario"], gait)
                options = _scenario_options(opts)
            except ParameterError as exc:
                where = ", ".join(f"{k}={point[k]!r}" for k in names if k in varying)
                raise ParameterError(f"run with {where or 'the base values'}: {_body(exc)}"
                                     ) from None
            seed, duration = int(point["seed"]), float(point["duration"])
            h = params_hash(plant, point["scenario"], point["controller"], preset_name, seed,
                            duration, gait, robust, options)
            values = tuple((k, point[k]) for k in names if k not in BASE_FIELDS)
            yield RunConfig(plant=plant, scenario=point["scenario"],
                            controller=point["controller"], preset=preset_name, seed=seed,
                            duration=duration, gait=gait, robust=robust, options=options,
                            values=values, params_hash=h)

    def to_dict(self) -> dict[str, Any]:
        """The spec as a plain mapping (the same shape as the TOML form)."""
        out: dict[str, Any] = {k: getattr(self, k) for k in BASE_FIELDS}
        out["axes"] = dict(self.axes)
        out.update(metrics=self.metrics, name=self.name, batch_seconds=self.batch_seconds)
        return out


def _as_override(v: Any) -> Any:
    """A value as ``apply_overrides`` takes it (``None`` spelled as ``--set`` does)."""
    return "none" if v is None else v


def _scenario_options(values: Mapping[str, Any]) -> ScenarioOptions:
    """ScenarioOptions with fields changed (an int where the default is a float becomes a
    float); its own validation names the field and range."""
    base = ScenarioOptions()
    changes = {}
    for k, v in values.items():
        default = getattr(base, k)
        if isinstance(default, float) and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        changes[k] = v
    return dataclasses.replace(base, **changes)


def _body(exc: ParameterError) -> str:
    """The message without the ``--set NAME=VALUE: `` prefix of ``apply_overrides`` (the
    sweep says which axis value or run it is about)."""
    msg = str(exc)
    if msg.startswith("--set ") and ": " in msg:
        return msg.split(": ", 1)[1]
    return msg

"""Validated command-line input for every ``ismpc-edu`` subcommand.

* argparse types (:func:`bounded_float`, :func:`bounded_int`, :func:`output_file`,
  :func:`assignment`) that reject a bad value while the command line is parsed, before any
  work, with a message naming the option and its allowed range (argparse prefixes
  ``argument --seed:`` and exits with code 2);
* :func:`resolve_sets`: the ``--set NAME=VALUE`` items, split into gait/robust fields
  (with the paper's symbols as aliases, :data:`ismpc_edu.sim.overrides.ALIASES`), the scenario's
  knobs (:class:`ismpc_edu.sim.scenarios.ScenarioOptions`) and the mid-range source ``w_m``;
* :func:`finish_parser`: help texts with defaults, the parameter table, no RST markup.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass, field

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.sim.overrides import (
    PARAMETER_HELP,
    aliases_of,
    apply_overrides,
    canonical_name,
    parse_assignments,
)
from ismpc_edu.sim.scenarios import MIDRANGE_SOURCES, ScenarioOptions


class OptionError(ParameterError, argparse.ArgumentTypeError):
    """A command-line option's value is invalid (raised by the argparse types below):
    argparse reports its message after the option's name and exits with code 2."""


#: largest seed numpy's generators accept from the command line
SEED_MAX = 2**32 - 1


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise OptionError(f"must be a number, got {text!r}") from None


def bounded_float(low: float, high: float, unit: str = "", *,
                  low_open: bool = False) -> Callable[[str], float]:
    """An argparse ``type``: a finite float in ``[low, high]`` (``(low, high]`` if
    ``low_open``), else an :class:`OptionError` stating the range."""
    lb = "(" if low_open else "["
    rng = f"{lb}{low:g}, {high:g}]" + (f" {unit}" if unit else "")

    def parse(text: str) -> float:
        v = _number(text)
        if not math.isfinite(v) or not (low < v if low_open else low <= v) or v > high:
            raise OptionError(f"must be in {rng}, got {text!r}")
        return v

    parse.__name__ = f"number in {rng}"
    return parse


def bounded_int(low: int, high: int) -> Callable[[str], int]:
    """An argparse ``type``: an integer in ``[low, high]`` (``2.5`` is rejected, not
    truncated)."""

    def parse(text: str) -> int:
        try:
            v = int(text.strip())
        except ValueError:
            raise OptionError(f"must be an integer in [{low}, {high}], got {text!r}") from None
        if not low <= v <= high:
            raise OptionError(f"must be an integer in [{low}, {high}], got {text!r}")
        return v

    parse.__name__ = f"integer in [{low}, {high}]"
    return parse


def output_file(*suffixes: str) -> Callable[[str], str]:
    """An argparse ``type``: a path ending in one of ``suffixes`` that can be written: its
    directory exists and a file can be created in it, and an existing file is writable
    (checked before the run, not after it: :func:`ismpc_edu.sim.safe_files.check_writable`)."""

    def parse(text: str) -> str:
        from ismpc_edu.sim.safe_files import check_writable

        if not text.endswith(suffixes):
            raise OptionError(f"must end in {' or '.join(suffixes)}, got {text!r}")
        folder = os.path.dirname(os.path.abspath(text))
        if not os.path.isdir(folder):
            raise OptionError(f"directory {folder!r} does not exist (file {text!r})")
        if os.path.isdir(text):
            raise OptionError(f"{text!r} is a directory")
        try:
            check_writable(text, "file")
        except ParameterError as exc:
            raise OptionError(str(exc)) from None
        return text

    parse.__name__ = "file name"
    return parse


def assignment(text: str) -> str:
    """An argparse ``type`` for ``--set``: ``NAME=VALUE`` with a non-empty NAME."""
    if "=" not in text or not text.split("=", 1)[0].strip():
        raise OptionError(f"expects NAME=VALUE (e.g. T_c=0.5), got {text!r}")
    return text


# --------------------------------------------------------------------------- --set
SCENARIO_FIELDS = tuple(f.name for f in dataclasses.fields(ScenarioOptions))
#: which scenario each knob of ScenarioOptions acts on (a knob not listed: any scenario)
SCENARIO_FIELD_USE = {"push_acceleration": ("push",), "push_start": ("push",),
                      "max_slope_deg": ("ramps",), "push_point": ("push",),
                      "push_phase": ("push",), "ramp_length": ("ramps",),
                      "min_slope_deg": ("ramps",)}
_ROBUST_FIELDS = tuple(f.name for f in dataclasses.fields(RobustParams))


@dataclass
class ResolvedSets:
    """``--set`` items resolved against the command's base parameters."""

    gait: GaitParams
    robust: RobustParams
    scenario: ScenarioOptions | None = None
    midrange_source: str | None = None
    #: canonical field name -> the item as the user wrote it (``"T_c=0.5"``)
    given: dict[str, str] = field(default_factory=dict)

    def robust_items(self) -> list[str]:
        """The items that set a field of :class:`RobustParams` (or ``w_m``)."""
        return [v for k, v in self.given.items() if k in _ROBUST_FIELDS or k == "w_m"]


def resolve_sets(items: list[str] | None, gait: GaitParams, robust: RobustParams, *,
                 scenario_knobs: bool = False) -> ResolvedSets:
    """Apply ``--set`` items; ``scenario_knobs`` allows the fields of
    :class:`ScenarioOptions` and ``w_m`` (subcommands that run a scenario).

    Raises
    ------
    ParameterError
        Naming the item as the user spelled it and the range or relation that failed.
    """
    pairs = parse_assignments(items or [])
    params: dict[str, str] = {}
    knobs: dict[str, float] = {}
    midrange = None
    given: dict[str, str] = {}
    for key, value in pairs.items():
        if key in SCENARIO_FIELDS or key == "w_m":
            if not scenario_knobs:
                raise ParameterError(f"--set {key} applies only to subcommands that run a "
                                     "scenario (simulate)")
            if key == "w_m":
                if value.strip() not in MIDRANGE_SOURCES:
                    raise ParameterError(
                        f"--set w_m=... chooses where the mid-range w_m of Eq. (15) comes "
                        f"from: one of {', '.join(MIDRANGE_SOURCES)}, got {value!r}")
                midrange = value.strip()
            elif all(isinstance(a, str) for a in ScenarioOptions.RANGES[key]):
                knobs[key] = value.strip()  # a choice, validated by ScenarioOptions
            else:
                lo, hi = ScenarioOptions.RANGES[key]
                try:
                    v = float(value)
                except ValueError:
                    raise ParameterError(f"{key} must be a number in [{lo:g}, {hi:g}], "
                                         f"got {value!r}") from None
                knobs[key] = v
            given[key] = f"{key}={value}"
        else:
            params[key] = value
    g, r = apply_overrides(gait, robust, params)
    for key, value in params.items():
        given[canonical_name(key) or key] = f"{key}={value}"
    scenario = ScenarioOptions(**knobs) if knobs else None
    return ResolvedSets(g, r, scenario, midrange, given)


def warn(message: str) -> None:
    """A warning line on stderr (the run goes on)."""
    print(f"ismpc-edu: warning: {message}", file=sys.stderr)


def warn_unused(res: ResolvedSets, controller: str, scenario: str) -> None:
    """Say which ``--set`` items the chosen controller or scenario does not use."""
    if controller == "nominal" and res.robust_items():
        warn(f"--set {', '.join(res.robust_items())} has no effect with --controller "
             "nominal (nominal IS-MPC has no ZMP restriction and uses the stability "
             "constraint (7), not (15)); use --controller robust")
    for name, uses in SCENARIO_FIELD_USE.items():
        if name in res.given and scenario not in uses:
            warn(f"--set {res.given[name]} has no effect with --scenario {scenario} "
                 f"(it acts on --scenario {' / '.join(uses)})")


# --------------------------------------------------------------------------- help
def _scenario_defaults() -> dict[str, str]:
    """The robust fields each scenario sets (delta_max, restriction, proposition), as
    ``"push 0.08, ramps 0.28, ..."``."""
    from ismpc_edu.core.params import preset
    from ismpc_edu.sim.scenarios import SCENARIOS, make_scenario

    robust = {name: make_scenario(name, preset("paper")).robust for name in SCENARIOS}
    out = {}
    for f in dataclasses.fields(RobustParams):
        values = {name: getattr(rp, f.name) for name, rp in robust.items()}
        if len(set(values.values())) > 1:
            out[f.name] = "per --scenario: " + ", ".join(f"{k} {v}" for k, v in values.items())
    return out


def parameters_epilog(scenario_knobs: bool = False,
                      defaults: dict[str, str] | None = None) -> str:
    """The table of ``--set`` names for ``--help``: name, the paper's symbol, default,
    unit, meaning. ``scenario_knobs``: also the scenario's knobs and ``w_m``;
    ``defaults``: default texts that replace the dataclass defaults (the subcommand sets
    those fields itself)."""
    per_scenario = _scenario_defaults() if scenario_knobs else {}
    per_scenario.update(defaults or {})
    lines = ["--set NAME=VALUE names [the paper's symbols], default (of --preset paper), "
             "unit, meaning:"]
    for cls in (GaitParams, RobustParams):
        for f in dataclasses.fields(cls):
            unit, text = PARAMETER_HELP.get(f.name, ("", "(no help text yet)"))
            alias = aliases_of(f.name)
            sym = f" [{', '.join(alias)}]" if alias else ""
            default = "none" if f.default is None else f"{f.default}"
            if f.name in per_scenario:
                default = f"({per_scenario[f.name]})"
            lines.append(f"  {f.name}{sym} = {default}{' ' + unit if unit else ''}: {text}")
    if scenario_knobs:
        for f in dataclasses.fields(ScenarioOptions):
            allowed = ScenarioOptions.RANGES[f.name]
            where = ("one of " + ", ".join(allowed) if all(isinstance(a, str) for a in allowed)
                     else f"in [{allowed[0]:g}, {allowed[1]:g}]")
            uses = "/".join(SCENARIO_FIELD_USE.get(f.name, ("any",)))
            lines.append(f"  {f.name} = {f.default}, {where} (acts on --scenario {uses})")
        lines.append(f"  w_m = (per --scenario): where the mid-range w_m of Eq. (15) comes "
                     f"from, one of {', '.join(MIDRANGE_SOURCES)}")
        lines.append("Robust-only names (delta_max, r, ...) have no effect with --controller "
                     "nominal: a warning says so.")
    lines.append("The paper's symbols are also matched ignoring case.")
    return "\n".join(lines)


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the epilog's line breaks and shows every option's default (when it has
    one)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if "%(default)" in text or default is None or default is False \
                or default is argparse.SUPPRESS or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


_RST = re.compile(r"``([^`]*)``|:\w+:`~?([^`]*)`")


def plain(text: str | None) -> str | None:
    """``text`` without reStructuredText markup (double backticks, roles)."""
    if text is None:
        return None
    return _RST.sub(lambda m: m.group(1) if m.group(1) is not None else m.group(2), text)


def subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The subcommands of ``parser`` by name."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def finish_parser(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Apply the help conventions to ``parser`` and every subcommand (also those other
    modules added): defaults shown, RST markup removed."""
    for p in (parser, *subparsers(parser).values()):
        p.formatter_class = HelpFormatter
        p.description = plain(p.description)
        p.epilog = plain(p.epilog)
        for action in p._actions:
            action.help = plain(action.help) if action.help is not argparse.SUPPRESS \
                else action.help
    return parser

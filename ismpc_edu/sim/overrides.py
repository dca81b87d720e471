"""Named parameter overrides: ``--set NAME=VALUE`` for the CLI, sweeps and notebooks.

Names are the fields of :class:`~ismpc_edu.core.params.GaitParams` and
:class:`~ismpc_edu.core.params.RobustParams`, or the paper's symbols (:data:`ALIASES`:
``T_c``, ``T_p``, ``z_c``, ``d``, ``g``, ``Delta_max``); :func:`apply_overrides` checks
every value through the dataclasses and names the key as it was typed.
"""

from __future__ import annotations

import dataclasses
import math
import re
from typing import Any

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.params import GaitParams, RobustParams

#: The paper's symbols (and the spellings of the notebooks) accepted for the fields, e.g.
#: ``--set T_c=0.5``. Keys are matched exactly, then ignoring case.
ALIASES: dict[str, str] = {
    "z_c": "com_height", "zbar_c": "com_height",
    "g": "gravity",
    "d": "zmp_box",
    "T_c": "control_horizon",
    "T_p": "preview_horizon",
    "Delta_max": "delta_max", "Delta^max": "delta_max", "delta^max": "delta_max",
    "Δmax": "delta_max", "Δ^max": "delta_max", "Δ_max": "delta_max",
}

#: Symbols of the paper that are derived, not set: what to set instead.
DERIVED: dict[str, str] = {
    "eta": "eta = sqrt(g / z_c) is derived: set z_c (com_height) or g (gravity)",
    "C": "C = T_c / delta is derived: set T_c (control_horizon) or delta",
    "P": "P = T_p / delta is derived: set T_p (preview_horizon) or delta",
    "beta": "beta is derived from r, delta, eta and T_c (Eq. 21): set r",
    "mu_max": "mu_max is derived from T_p and the plan (proof of Prop. 1): set T_p",
}

#: Unit and one-line meaning of every field of :class:`GaitParams` and
#: :class:`RobustParams` (shown by ``ismpc-edu simulate --help``).
PARAMETER_HELP: dict[str, tuple[str, str]] = {
    "com_height": ("m", "CoM height of the LIP, Eq. (1)"),
    "gravity": ("m/s^2", "gravity acceleration"),
    "zmp_box": ("m", "side of the square ZMP constraint, Eq. (5)"),
    "single_support": ("s", "single support duration"),
    "double_support": ("s", "double support duration"),
    "initial_double_support": ("s", "first double support (CoM starts between the feet)"),
    "final_double_support": ("s", "last double support"),
    "delta": ("s", "sampling interval of the prediction grid"),
    "control_horizon": ("s", "T_c = C delta, integer multiple of delta"),
    "preview_horizon": ("s", "T_p = P delta, >= T_c, integer multiple of delta"),
    "control_dt": ("s", "controller period (100 Hz in the paper), divides delta"),
    "step_length": ("m", "forward displacement per step of the generated plan"),
    "step_width": ("m", "lateral distance between the feet centres"),
    "n_steps": ("", "number of steps of the generated plan (integer)"),
    "sole_length": ("m", "real sole length (>= d)"),
    "sole_width": ("m", "real sole width (>= d)"),
    "divergence_threshold": ("m", "internal stability: max |x_u - x_z| allowed"),
    "delta_max": ("m/s^2", "disturbance range amplitude, Eq. (11)"),
    "restriction": ("", "none | linear (Eq. 19) | saturated | exponential"),
    "r": ("m/s", "restriction slope; none: the bound of Prop. 1/2"),
    "saturation": ("m", "saturated/exponential restriction level; none: d/2"),
    "time_constant": ("s", "time constant of the exponential restriction"),
    "proposition": ("", "1 (Eq. 22) or 2 (Eq. 23): which bound sets r when r is none"),
    "robust_stability": ("", "true: robust stability constraint (15); false: (7)"),
    "bound_form": ("", "paper (Eqs. 22-23 as printed) | exact"),
}


def canonical_name(name: str) -> str | None:
    """The field called ``name`` (a field name or one of :data:`ALIASES`), or None."""
    fields = {f.name for f in dataclasses.fields(GaitParams)} | {
        f.name for f in dataclasses.fields(RobustParams)}
    if name in fields:
        return name
    if name in ALIASES:
        return ALIASES[name]
    folded = {k.lower(): v for k, v in ALIASES.items()}
    if name.lower() in folded and name.lower() not in fields:
        return folded[name.lower()]
    return None


def aliases_of(name: str) -> list[str]:
    """The aliases of field ``name``."""
    return [a for a, n in ALIASES.items() if n == name]


def _spelled(key: str, name: str) -> str:
    """How an error names a field the user gave as ``key``: ``"T_c (control_horizon)"``."""
    return name if key == name else f"{key} ({name})"


def _coerce(key: str, name: str, field_type: Any, value: str) -> Any:
    """Parse the text of ``--set key=value`` for field ``name`` (a ParameterError names
    ``key``, as the user spelled it, and what is expected)."""
    text = str(value).strip()
    label = _spelled(key, name)
    kind = str(field_type)
    if kind in ("int", str(int)):
        try:
            number = float(text)
        except ValueError:
            raise ParameterError(f"{label} must be an integer, got {value!r}") from None
        if not math.isfinite(number) or number != int(number):
            raise ParameterError(f"{label} must be an integer, got {value!r}")
        return int(number)
    if kind in ("bool", str(bool)):
        if text.lower() in ("1", "true", "yes", "on"):
            return True
        if text.lower() in ("0", "false", "no", "off"):
            return False
        raise ParameterError(
            f"{label} must be a boolean (true/false, yes/no, on/off, 1/0), got {value!r}")
    if "None" in kind and text.lower() == "none":
        return None
    if "str" in kind:
        return text
    try:
        return float(text)
    except ValueError:
        extra = " or none" if "None" in kind else ""
        raise ParameterError(f"{label} must be a number{extra}, got {value!r}") from None


def parse_assignments(items: list[str]) -> dict[str, str]:
    """Split ``["name=value", ...]`` (as given to ``--set``) into a dict, in order."""
    pairs: dict[str, str] = {}
    for item in items:
        if "=" not in item or not item.split("=", 1)[0].strip():
            raise ParameterError(f"--set expects NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        pairs[k.strip()] = v
    return pairs


def apply_overrides(
    gait: GaitParams, robust: RobustParams, overrides: dict[str, str] | list[str]
) -> tuple[GaitParams, RobustParams]:
    """Apply ``name=value`` overrides (as given to ``--set``) to gait or robust params.

    Names are field names or the paper's symbols of :data:`ALIASES` (``T_c``, ``z_c``,
    ``d``, ``Delta_max``, ...). A rejected value raises an error that names the key as the
    user spelled it; a failed relation between fields (e.g. ``delta`` against
    ``control_dt``) names both fields.

    Raises
    ------
    ParameterError
        For an unknown name or a value out of range.
    """
    if isinstance(overrides, list):
        overrides = parse_assignments(overrides)
    g_fields = {f.name: f.type for f in dataclasses.fields(GaitParams)}
    r_fields = {f.name: f.type for f in dataclasses.fields(RobustParams)}
    g_changes: dict[str, Any] = {}
    r_changes: dict[str, Any] = {}
    given: dict[str, str] = {}
    for key, value in overrides.items():
        name = canonical_name(key)
        if name is None:
            if key in DERIVED:
                raise ParameterError(f"{key}: {DERIVED[key]}")
            raise ParameterError(
                f"unknown parameter {key!r}; known: {sorted(g_fields) + sorted(r_fields)}, "
                f"or the paper's symbols {sorted(ALIASES)}")
        if name in given:
            raise ParameterError(f"{given[name]} and {key} both set {name}")
        given[name] = key
        if name in g_fields:
            g_changes[name] = _coerce(key, name, g_fields[name], value)
        else:
            r_changes[name] = _coerce(key, name, r_fields[name], value)
    try:
        return gait.replace(**g_changes), robust.replace(**r_changes)
    except ParameterError as exc:
        raise ParameterError(_name_what_was_set(str(exc), given, overrides)) from None


def _name_what_was_set(message: str, given: dict[str, str], overrides: dict[str, str]) -> str:
    """Make an error name the overrides it concerns (those whose field it names; all of
    them if it names none) as the user spelled them: unchanged if it already does, else
    prefixed with ``key=value`` and what an alias stands for."""

    def names(word: str) -> bool:
        return re.search(rf"(?<![\w^]){re.escape(word)}(?![\w^])", message) is not None

    concerned = [n for n in given if names(n)] or list(given)
    if all(names(given[n]) for n in concerned):
        return message
    items = ", ".join(f"{given[n]}={overrides[given[n]]}" for n in concerned)
    aliases = [f"{given[n]} is {n}" for n in concerned if given[n] != n]
    note = f" ({'; '.join(aliases)})" if aliases else ""
    return f"{items}{note}: {message}"

"""Errors raised by :mod:`ismpc_edu` (one place, as in qpsolvers)."""

from __future__ import annotations

import importlib
import importlib.util
import types


class ParameterError(ValueError):
    """A parameter is outside its allowed range; the message names the parameter, the
    range and the value given."""


def check_range(
    name: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> float:
    """Return ``value`` as a float if it lies in the interval, else raise
    :class:`ParameterError`.

    Parameters
    ----------
    name : str
        The parameter as the user spells it (e.g. ``"delta_max"``).
    low, high : float or None
        Interval ends (None: unbounded); ``low_open``/``high_open`` exclude them.
    unit : str
        Unit appended to the message.
    """
    if isinstance(value, (bool, str, bytes)):
        # a string is refused even when float() would read it: the caller's type is wrong
        raise ParameterError(f"{name} must be a number, got {value!r} "
                             f"({type(value).__name__})")
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be a number, got {value!r}") from exc
    bad = v != v  # NaN
    if low is not None:
        bad |= v <= low if low_open else v < low
    if high is not None:
        bad |= v >= high if high_open else v > high
    if bad:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        lb = "(" if (low_open or low is None) else "["
        rb = ")" if (high_open or high is None) else "]"
        u = f" {unit}" if unit else ""
        raise ParameterError(f"{name} must be in {lb}{lo}, {hi}{rb}{u}, got {value!r}")
    return v


class MissingExtraError(ImportError):
    """A part of the package needs an optional dependency group ("extra") that is not
    installed. The message names the extra and the pip command that installs it."""

    def __init__(self, module: str, extra: str, what: str) -> None:
        self.module, self.extra, self.what = module, extra, what
        super().__init__(
            f"{what} needs the '{extra}' extra ({module} is not installed): "
            f"pip install \"ismpc_edu[{extra}]\" (or \"ismpc_edu[all]\")")


def require_installed(modules: tuple[str, ...], extra: str, what: str) -> None:
    """Raise :class:`MissingExtraError` unless every module in ``modules`` is installed
    (looked up, not imported: a package's ``__init__`` stays cheap to import)."""
    for module in modules:
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):  # hidden (None in sys.modules) or broken
            found = False
        if not found:
            raise MissingExtraError(module, extra, what)


def require(module: str, extra: str, what: str) -> types.ModuleType:
    """Import ``module`` (e.g. ``"dartpy"``) or raise :class:`MissingExtraError` naming the
    ``extra`` that installs it (e.g. ``"dart"``) and ``what`` part of the package needs it."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is not None and exc.name.split(".")[0] != module.split(".")[0]:
            raise  # the module is there but one of its own dependencies is missing
        raise MissingExtraError(module, extra, what) from exc

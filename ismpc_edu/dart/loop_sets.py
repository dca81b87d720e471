"""``--set`` names of the DART closed loop's gains (``simulate --plant dart``).

Every loop gain of :class:`~ismpc_edu.dart.simulate_dart.DartOptions` has a ``--set``
name: the state IS-MPC is fed (``feedback``), the gain of the ``"blend"`` feedback
(``blend_gain``), the observer's disturbance rate (``observer_rate``) and the stabilizer's
gains (:data:`~ismpc_edu.dart.stabilizer.STABILIZER_GAIN_HELP`).

* :func:`split_loop_sets` takes them out of the ``--set`` items (the rest goes to
  :func:`~ismpc_edu.cli_args.resolve_sets`);
* :func:`apply_loop_sets` returns the options with them, raising
  :class:`~ismpc_edu.core.exceptions.ParameterError` that names the parameter, its range and
  the value given;
* :func:`loop_sets_epilog` is their table for ``--help``.
"""

from __future__ import annotations

import dataclasses

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.dart.stabilizer import STABILIZER_GAIN_HELP, StabilizerGains

__all__ = ["LOOP_SETS", "split_loop_sets", "apply_loop_sets", "loop_sets_epilog"]

FEEDBACK_CHOICES = ("estimate", "blend", "observer", "measured", "model")

#: name -> (unit, range (lo, hi) or choices, meaning)
LOOP_SETS: dict[str, tuple[str, tuple, str]] = {
    "feedback": ("", FEEDBACK_CHOICES,
                 "state IS-MPC is fed: estimate (observer CoM/velocity, its own commanded "
                 "ZMP, the stabilizer closes the loop), blend (model pulled towards the "
                 "measurements by blend_gain), observer (the whole observer state), "
                 "measured, model"),
    "blend_gain": ("1", (0.0, 1.0), "gain per tick of feedback=blend on (x_c, xdot_c, x_z)"),
    "observer_rate": ("m/s^2/sqrt(s)", (1e-3, 1e4),
                      "observer's disturbance random-walk rate (larger: faster w_hat)"),
    **STABILIZER_GAIN_HELP,
}


def split_loop_sets(items: list[str] | None) -> tuple[list[str], dict[str, str]]:
    """The ``--set`` items that are not loop gains, and the loop gains (name -> text)."""
    rest, loop = [], {}
    for item in items or []:
        name, _, value = item.partition("=")
        if name.strip() in LOOP_SETS:
            loop[name.strip()] = value.strip()
        else:
            rest.append(item)
    return rest, loop


def _number(name: str, text: str, lo: float, hi: float, unit: str) -> float:
    rng = f"[{lo:g}, {hi:g}]" + (f" {unit}" if unit and unit != "1" else "")
    try:
        v = float(text)
    except ValueError:
        raise ParameterError(f"--set {name} must be a number in {rng}, got {text!r}") from None
    if not (lo <= v <= hi):
        raise ParameterError(f"--set {name} must be in {rng}, got {text!r}")
    return v


def apply_loop_sets(options, values: dict[str, str]):
    """``options`` (a ``DartOptions``) with the loop gains ``values`` (name -> text)."""
    from ismpc_edu.sim.state_observer import StateObserverParams

    changes: dict = {}
    gains: dict[str, float] = {}
    for name, text in values.items():
        unit, allowed, _ = LOOP_SETS[name]
        if name == "feedback":
            if text not in allowed:
                raise ParameterError(f"--set feedback must be one of {', '.join(allowed)}, "
                                     f"got {text!r}")
            changes["feedback"] = text
            continue
        v = _number(name, text, allowed[0], allowed[1], unit)
        if name == "blend_gain":
            changes["blend_gains"] = (v, v, v)
        elif name == "observer_rate":
            base = options.observer or StateObserverParams()
            changes["observer"] = dataclasses.replace(base, disturbance_rate=v)
        else:
            gains[name] = v
    if gains:
        changes["stabilizer"] = dataclasses.replace(options.stabilizer or StabilizerGains(),
                                                    **gains)
    return dataclasses.replace(options, **changes) if changes else options


def loop_sets_epilog() -> str:
    """The loop-gain ``--set`` names for ``--help``: name = default, range, unit, meaning."""
    from ismpc_edu.dart.options import DartOptions
    from ismpc_edu.sim.state_observer import StateObserverParams

    opt = DartOptions()
    defaults = {"feedback": opt.feedback, "blend_gain": opt.blend_gains[0],
                "observer_rate": StateObserverParams().disturbance_rate,
                **{k: getattr(opt.stabilizer, k) for k in STABILIZER_GAIN_HELP}}
    lines = ["With --plant dart, the loop's gains (DartOptions):"]
    for name, (unit, allowed, text) in LOOP_SETS.items():
        if all(isinstance(a, str) for a in allowed):
            where = "one of " + ", ".join(allowed)
        else:
            where = f"in [{allowed[0]:g}, {allowed[1]:g}]"
        u = "" if unit in ("", "1") else f" {unit}"
        lines.append(f"  {name} = {defaults[name]}, {where}{u}: {text}")
    return "\n".join(lines)

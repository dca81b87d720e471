"""Property-based fuzz test of the command line (issue 13), in process via ``cli.main``.

The subcommands and their options are read from ``build_parser()``, so subcommands added
later are fuzzed too. Values: random ``--set`` names (fields, the paper's symbols, random
text), numbers, NaN, inf, negatives, huge values, strings, empty strings. Asserted for
every example: no traceback (``main`` returns, no exception escapes), exit code 0 or 2,
and an error message names something the user gave (an option, a ``--set`` name, a
value or the subcommand).

Cost: valid ``simulate`` runs are real simulations (LIP or DART) kept short by drawing
``--duration`` mostly from 0.01-0.1 s. Subcommands whose valid runs are long (``bench``
and any subcommand not in :data:`RUNS_FOR_REAL`) always get one invalid value, so they
are fuzzed up to their validation (which must come before any work).
``ISMPC_EDU_FUZZ_EXAMPLES`` changes the number of examples (default 300),
``ISMPC_EDU_FUZZ_RANDOM=1`` draws new ones instead of replaying the same (derandomized).
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import dataclasses
import io
import os
import shutil
import tempfile

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ismpc_edu.cli.args import SCENARIO_FIELDS, subparsers
from ismpc_edu.cli.main import build_parser, main
from ismpc_edu.core.params import GaitParams, RobustParams
from ismpc_edu.sim.overrides import ALIASES, DERIVED

EXAMPLES = int(os.environ.get("ISMPC_EDU_FUZZ_EXAMPLES", "300"))
#: CI replays the same examples (derandomized); ISMPC_EDU_FUZZ_RANDOM=1 explores new ones
RANDOM = os.environ.get("ISMPC_EDU_FUZZ_RANDOM") == "1"
#: subcommands whose valid examples are run (quick enough with short durations)
RUNS_FOR_REAL = {"bounds", "simulate"}
SHORT_DURATIONS = ["0.01", "0.02", "0.05", "0.1"]
FIELDS = [f for cls in (GaitParams, RobustParams) for f in dataclasses.fields(cls)]
DEFAULTS = {f.name: f.default for f in FIELDS}
NAMES = sorted(DEFAULTS) + sorted(ALIASES) + sorted(DERIVED) + list(SCENARIO_FIELDS) + ["w_m"]
OUT = tempfile.mkdtemp(prefix="ismpc_fuzz_")  # --save/--html files land here
atexit.register(shutil.rmtree, OUT, ignore_errors=True)

PARSER = build_parser()
SUBCOMMANDS = subparsers(PARSER)

junk = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10**20, 10**20).map(str),
    st.sampled_from(["", " ", "nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e-320",
                     "-0", "0", "-1", "2.5", "abc", "true", "maybe", "none", "0x10", "1_0",
                     "=", "==", "--", "-", "é", "Δ"]),
    st.text(max_size=6),
)


@st.composite
def set_value(draw, name: str) -> str:
    """A --set value: near the default (often valid), a choice word, or junk."""
    default = DEFAULTS.get(ALIASES.get(name, name))
    kind = draw(st.integers(0, 3))
    if kind == 0 and isinstance(default, (int, float)) and not isinstance(default, bool):
        factor = draw(st.sampled_from([0.5, 0.8, 1.0, 1.25, 2.0]))
        value = default * factor
        return str(int(value) if isinstance(default, int) else value)
    if kind == 1:
        return draw(st.sampled_from(["none", "linear", "saturated", "exponential", "exact",
                                     "paper", "true", "false", "observer", "oracle", "zero",
                                     "0.02", "1", "2"]))
    return draw(junk)


@st.composite
def set_item(draw) -> str:
    name = draw(st.one_of(st.sampled_from(NAMES), st.text(max_size=6)))
    return f"{name}={draw(set_value(name))}"


def _value_for(draw, sub: str, action: argparse.Action) -> list[str]:
    flag = action.option_strings[-1]
    if action.nargs == 0:
        return [flag]
    if flag == "--set":
        return [x for _ in range(draw(st.integers(1, 3))) for x in (flag, draw(set_item()))]
    mostly_valid = draw(st.integers(0, 4)) > 0  # 4 in 5 values of choices/durations valid
    if action.choices is not None:
        return [flag, draw(st.sampled_from(sorted(action.choices)) if mostly_valid else junk)]
    if flag == "--duration":
        return [flag, draw(st.sampled_from(SHORT_DURATIONS)
                           if mostly_valid and sub in RUNS_FOR_REAL else junk)]
    if action.metavar == "FILE":
        ext = draw(st.sampled_from([".npz", ".csv", ".json", ".html", ".txt", ""]))
        folder = draw(st.sampled_from([OUT, os.path.join(OUT, "missing")]))
        return [flag, os.path.join(folder, "run" + ext)]
    return [flag, draw(st.one_of(st.integers(-3, 10).map(str), junk))]


@st.composite
def command_line(draw) -> tuple[list[str], bool, list[str]]:
    """(argv, must_fail, required): a random subcommand with a random subset of its
    options (and its positionals); ``required`` names its required arguments."""
    # half of the examples on the subcommands that really run, half on the others
    real = sorted(RUNS_FOR_REAL & set(SUBCOMMANDS))
    sub = draw(st.sampled_from(real if draw(st.booleans()) else sorted(SUBCOMMANDS)))
    parser = SUBCOMMANDS[sub]
    actions = [a for a in parser._actions
               if a.option_strings and not isinstance(a, argparse._HelpAction)]
    positionals = [a for a in parser._actions if not a.option_strings]
    required = [a.option_strings[-1] for a in actions if a.required] + [
        a.metavar or a.dest for a in positionals]
    chosen = draw(st.lists(st.sampled_from(actions), max_size=5, unique_by=id)) if actions \
        else []
    must_fail = sub not in RUNS_FOR_REAL
    argv = [sub]
    # positionals (input files of sweep/map, ...): missing paths, so that such a command
    # always fails, at its validation, before any work
    for _ in positionals:
        if draw(st.integers(0, 9)):
            argv.append(os.path.join(OUT, "missing", f"in{draw(st.integers(0, 9))}.toml"))
    for action in chosen:
        argv += _value_for(draw, sub, action)
    if sub == "simulate" and "--duration" not in argv:
        argv += ["--duration", draw(st.sampled_from(SHORT_DURATIONS))]
    if must_fail and not positionals:
        argv += [f"--zz-not-an-option-{draw(st.integers(0, 99))}"]
    if draw(st.integers(0, 20)) == 0:
        argv += draw(st.sampled_from([["--help"], ["stray"], ["--set"]]))
    return argv, must_fail, required


def names_something_given(message: str, argv: list[str], required: list[str]) -> bool:
    """Whether ``message`` names a parameter the user gave: an option, a ``--set`` name, a
    positional value or the stray word (as typed, or escaped as in a repr); or, for a
    missing required argument, that argument."""
    if "the following arguments are required:" in message:
        missing = message.split("required:", 1)[1].split(",")
        return all(m.strip() in required for m in missing)
    tokens = {a for a in argv[1:] if a.startswith("-") or a == "stray" or os.sep in a}
    tokens |= {b.split("=", 1)[0].strip() for a, b in zip(argv[:-1], argv[1:], strict=True)
               if a == "--set"}
    return any(t and (t in message or repr(t)[1:-1] in message) for t in tokens)


def check_one(argv: list[str], must_fail: bool, required: list[str]) -> int:
    """Run ``main(argv)`` with captured output and check the properties; the exit code."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)  # an exception here fails the test: it would be a traceback
    text = err.getvalue()
    assert code in (0, 2), (argv, code, text)
    assert "Traceback" not in text, (argv, text)
    if code == 2:
        error = [line for line in text.splitlines() if "error:" in line]
        assert error, (argv, text)
        assert names_something_given(error[-1], argv, required), (argv, error[-1])
    elif must_fail:
        assert "--help" in argv, (argv, text)
    return code


def test_cli_fuzz_never_a_traceback_and_errors_name_the_input():
    seen: list[tuple[str, int]] = []

    @settings(max_examples=EXAMPLES, deadline=None, derandomize=not RANDOM, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(command_line())
    def fuzz(case):
        argv, must_fail, required = case
        seen.append((argv[0], check_one(argv, must_fail, required)))

    fuzz()
    counts = {(s, c): seen.count((s, c)) for s, c in set(seen)}
    print(f"{len(seen)} examples, (subcommand, exit code): count {sorted(counts.items())}")
    assert len(seen) >= EXAMPLES
    assert {s for s, _ in seen} == set(SUBCOMMANDS)
    assert {c for s, c in seen if s == "simulate"} == {0, 2}  # real runs and errors

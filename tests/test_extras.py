"""The core installs alone; a part whose extra is missing says which extra to install."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

#: (modules hidden, command run, extra named in the error or None when it must still work)
CASES = [
    (("dartpy",), ["simulate", "--plant", "dart", "--scenario", "none", "--duration", "0.2"],
     "dart"),
    (("dartpy", "pandas", "dask", "distributed", "pyarrow", "cvxpy", "meshcat", "ipywidgets",
      "anywidget"), ["simulate", "--plant", "lip", "--scenario", "push", "--duration", "1"],
     None),
    (("cvxpy",), ["simulate", "--plant", "lip", "--scenario", "none", "--duration", "0.2",
                  "--solver", "cvxpy"], "reference"),
]


def _run_without(modules: tuple[str, ...], argv: list[str]) -> subprocess.CompletedProcess:
    code = ("import sys\n"
            f"for m in {list(modules)!r}: sys.modules[m] = None\n"
            "from ismpc_edu.cli.main import main\n"
            f"raise SystemExit(main({argv + ['--json']!r}))\n")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize("modules,argv,extra", CASES)
def test_missing_extra_is_one_line_naming_it(modules, argv, extra):
    proc = _run_without(modules, argv)
    if extra is None:
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert json.loads(proc.stdout)["plant"] == "lip"
        return
    assert proc.returncode == 2, proc.stderr[-2000:]
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert f"'{extra}' extra" in lines[0] and f'pip install "ismpc_edu[{extra}]"' in lines[0]


def test_core_imports_without_any_extra():
    hidden = ["dartpy", "pandas", "dask", "distributed", "pyarrow", "cvxpy", "clarabel",
              "meshcat", "ipywidgets", "anywidget", "jupyterlab", "umsgpack"]
    code = ("import sys\n"
            f"for m in {hidden!r}: sys.modules[m] = None\n"
            "import ismpc_edu, ismpc_edu.core.ismpc, ismpc_edu.sim.simulate\n"
            "import ismpc_edu.studies.paper_check\n"
            "print(len(ismpc_edu.__all__), ismpc_edu.__version__)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    n, version = proc.stdout.split()
    assert int(n) > 20 and version != "0+unknown"


def test_require_names_the_extra_and_lets_other_errors_through():
    from ismpc_edu.core.exceptions import MissingExtraError, require

    with pytest.raises(MissingExtraError, match=r"'sweep' extra .*ismpc_edu\[sweep\]"):
        require("surely_not_a_module_xyz", "sweep", "sweeps")
    assert require("math", "core", "x").sqrt(4.0) == 2.0

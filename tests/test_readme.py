"""README is for newcomers: short, its example runs, its tables list what is there."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_readme_is_short():
    assert len(README.splitlines()) <= 200


def test_readme_example_runs_and_prints_the_bounds(capsys):
    code = README.split("## The library")[1].split("```python\n")[1].split("```")[0]
    namespace: dict = {}
    import matplotlib

    matplotlib.use("Agg")
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - the README's own code
    out = capsys.readouterr().out
    assert "0.0710026" in out and "0.025" in out
    assert namespace["result"].summary()["steps_completed"] == 18


def test_core_size_is_what_readme_says():
    """The core reads in one sitting: under the README's bound, which is at most issue 19's
    2,500 lines."""
    limit = int(re.search(r"math in under ([\d,]+) lines", README).group(1).replace(",", ""))
    assert limit <= 2500
    core = (ROOT / "ismpc_edu" / "core").rglob("*.py")
    lines = sum(len(p.read_text().splitlines()) for p in core)
    assert lines < limit


def test_notebook_table_lists_every_notebook():
    listed = set(re.findall(r"^\| `(\d\d_\w+)` \|", README, re.M))
    present = {p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")}
    assert listed == present
    assert "ten JupyterLab notebooks" in README and len(present) == 10


def test_every_linked_file_exists():
    for path in re.findall(r"`((?:docs|notebooks|course|robots)/[\w./]+)`", README):
        assert (ROOT / path).exists(), path


def test_version_is_the_package_version(capsys):
    import ismpc_edu
    from ismpc_edu.cli.main import main

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"ismpc-edu {ismpc_edu.__version__}"
    assert "`.venv/bin/ismpc-edu --version`" in README

"""The notebooks' committed sweep tables are fresh, and notebooks never write them.

A committed table is fresh when it holds every run of the spec its notebook asks for
(same parameter hashes, the metrics computed): then executing the notebook reads it and
runs nothing. When the parameters change (a new field, a new default), the hashes change
and this test says which table to regenerate (with the ``ismpc-edu sweep`` command given
in its notebook, ``--new``). Whatever runs a notebook does, they go to the per-user cache
(:func:`ismpc_edu.sweep.cache.user_cache_path`), never into the repository.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ismpc_edu.sweep import SweepSpec, load_or_run
from ismpc_edu.sweep.store import ResultStore

ROOT = Path(__file__).resolve().parents[1]
NB05 = ROOT / "notebooks" / "05_propositions_put_to_the_test.py"


def notebook_05_spec() -> SweepSpec:
    """``map_spec`` exactly as notebook 05 builds it (its cell's code, executed)."""
    src = NB05.read_text(encoding="utf-8")
    m = re.search(r"^map_spec = SweepSpec\(.*?\)\n(?=\S)", src, flags=re.S | re.M)
    assert m, "notebook 05 no longer defines map_spec = SweepSpec(...)"
    scope: dict = {"SweepSpec": SweepSpec}
    exec(m.group(0), scope)
    return scope["map_spec"]


def committed() -> list[tuple[str, object]]:
    from ismpc_edu.sweep.dart_maps import committed_tables

    return [("notebooks/sweeps/05_robustness_map.parquet", notebook_05_spec)] + [
        (f"notebooks/data/{name}", make) for name, make in committed_tables()]


@pytest.mark.parametrize("path, make_spec", committed(), ids=[p for p, _ in committed()])
def test_committed_table_holds_every_run_of_its_notebook(path, make_spec):
    spec = make_spec()
    store = ResultStore(ROOT / path)
    wanted = {r.params_hash for r in spec.runs()}
    absent = wanted - set(store.hashes())
    lacking = (wanted - absent) - store.finished(spec.metrics)
    assert not absent and not lacking, (
        f"{path} is stale: of the {len(wanted)} runs its notebook asks for, {len(absent)} "
        f"are not in it (the parameters' hashes changed) and {len(lacking)} lack a metric "
        f"(a key added to the summary); regenerate it with "
        f"ismpc-edu sweep SPEC.toml --out {path} --new")


def test_load_or_run_never_writes_the_committed_table(tmp_path, monkeypatch):
    monkeypatch.delenv("ISMPC_EDU_TEST", raising=False)
    monkeypatch.setenv("ISMPC_EDU_CACHE", str(tmp_path / "cache"))
    committed_path = tmp_path / "repo" / "map.parquet"
    committed_path.parent.mkdir()
    spec = SweepSpec(scenario="push", controller="robust", duration=1.0,
                     axes={"push_acceleration": [0.2]})
    load_or_run(spec, committed_path, scheduler="serial", progress=False)
    assert not committed_path.exists()  # no committed table: none is created
    from ismpc_edu.sweep import run_sweep

    run_sweep(spec, out=committed_path, scheduler="serial", progress=False)
    before = committed_path.read_bytes()
    wider = SweepSpec(scenario="push", controller="robust", duration=1.0,
                      axes={"push_acceleration": [0.2, 0.4]})
    table = load_or_run(wider, committed_path, scheduler="serial", progress=False)
    assert committed_path.read_bytes() == before
    assert table.attrs["sweep"]["source"] == "cache+run" and len(table) == 2
    assert table.attrs["sweep"]["ran"] == 1  # the committed run was reused
    assert Path(table.attrs["sweep"]["path"]).parent == tmp_path / "cache"
    again = load_or_run(wider, committed_path, scheduler="serial", progress=False)
    assert again.attrs["sweep"]["source"] == "cache" and len(again) == 2
    assert sorted(p.name for p in committed_path.parent.iterdir()) == ["map.parquet"]


def test_an_unwritable_cache_runs_in_memory_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.delenv("ISMPC_EDU_TEST", raising=False)
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("ISMPC_EDU_CACHE", str(blocker / "cache"))
    spec = SweepSpec(scenario="push", controller="robust", duration=1.0)
    with pytest.warns(RuntimeWarning, match="sweep cache cannot be written"):
        table = load_or_run(spec, tmp_path / "none.parquet", scheduler="serial",
                            progress=False)
    assert table.attrs["sweep"]["source"] == "run" and len(table) == 1

"""The layers import one way: core <- sim <- {dart, studies, sweep} <- {viz, widgets, course,
bench, cli}, and no module imports itself back through others.

Every import is read from the source (AST), those inside functions included, so a cycle
cannot hide behind a function-level import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ismpc_edu"

#: Rank of each layer. A module may import its own layer and lower ranks only. The peers of
#: the issue's sketch are ordered here so that the order is total: dart before studies
#: (the certified preset is a DART study), sweep after both (it runs either).
LAYER_RANK = {
    "core": 0,
    "sim": 1,
    "dart": 2,
    "studies": 3,
    "sweep": 4,
    "viz": 5,
    "widgets": 6,
    "course": 7,
    "bench": 8,
    "cli": 9,
}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_modules(path: Path, known: set[str]) -> set[str]:
    """The package's modules that ``path`` imports, anywhere in its body."""
    tree = ast.parse(path.read_text(), filename=str(path))
    this = module_name(path)
    package = this.split(".") if path.name == "__init__.py" else this.split(".")[:-1]
    found: set[str] = set()
    for node in ast.walk(tree):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            names = [mod] + [f"{mod}.{a.name}" for a in node.names]
        for name in names:
            # the longest known module the name starts with
            parts = name.split(".")
            for k in range(len(parts), 0, -1):
                cand = ".".join(parts[:k])
                if cand in known:
                    found.add(cand)
                    break
    found.discard(this)
    return found


def import_graph() -> dict[str, set[str]]:
    files = sorted(PACKAGE.rglob("*.py"))
    known = {module_name(p) for p in files}
    return {module_name(p): imported_modules(p, known) for p in files}


def layer_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYER_RANK else None


def test_every_subpackage_has_a_layer():
    subpackages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert subpackages == set(LAYER_RANK)


def test_imports_run_one_way():
    wrong = []
    for mod, targets in import_graph().items():
        src = layer_of(mod)
        for t in targets:
            dst = layer_of(t)
            if src is None:  # the top-level __init__: re-exports the core only
                if dst not in (None, "core", "sim"):
                    wrong.append(f"{mod} -> {t}")
            elif dst is not None and LAYER_RANK[dst] > LAYER_RANK[src]:
                wrong.append(f"{mod} ({src}) -> {t} ({dst})")
    assert not wrong, "imports against the layer order:\n" + "\n".join(sorted(wrong))


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            # a package's __init__ importing its own modules is not a cycle of concepts
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    graph = import_graph()
    # edges from a module to its own package's __init__ are how Python imports it, not a
    # dependency of the module on its siblings
    pruned = {m: {t for t in ts if not m.startswith(t + ".")} for m, ts in graph.items()}
    assert _cycles(pruned) == []


def test_the_detector_sees_a_function_level_cycle(tmp_path):
    """The checks above can fail: a cycle through an import inside a function is found."""
    graph = {"a": {"b"}, "b": {"a"}, "c": {"a"}}
    assert _cycles(graph) == [["a", "b"]]
    src = tmp_path / "ismpc_edu" / "core" / "x.py"
    src.parent.mkdir(parents=True)
    src.write_text("def f():\n    from ismpc_edu.cli import main\n")
    global PACKAGE
    saved = PACKAGE
    try:
        PACKAGE = tmp_path / "ismpc_edu"
        assert imported_modules(src, {"ismpc_edu.cli", "ismpc_edu.core.x"}) == {"ismpc_edu.cli"}
    finally:
        PACKAGE = saved


@pytest.mark.parametrize("layer", ["core"])
def test_core_imports_only_numpy_scipy_daqp(layer):
    """The core installs alone: outside the standard library it needs numpy, scipy, daqp
    (matplotlib only lazily, for ``.plot()``); the cvxpy reference backend is in ``sim``."""
    import sys

    allowed = {"numpy", "scipy", "daqp", "ismpc_edu", "matplotlib"}
    lazy_only = {"matplotlib"}
    wrong = []
    for path in (PACKAGE / layer).rglob("*.py"):
        tree = ast.parse(path.read_text())
        top_level = {id(n) for n in tree.body}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                roots = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level:
                roots = [(node.module or "").split(".")[0]]
            else:
                continue
            for root in roots:
                if root in sys.stdlib_module_names or root == "__future__":
                    continue
                if root not in allowed:
                    wrong.append(f"{path.name}: {root}")
                elif root in lazy_only and id(node) in top_level:
                    wrong.append(f"{path.name}: {root} at module level")
    assert not wrong, wrong

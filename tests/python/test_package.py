"""The Python package as a whole: its import graph has no cycle (imports inside functions
included: a lazy import that closes a circle is still a circle), and the files it ships (the
example specs) are found through the package, not by walking up the source tree."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

import mvltl
from mvltl.data import example, examples_dir

PACKAGE = Path(mvltl.__file__).resolve().parent


def _modules() -> dict[str, Path]:
    out = {}
    for f in PACKAGE.rglob("*.py"):
        parts = f.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = f
    return out


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports anywhere in its file."""
    mods = _modules()
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for m, f in mods.items():
        package = m if f.name == "__init__.py" else m.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([node.module] if node.module else []))
                subs = [f"{base}.{a.name}" for a in node.names]
                # `from pkg import mod` imports the module; `from pkg import name` the package
                named = [s for s in subs if s in mods or s.rsplit(".", 1)[-1].startswith("_core")]
                targets = named if len(named) == len(subs) else [base] + named
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            graph[m] |= {t for t in targets if t in mods and t != m}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_import_graph_has_no_cycle():
    graph = import_graph()
    assert len(graph) > 40 and graph["mvltl.chain"]            # the walk sees the package
    assert cycles(graph) == []


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_examples_are_found_through_the_package():
    assert (examples_dir() / "car_phi1.yaml").is_file()
    assert example("floor_plan.yaml").is_file()
    with pytest.raises(FileNotFoundError, match="no example 'nope.yaml'"):
        example("nope.yaml")


def test_the_installed_package_ships_the_examples():
    """CMake installs examples/ into the package (the wheel's mvltl/examples), maps included."""
    shipped = [Path(f) / "examples" for f in mvltl.__path__ if Path(f).resolve() != PACKAGE]
    shipped = [d for d in shipped if d.is_dir()]
    if not shipped:
        pytest.skip("the package runs from the source tree only (no CMake install next to it)")
    names = {p.relative_to(examples_dir()).as_posix() for p in examples_dir().rglob("*") if p.is_file()}
    assert {p.relative_to(shipped[0]).as_posix() for p in shipped[0].rglob("*") if p.is_file()} >= names

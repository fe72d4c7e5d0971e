"""The package structure: imports point one way, with no cycle among the project's modules.

Layers, top to bottom: harness.cli -> harness.studies / harness.perf -> harness.study,
harness.analysis, harness.output -> methods -> problems. A module may import its own layer or
any layer below, never one above."""
from __future__ import annotations

import ast
from pathlib import Path

from harness.study.keys import imported_names


ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("methods", "problems", "harness")
#: rank of each layer; an import must not go to a higher rank
LAYERS = {"problems": 0, "methods": 1, "harness.output": 2, "harness.analysis": 2,
          "harness.study": 2, "harness.studies": 3, "harness.perf": 3, "harness.cli": 4,
          "harness.dev": 4,  # developer entry points (measurements), like the CLI
          "harness": 2}


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for f in (ROOT / pkg).rglob("*.py"):
            parts = f.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            out[name] = f
    return out


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """Project modules imported by one module (static, including imports inside functions)."""
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for t in imported_names(ast.parse(path.read_text()), pkg, lambda n: n in modules):
        while t and t not in modules:
            t = t.rpartition(".")[0]
        if t and t != name:
            found.add(t)
    return found


def _layer(name: str) -> int:
    best = max((k for k in LAYERS if name == k or name.startswith(k + ".")), key=len)
    return LAYERS[best]


GRAPH = {n: _imports(n, p, _modules()) for n, p in _modules().items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the directed graph, or None (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (c := visit(m)):
                return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (c := visit(n)):
            return c
    return None


def upward(graph: dict[str, set[str]]) -> list[str]:
    return sorted(f"{n} -> {m}" for n, ms in graph.items() for m in ms if _layer(m) > _layer(n))


def test_no_import_cycle():
    """Over the static import graph (package __init__ re-exports count)."""
    cycle = find_cycle(GRAPH)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_imports_point_down_the_layers():
    bad = upward(GRAPH)
    assert not bad, "imports going up the layers:\n" + "\n".join(bad)


def test_the_checks_see_a_planted_cycle_and_an_upward_import():
    planted = {k: set(v) for k, v in GRAPH.items()}
    planted["problems.base"].add("methods.base")  # methods.base imports problems.base
    assert find_cycle(planted) is not None
    assert "problems.base -> methods.base" in upward(planted)
    assert "methods.base" in GRAPH["methods.sph.solver"]

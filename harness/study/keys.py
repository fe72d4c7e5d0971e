"""Case keys: a hash of a case's canonical parameters and of the code that computes it.

The code version of a case covers only what computes its numbers:
- the method's numerical sources: the module defining the method class and, transitively,
  every module of the same top-level package, of ``methods`` or of ``problems`` that it
  imports (a package ``__init__`` counts only as its own text; its imports are not followed);
- the problem's sources, found the same way from the problem class's module;
- the shared numerical core: the error norms, one-case runner and field captures (:data:`CORE`);
- the numpy, numba and scipy versions and the package version.
Each source is hashed as its ``ast.dump`` with docstrings removed, so comments, docstrings,
formatting and file moves leave a key unchanged; a change to csph's code leaves sph's and
fdtd's keys as they are.
"""
from __future__ import annotations

import ast
import hashlib
import importlib.util
import inspect
import json
import sys
from functools import lru_cache

from ..output.provenance import versions

#: the modules every case's numbers depend on besides its method and problem
CORE = ("harness.analysis.norms", "harness.study.case", "harness.study.captures")
#: packages whose modules count as numerical sources when imported
NUMERICAL_PACKAGES = ("methods", "problems")


def canonical_json(obj) -> str:
    """Stable text of a parameter dict: sorted keys, floats by repr (round-trip exact)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def case_key(spec: dict, code_version: str) -> str:
    """Hash of the canonical parameters and the code version (first 20 hex digits of SHA-256)."""
    text = canonical_json({"spec": spec, "code": code_version})
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                node.body = body[1:] or [ast.Pass()]
    return tree


@lru_cache(maxsize=None)
def _parsed(module: str) -> tuple[str, tuple[str, ...]]:
    """(normalised AST text, imported module names) of one module."""
    spec = importlib.util.find_spec(module)
    if spec is None or spec.origin is None or not spec.origin.endswith(".py"):
        return "", ()
    with open(spec.origin, encoding="utf-8") as f:
        tree = ast.parse(f.read(), filename=spec.origin)
    is_pkg = spec.submodule_search_locations is not None
    package = module if is_pkg else module.rpartition(".")[0]
    imports = imported_names(tree, package, _is_module)
    return ast.dump(_strip_docstrings(tree), include_attributes=False), tuple(imports)


def imported_names(tree: ast.AST, package: str, is_module) -> list[str]:
    """The modules a parsed module imports (relative imports resolved against ``package``;
    ``from P import n`` gives ``P.n`` where that is a module, else ``P``)."""
    imports: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imports += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parent = ".".join(parts[: len(parts) - node.level + 1])
                base = f"{parent}.{base}" if base else parent
            for a in node.names:
                sub = f"{base}.{a.name}"
                imports.append(sub if is_module(sub) else base)
    return imports


def _is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def _is_package(name: str) -> bool:
    spec = importlib.util.find_spec(name)
    return spec is not None and spec.submodule_search_locations is not None


def source_closure(module: str, packages: tuple[str, ...] = NUMERICAL_PACKAGES) -> list[str]:
    """``module`` and the modules of ``packages`` (and of its own top-level package) it imports,
    transitively; package ``__init__`` modules are included but not followed."""
    roots = set(packages) | {module.split(".")[0]}
    seen, todo = set(), [module]
    while todo:
        m = todo.pop()
        if m in seen or m.split(".")[0] not in roots:
            continue
        seen.add(m)
        if _is_package(m) and m != module:
            continue
        todo += _parsed(m)[1]
    return sorted(seen)


def sources_hash(modules: list[str]) -> str:
    h = hashlib.sha256()
    for m in modules:
        h.update(m.encode() + b"\0" + _parsed(m)[0].encode() + b"\0")
    return h.hexdigest()[:12]


def _defining_module(cls: type) -> str:
    return inspect.getmodule(cls).__name__ if inspect.getmodule(cls) else cls.__module__


def code_version(method_cls: type, problem_cls: type) -> str:
    """The code version of one method on one problem (see the module docstring)."""
    v = versions()
    libs = ",".join(f"{k}={v.get(k)}" for k in ("numpy", "numba", "scipy"))
    m = sources_hash(source_closure(_defining_module(method_cls)))
    p = sources_hash(source_closure(_defining_module(problem_cls)))
    core = sources_hash(list(CORE))
    return f"{v.get('sph-acoustics-bench')}+m.{m}+p.{p}+c.{core}+{libs}"


def closure_report(method_cls: type, problem_cls: type) -> dict[str, list[str]]:
    """The module lists a key covers, for the docs and tests."""
    return {"method": source_closure(_defining_module(method_cls)),
            "problem": source_closure(_defining_module(problem_cls)), "core": list(CORE)}


__all__ = ["case_key", "canonical_json", "code_version", "source_closure", "closure_report",
           "CORE", "sys"]

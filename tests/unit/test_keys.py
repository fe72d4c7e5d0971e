"""Case keys cover only what computes a case, hashed without docstrings or comments."""
from __future__ import annotations

import importlib
import sys

import pytest

from harness.study import keys
from methods import FDTD, SPH
from methods.sph.csph import CSPH
from problems import GaussianPulse, PlaneWave


@pytest.fixture
def toy_package(tmp_path, monkeypatch):
    """A package ``toypkg`` (solver imports kernel) on sys.path; yields a writer."""
    pkg = tmp_path / "toypkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    monkeypatch.syspath_prepend(str(tmp_path))

    def write(solver: str, kernel: str) -> str:
        (pkg / "solver.py").write_text(solver)
        (pkg / "kernel.py").write_text(kernel)
        keys._parsed.cache_clear()
        importlib.invalidate_caches()
        return keys.sources_hash(keys.source_closure("toypkg.solver", packages=("toypkg",)))
    yield write
    keys._parsed.cache_clear()
    for m in [m for m in sys.modules if m.startswith("toypkg")]:
        del sys.modules[m]


SOLVER = '"""Doc."""\nfrom .kernel import f\n\n\ndef g(x):\n    """Doc of g."""\n    return f(x) + 1  # why\n'
KERNEL = "def f(x):\n    return 2 * x\n"


def test_docstrings_comments_and_formatting_do_not_change_the_hash(toy_package):
    h0 = toy_package(SOLVER, KERNEL)
    moved = SOLVER.replace('"""Doc of g."""', '"""Another text."""').replace("# why", "# other")
    assert toy_package(moved.replace("f(x) + 1", "f(x)   +   1"), KERNEL) == h0
    assert toy_package(SOLVER.replace('"""Doc."""\n', ""), KERNEL) == h0


def test_code_changes_in_the_closure_change_the_hash(toy_package):
    h0 = toy_package(SOLVER, KERNEL)
    assert toy_package(SOLVER.replace("+ 1", "+ 2"), KERNEL) != h0
    assert toy_package(SOLVER, KERNEL.replace("2 * x", "3 * x")) != h0  # imported module


def test_each_method_covers_only_its_own_sources():
    sph = keys.closure_report(SPH, GaussianPulse)
    csph = keys.closure_report(CSPH, GaussianPulse)
    fdtd = keys.closure_report(FDTD, GaussianPulse)
    assert "methods.sph.csph_ops" in csph["method"] and "methods.sph.correction" in csph["method"]
    assert not any("csph" in m or "correction" in m for m in sph["method"])
    assert not any(m.startswith("methods.sph") for m in fdtd["method"])
    assert "methods.sph.solver" in sph["method"] and "methods.fdtd.ops" in fdtd["method"]
    # registries are not sources: adding a method or a problem changes no key
    for r in (sph, csph, fdtd):
        assert "methods" not in r["method"] and "problems" not in r["method"]
    assert "problems.gaussian" in sph["problem"] and "problems.plane_wave" not in sph["problem"]
    versions = {keys.code_version(c, p) for c in (SPH, CSPH, FDTD) for p in (GaussianPulse, PlaneWave)}
    assert len(versions) == 6

"""The CI speed guard (harness.perf.guard): passes on the real code, catches a slow kernel.

Times are compared only after dividing by a reference of the same kind timed in the same run,
so the assertion is about a ratio of ratios, with a 2x margin (see the module docstring)."""
from pathlib import Path

import numpy as np

from harness.perf import hotpaths as hp
from harness.perf import guard as perfguard
from harness.study.threads import numba_threads
from methods.sph import ops as sph_ops

BASELINE = Path(__file__).parent / "perf_baseline.json"


def _m(per_unit: dict, ref: dict) -> dict:
    return {"seconds_per_unit": per_unit, "reference_seconds_per_unit": ref}


def test_slowdowns_are_normalised_by_each_reference():
    """Each hot path is divided by its own reference: a machine that is 2x slower at gathers
    but not at streaming passes, a hot path that alone got 2.5x slower fails, NaN fails."""
    base = _m({"a": 1e-9, "b": 2e-9}, {"a": 1.0, "b": 1.0})
    other_cpu = _m({"a": 2e-9, "b": 2e-9}, {"a": 2.0, "b": 1.0})
    assert perfguard.slowdowns(other_cpu, base) == {"a": 1.0, "b": 1.0}
    assert perfguard.regressions(other_cpu, base) == {}
    regressed = _m({"a": 2.5e-9, "b": 2e-9, "new": 1.0}, {"a": 1.0, "b": 1.0, "new": 1.0})
    assert perfguard.regressions(regressed, base) == {"a": 2.5}
    nan = _m({"a": float("nan")}, {"a": 1.0})
    assert "a" in perfguard.regressions(nan, base)


def test_guard_passes_on_fewer_cores():
    """Measured on 1 thread against the 2-thread baseline, as on a machine with half the
    cores: every hot path and its reference slow down alike, so nothing is flagged (a single
    numpy calibration, which does not use the second core, would flag the parallel kernels)."""
    with numba_threads(1):
        measured = perfguard.measure(perfguard.guard_workloads()[:3], rounds=3)
    baseline = perfguard.load_baseline(BASELINE)
    assert perfguard.regressions(measured, baseline) == {}, perfguard.slowdowns(measured, baseline)


def test_guard_passes_on_the_real_code():
    measured = perfguard.measure(perfguard.guard_workloads(), rounds=5)
    baseline = perfguard.load_baseline(BASELINE)
    assert set(measured["seconds_per_unit"]) == set(baseline["seconds_per_unit"])
    assert perfguard.regressions(measured, baseline) == {}, perfguard.slowdowns(measured, baseline)


def test_guard_catches_the_sph_rhs_without_numba():
    """The same right-hand side run as plain Python (``py_func``): flagged as a regression."""
    pt = hp.particles(24)
    n = pt.x.size
    rho = np.random.default_rng(1).uniform(-1e-6, 1e-6, n)
    mass = np.ones(n)
    vol, pterm, ax, ay, d = (np.empty(n) for _ in range(5))
    fpair = np.empty(pt.offsets[-1])
    every = np.arange(n)

    def slow_rhs():
        sph_ops.particle_terms.py_func(rho, mass, 1.0, 340.0**2, vol, pterm)
        sph_ops.acceleration.py_func(pt.x, pt.y, pterm, mass, pt.offsets, pt.nbrs, 0, pt.h,
                                     every, fpair, ax, ay)
        sph_ops.continuity_rate.py_func(pt.x, pt.y, rho, rho, rho, vol, pt.offsets, pt.nbrs,
                                        fpair, 1.0, True, every, d)
    slow = hp.Workload("sph_rhs", slow_rhs, float(pt.offsets[-1]), "pair-visits")
    measured = perfguard.measure([(slow, hp.reference_gather(pt))], rounds=1)
    assert "sph_rhs" in perfguard.regressions(measured, perfguard.load_baseline(BASELINE))

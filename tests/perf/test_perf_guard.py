"""The CI speed guard (harness.perf.guard): passes on the real code, catches a slow kernel.

Times are compared only after dividing by a calibration workload timed in the same run, so the
assertion is about a ratio of ratios, with a 2x margin (see the module docstring)."""
from pathlib import Path

import numpy as np

from harness.perf import hotpaths as hp
from harness.perf import guard as perfguard
from methods.sph import ops as sph_ops

BASELINE = Path(__file__).parent / "perf_baseline.json"


def test_slowdowns_are_normalised_by_the_calibration():
    base = {"calibration_s": 1.0, "seconds_per_unit": {"a": 1e-9, "b": 2e-9}}
    slow_machine = {"calibration_s": 2.0, "seconds_per_unit": {"a": 2e-9, "b": 4e-9}}
    assert perfguard.slowdowns(slow_machine, base) == {"a": 1.0, "b": 1.0}
    assert perfguard.regressions(slow_machine, base) == {}
    regressed = {"calibration_s": 1.0, "seconds_per_unit": {"a": 2.5e-9, "b": 2e-9, "new": 1.0}}
    assert perfguard.regressions(regressed, base) == {"a": 2.5}
    nan = {"calibration_s": 1.0, "seconds_per_unit": {"a": float("nan")}}
    assert "a" in perfguard.regressions(nan, base)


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
    every = np.arange(n)

    def slow_rhs():
        sph_ops.particle_terms.py_func(rho, mass, 1.0, 340.0**2, vol, pterm)
        sph_ops.acceleration.py_func(pt.x, pt.y, pterm, mass, pt.offsets, pt.nbrs, 0, pt.h,
                                     every, ax, ay)
        sph_ops.continuity_rate.py_func(pt.x, pt.y, rho, rho, rho, vol, pt.offsets, pt.nbrs, 0,
                                        pt.h, 1.0, True, every, d)
    slow = hp.Workload("sph_rhs", slow_rhs, float(pt.offsets[-1]), "pair-visits")
    measured = perfguard.measure([slow], rounds=1)
    assert "sph_rhs" in perfguard.regressions(measured, perfguard.load_baseline(BASELINE))

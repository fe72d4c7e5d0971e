"""pytest-benchmark suite of the hot paths (JIT excluded: each workload is warmed when built).

Run with ``pytest --benchmark-enable tests/test_bench.py``; rates go into ``extra_info``.
In the default (disabled) run each body executes once, so the suite doubles as a smoke test.
Nothing here asserts a time: the CI guard is ``tests/test_perf_guard.py``.
"""
import numpy as np
import pytest

from harness.perf import hotpaths as hp
from methods import get_method, resolve_discretisation
from problems import PlaneWave


@pytest.fixture(scope="module")
def particles_250k():
    return hp.particles(500)


def _bench(benchmark, w: hp.Workload, rounds: int = 5):
    out = benchmark.pedantic(w.run, rounds=rounds, iterations=1, warmup_rounds=1)
    benchmark.extra_info.update(work=w.work, unit=w.unit)
    if benchmark.stats:
        benchmark.extra_info[f"{w.unit}_per_s"] = w.work / benchmark.stats.stats.median
    return out


def test_fdtd_step(benchmark):
    _bench(benchmark, hp.fdtd_grid(2000, 10))


def test_sph_rhs(benchmark, particles_250k):
    _bench(benchmark, hp.sph_rhs(particles_250k))


def test_neighbour_build(benchmark, particles_250k):
    off, _ = _bench(benchmark, hp.neighbour_build(particles_250k), rounds=3)
    assert off[-1] == particles_250k.offsets[-1]


def test_gaussian_exact(benchmark):
    _bench(benchmark, hp.gaussian_exact())


def test_small_run(benchmark):
    res = _bench(benchmark, hp.small_run(), rounds=3)
    assert not res.records[0]["diverged"]


@pytest.mark.parametrize("method", ["sph", "csph", "fdtd"])
def test_step_250k(benchmark, method):
    w, m = hp.method_steps(method, 250_000, steps=2)
    _bench(benchmark, w)
    assert abs(m.info["n_points"] / 250_000 - 1) < 0.01  # "about n_points": 499^2 here


def test_plane_wave_published_case_stepping(benchmark):
    """dx 0.05, h 0.10, C 0.35, 45 ms (the published study: 14 s on a 2015 laptop CPU)."""
    pw = PlaneWave()
    disc = resolve_discretisation(pw, dx=0.05, h=0.10, cfl=0.35)
    get_method("sph")(pw, disc).advance_to(10 * disc.dt)  # JIT warm

    def setup():
        return (get_method("sph")(pw, disc),), {}

    m = benchmark.pedantic(lambda m: (m.advance_to(0.045), m)[1], setup=setup, rounds=1,
                           iterations=1)
    benchmark.extra_info.update(steps=m.step, particles=m.info["n_points"],
                                step_seconds=m.timings.wall["step"])
    assert m.step == 874 and np.isfinite(m.rho).all()

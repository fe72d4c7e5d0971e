"""Benchmarks of the SPH hot paths (pytest-benchmark; run with ``pytest --benchmark-enable
tests/test_bench_sph.py``). Rates go into ``extra_info``; nothing here asserts a time."""
import numba
import numpy as np
import pytest

from methods import get_method, resolve_discretisation
from methods import sph_ops
from methods.layouts import regular_lattice
from methods.neighbours import build_csr, cell_order
from problems import Domain, PlaneWave


@pytest.fixture(scope="module")
def particles_250k():
    dx, h = 1.0, 1.44
    x, y = regular_lattice(Domain(0, 499, 0, 499), dx)
    o = cell_order(x, y, 2 * h)
    x, y = x[o].copy(), y[o].copy()
    off, nb = build_csr(x, y, 2 * h + 0.05 * dx)
    rng = np.random.default_rng(0)
    rho = rng.uniform(-1e-6, 1e-6, x.size)
    return dict(x=x, y=y, off=off, nb=nb, h=h, rho=rho, u=rho.copy(), v=rho[::-1].copy(),
                mass=np.ones(x.size))


@pytest.mark.parametrize("threads", [1, 2])
def test_rhs_pair_visits(benchmark, particles_250k, threads):
    """One step's right-hand side: continuity + momentum sums over the CSR list."""
    p = particles_250k
    n = p["x"].size
    vol, pterm, ax, ay, d = (np.empty(n) for _ in range(5))
    old = numba.get_num_threads()
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))

    def rhs():
        sph_ops.particle_terms(p["rho"], p["mass"], 1.0, 340.0**2, vol, pterm)
        sph_ops.acceleration(p["x"], p["y"], pterm, p["mass"], p["off"], p["nb"], 0, p["h"], ax, ay)
        sph_ops.continuity_rate(p["x"], p["y"], p["u"], p["v"], p["rho"], vol, p["off"], p["nb"],
                                0, p["h"], 1.0, True, d)
    try:
        benchmark.pedantic(rhs, rounds=5, iterations=1, warmup_rounds=1)
    finally:
        numba.set_num_threads(old)
    visits = int(p["off"][-1])
    benchmark.extra_info.update(particles=n, pair_visits=visits, threads=threads)
    if benchmark.stats:
        benchmark.extra_info["pair_visits_per_s"] = visits / benchmark.stats.stats.median
    assert np.isfinite(ax).all() and np.isfinite(d).all()


@pytest.mark.parametrize("method", ["sph", "csph"])
def test_step_cost_per_method(benchmark, method):
    """One full leap-frog step at 250k particles (h/dx 1.44): csph's cost relative to sph."""
    from problems import GaussianPulse

    g = GaussianPulse(half_width=30.0)
    disc = resolve_discretisation(g, dx=0.12)
    m = get_method(method)(g, disc)
    m._step()  # JIT warm
    benchmark.pedantic(m._step, rounds=5, iterations=1, warmup_rounds=1)
    benchmark.extra_info.update(particles=m.info["n_points"], pairs=m.info["pairs"])
    assert m.info["n_points"] >= 250_000


def test_neighbour_build(benchmark, particles_250k):
    p = particles_250k
    off, nb = benchmark.pedantic(build_csr, args=(p["x"], p["y"], 2 * p["h"] + 0.05),
                                 rounds=3, iterations=1, warmup_rounds=1)
    assert off[-1] == p["off"][-1]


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
    assert m.step == 874

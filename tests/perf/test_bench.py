"""pytest-benchmark suite of the hot paths (JIT excluded: each workload is warmed when built).

Run with ``pytest --benchmark-enable tests/perf/test_bench.py``; rates go into ``extra_info``.
In the default (disabled) run each body executes once. Nothing here asserts a time (the CI
guard is ``tests/perf/test_perf_guard.py``); every test asserts what its workload computed,
against an independent numpy evaluation (:mod:`tests.perf.reference`) or a committed result,
so a benchmark of a wrong kernel fails whether timed or not.
"""
import inspect
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import quad
from scipy.special import j0, j1
from scipy.spatial import cKDTree

from harness.analysis.norms import error_norms
from harness.perf import hotpaths as hp
from methods import get_method, resolve_discretisation
from problems import GaussianPulse, PlaneWave

from . import reference as ref

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def particles_250k():
    return hp.particles(500)


def _bench(benchmark, w: hp.Workload, rounds: int = 5):
    out = benchmark.pedantic(w.run, rounds=rounds, iterations=1, warmup_rounds=1)
    benchmark.extra_info.update(work=w.work, unit=w.unit)
    if benchmark.stats:
        benchmark.extra_info[f"{w.unit}_per_s"] = w.work / benchmark.stats.stats.median
    return out


def _state(w: hp.Workload) -> dict:
    """The arrays a workload's callable works on (its closure), to check what it computed."""
    return inspect.getclosurevars(w.run).nonlocals


def _counted(w: hp.Workload) -> tuple[hp.Workload, list]:
    """The workload with a call counter (pytest-benchmark runs it 1 or 1 + rounds times)."""
    calls = []

    def run():
        out = w.run()
        calls.append(1)
        return out
    return hp.Workload(w.name, run, w.work, w.unit), calls


def test_fdtd_step(benchmark):
    """Yee steps [E17]-[E18] on 2000^2 cells with rigid walls: every benchmark round keeps the
    discrete energy ``|p|^2/cp + u^{n-1/2}.u^{n+1/2}/cu`` to round-off (a 1 % error in either
    coefficient, or a wrong stencil, breaks it by ~1e-3), and one more call equals the same
    steps done in numpy (to round-off: the same operations in the same order) on blocks at a
    corner (walls) and in the middle of the grid."""
    w = hp.fdtd_grid(2000, 10)
    s = _state(w)
    p, u, v, cu, cp, steps = s["p"], s["u"], s["v"], s["cu"], s["cp"], s["steps"]
    e0 = ref.yee_energy(p, u, v, cu, cp)
    _bench(benchmark, w)
    assert ref.yee_energy(p, u, v, cu, cp) == pytest.approx(e0, rel=1e-11)
    blocks = [(slice(0, 48), slice(0, 48)), (slice(976, 1024), slice(1000, 1048)),
              (slice(1952, 2000), slice(1952, 2000))]
    want = [ref.yee_block(p, u, v, cu, cp, steps, *b) for b in blocks]
    w.run()
    scale = np.max(np.abs(p))
    for (rows, cols), exp in zip(blocks, want):
        got = (p[rows, cols], u[rows.start:rows.stop + 1, cols],
               v[rows, cols.start:cols.stop + 1])
        for g, e in zip(got, exp):
            np.testing.assert_allclose(g, e, rtol=0, atol=1e-12 * scale)
    assert np.all(u[[0, -1], :] == 0) and np.all(v[:, [0, -1]] == 0)  # walls never written


def test_sph_rhs(benchmark, particles_250k):
    """The SPH right-hand side [E6], [E8] on 250k particles equals a brute-force numpy
    evaluation (cKDTree neighbours, the cubic spline from [E5]) at interior, edge and corner
    particles, to round-off: a 1 % error in the kernel, the pressure term or the density
    factor fails by 1e-2 against a tolerance of 1e-10."""
    pt = particles_250k
    w = hp.sph_rhs(pt)
    s = _state(w)
    _bench(benchmark, w)
    idx = ref.sample(pt.x, pt.y, pt.h)
    n = pt.x.size
    drho, ax, ay = ref.sph_rates(pt.x, pt.y, s["rho"], s["u"], s["v"], np.ones(n), pt.h, 1.0,
                                 340.0**2, idx)
    for got, exp in ((s["d"], drho), (s["ax"], ax), (s["ay"], ay)):
        np.testing.assert_allclose(got[idx], exp, rtol=0, atol=1e-10 * np.max(np.abs(exp)))
    assert np.max(np.abs(ax)) > 0 and np.max(np.abs(drho)) > 0


def test_sph_rhs_roofline(benchmark, particles_250k):
    """The roofline does the right-hand side's arithmetic: at the particle whose neighbourhood
    is its stencil, its three rates are bitwise those of the real kernels (the same operations
    on the same numbers, only read without gathers); and the perturbed layout's rates equal
    the numpy evaluation there too."""
    pt = particles_250k
    w, r = hp.sph_rhs(pt), hp.sph_rhs_roofline(pt)
    _bench(benchmark, r)
    out, i = _state(r)["out"], int(np.argmax(np.diff(pt.offsets)))
    got = w.run.rates
    assert (out[0, i], out[1, i], out[2, i]) == (got["ax"][i], got["ay"][i], got["drho"][i])
    assert np.max(np.abs(got["ax"])) > 0
    pt10 = hp.particles(60, delta=0.1)
    w10 = hp.sph_rhs(pt10)
    s = _state(w10)
    idx = ref.sample(pt10.x, pt10.y, pt10.h)
    exp = ref.sph_rates(pt10.x, pt10.y, s["rho"], s["u"], s["v"], np.ones(pt10.x.size), pt10.h,
                        1.0, 340.0**2, idx)
    for got, e in zip((s["d"], s["ax"], s["ay"]), exp):
        np.testing.assert_allclose(got[idx], e, rtol=0, atol=1e-10 * np.max(np.abs(e)))


def test_neighbour_build(benchmark, particles_250k):
    """The CSR list [E11] holds exactly the pairs closer than the radius that a cKDTree finds
    (no pair missing, none extra, each in both directions, no self pair)."""
    pt = particles_250k
    off, nb = _bench(benchmark, hp.neighbour_build(pt), rounds=3)
    n = pt.x.size
    i = np.repeat(np.arange(n), np.diff(off))
    j = nb.astype(np.int64)
    assert np.all(i != j)
    xy = np.column_stack([pt.x, pt.y])
    pairs = cKDTree(xy).query_pairs(pt.radius, output_type="ndarray")
    pairs = pairs[np.linalg.norm(xy[pairs[:, 0]] - xy[pairs[:, 1]], axis=1) < pt.radius]  # build_csr keeps |x_i - x_j| < radius strictly
    want = np.sort(np.concatenate([pairs[:, 0] * n + pairs[:, 1], pairs[:, 1] * n + pairs[:, 0]]))
    np.testing.assert_array_equal(np.sort(i * n + j), want)
    assert off[-1] == pt.offsets[-1] == want.size


def _quad_exact(g: GaussianPulse, r: float, t: float) -> tuple[float, float]:
    """[E22] p'(r, t) and u_r(r, t) by adaptive quadrature."""
    a, c0 = g.alpha, g.c0
    xi_max = math.sqrt(4 * a * 40)
    w = lambda s: math.exp(-s * s / (4 * a)) * s  # noqa: E731
    kw = dict(limit=1000, epsabs=1e-13, epsrel=1e-12)
    p = quad(lambda s: w(s) * math.cos(c0 * s * t) * j0(s * r), 0, xi_max, **kw)[0]
    ur = quad(lambda s: w(s) * math.sin(c0 * s * t) * j1(s * r), 0, xi_max, **kw)[0]
    return g.A / (2 * a) * p, g.A / (2 * a * g.rho0 * c0) * ur


def test_gaussian_exact(benchmark):
    """The exact solution at 1e6 scattered points equals direct quadrature of [E22] within
    1e-9 A ([E22]) at the points of largest |p'| and |u| and at random ones; u, v are u_r
    along x/r, y/r and rho' = p'/c0^2."""
    w = hp.gaussian_exact()
    s = _state(w)
    g, x, y = s["g"], s["x"], s["y"]
    e = _bench(benchmark, w)
    assert e.p.shape == x.shape == (1_000_000,)
    picks = np.unique(np.r_[np.argsort(-np.abs(e.p))[:3], np.argsort(-np.hypot(e.u, e.v))[:3],
                            np.random.default_rng(0).choice(x.size, 4, replace=False)])
    vel = g.A / (g.rho0 * g.c0)
    for k in picks:
        r = math.hypot(x[k], y[k])
        p, ur = _quad_exact(g, r, 0.02)
        assert abs(e.p[k] - p) <= 1e-9 * g.A, (k, r)
        assert abs(e.u[k] - ur * x[k] / r) <= 1e-9 * vel and abs(e.v[k] - ur * y[k] / r) <= 1e-9 * vel
    assert np.max(np.abs(e.p)) > 0.05 * g.A  # the picks include the pulse (peak ~0.09 A at 20 ms)
    np.testing.assert_allclose(e.rho, e.p / g.c0**2, rtol=1e-15, atol=0)


def _sph_reference_run(g: GaussianPulse, dx: float, h: float, dt: float, steps: int) -> dict:
    """Standard SPH [E6], [E8], [E10] on the Gaussian pulse, free edges, all in numpy; the
    errors [E24] at ``steps * dt`` with synchronised velocities."""
    half = round(g.half_width / dx)
    xs = np.arange(-half, half + 1) * dx
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    x, y = X.ravel(), Y.ravel()
    rho0, c0 = g.rho0, g.c0
    mass = np.full(x.size, rho0 * dx * dx)
    e0 = g.exact(x, y, 0.0)  # the problem's initial fields [E21] (its own tests check them)
    rho, u, v = e0.rho, e0.u, e0.v
    pairs = ref.Pairs(ref.tree_of(x, y), x, y, h, np.arange(x.size))
    _, ax, ay = ref.sph_rates(x, y, rho, u, v, mass, h, rho0, c0**2, pairs=pairs)
    u, v = u + 0.5 * dt * ax, v + 0.5 * dt * ay
    for _ in range(steps):
        d, _, _ = ref.sph_rates(x, y, rho, u, v, mass, h, rho0, c0**2, pairs=pairs)
        rho, x, y = rho + dt * d, x + dt * u, y + dt * v
        _, ax, ay = ref.sph_rates(x, y, rho, u, v, mass, h, rho0, c0**2, pairs=pairs.move(x, y, h))
        u, v = u + dt * ax, v + dt * ay
    t = steps * dt
    e = g.exact(x, y, t)
    dp, dr = c0**2 * rho - e.p, rho - e.rho
    du, dv = u - 0.5 * dt * ax - e.u, v - 0.5 * dt * ay - e.v
    return {"eps_pre": np.sqrt(np.mean(dp**2)) / g.A,
            "eps_vel": np.sqrt(np.mean(du**2) + np.mean(dv**2)) / c0,
            "eps_rho": np.sqrt(np.mean(dr**2)) / rho0,
            "eps_pre_max": np.max(np.abs(dp)) / g.A,
            "eps_vel_max": np.max(np.hypot(du, dv)) / c0,
            "eps_rho_max": np.max(np.abs(dr)) / rho0, "n_points": x.size, "steps": steps}


def test_small_run(benchmark):
    """A whole small case (set-up, 50 sph steps at dx 0.4, errors): its record's six error
    norms equal those of the same run done in numpy, to round-off (rel 1e-8; a 1 % error
    in a rate, the half step or the norms moves them by >1e-4)."""
    res = _bench(benchmark, hp.small_run(), rounds=3)
    rec = res.records[0]
    g = GaussianPulse()
    disc = resolve_discretisation(g, dx=0.4, cfl=0.1)
    want = _sph_reference_run(g, disc.dx, disc.h, disc.dt, 50)
    assert not rec["diverged"] and rec["t"] == pytest.approx(50 * disc.dt, rel=1e-15)
    assert (rec["n_points"], rec["steps"]) == (want["n_points"], want["steps"]) == (81**2, 50)
    for k in ("eps_pre", "eps_vel", "eps_rho", "eps_pre_max", "eps_vel_max", "eps_rho_max"):
        assert rec[k] == pytest.approx(want[k], rel=1e-8), k


def _check_particle_step(m, rates) -> None:
    """One more step [E10] of a particle method against numpy at sampled particles: the
    continuity increment at them and at their neighbours, the drift of every particle, and
    the velocity kick at them from the new density and positions."""
    dt, h = m.disc.dt, m.disc.h
    x0, y0, rho0_, u0, v0 = (a.copy() for a in (m.x, m.y, m.rho, m.u, m.v))
    idx = ref.sample(x0, y0, h)
    near = ref.Pairs(ref.tree_of(x0, y0), x0, y0, h, idx).neighbours()
    d, _, _ = rates(x0, y0, rho0_, u0, v0, near)
    m.advance_to((m.step + 1) * dt)
    inc = m.rho[near] - rho0_[near]
    np.testing.assert_allclose(inc, dt * d, rtol=0, atol=1e-9 * np.max(np.abs(dt * d)))
    np.testing.assert_array_equal(m.x, x0 + dt * u0)
    np.testing.assert_array_equal(m.y, y0 + dt * v0)
    _, ax, ay = rates(m.x, m.y, m.rho, m.u, m.v, idx)
    for got, old, a in ((m.u, u0, ax), (m.v, v0, ay)):
        np.testing.assert_allclose(got[idx] - old[idx], dt * a, rtol=0,
                                   atol=1e-9 * np.max(np.abs(dt * a)))


@pytest.mark.parametrize("method", ["sph", "csph", "fdtd"])
def test_step_250k(benchmark, method):
    """Steps of each solver at 250k points (dx 0.12, h/dx 1.44, C 0.1, Gaussian pulse): the
    work the rate divides by is exact (499^2 points x 2 steps a call, the step counter agrees),
    and a step is the scheme's: Yee against numpy on the whole grid, sph and csph (consistent
    form) against numpy at sampled interior, edge and corner particles."""
    w, m = hp.method_steps(method, 250_000, steps=2)
    w, calls = _counted(w)
    _bench(benchmark, w)
    n = 499**2
    assert m.info["n_points"] == n and w.work == 2.0 * n
    assert m.step == 1 + 2 * len(calls)
    g, d = m.problem, m.disc
    rho0, c0 = g.medium.rho0, g.medium.c0
    if method == "fdtd":
        want = [a.copy() for a in (m.p, m.u, m.v)]
        ref.yee_step(*want, d.dt / (rho0 * d.dx), rho0 * c0**2 * d.dt / d.dx)
        m.advance_to((m.step + 1) * d.dt)
        scale = np.max(np.abs(want[0]))
        for got, exp in zip((m.p, m.u, m.v), want):
            np.testing.assert_allclose(got, exp, rtol=0, atol=1e-12 * scale)
        return
    mass = np.full(n, rho0 * d.dx**2)
    if method == "sph":
        def rates(x, y, rho, u, v, idx):
            return ref.sph_rates(x, y, rho, u, v, mass, d.h, rho0, c0**2, idx)
    else:
        interior = ref.full_support(m.x, m.y, d.h)

        def rates(x, y, rho, u, v, idx):
            return ref.csph_rates(x, y, rho, u, v, mass, d.h, rho0, c0, idx, interior)
    _check_particle_step(m, rates)


def test_plane_wave_published_case_stepping(benchmark):
    """dx 0.05, h 0.10, C 0.35, 45 ms (the published study: 14 s on a 2015 laptop CPU): the
    benchmarked run is the committed one, the h/dx = 2 case of results/sweep-ratio (same
    settings): 874 steps, 15621 particles, and eps_pre, eps_vel, eps_rho equal to 1e-7
    relative (a 1 % error in the sound speed shifts the phase and eps_pre by > 10 %)."""
    pw = PlaneWave()
    disc = resolve_discretisation(pw, dx=0.05, h=0.10, cfl=0.35)
    get_method("sph")(pw, disc).advance_to(10 * disc.dt)  # JIT warm

    def setup():
        return (get_method("sph")(pw, disc),), {}

    m = benchmark.pedantic(lambda m: (m.advance_to(0.045), m)[1], setup=setup, rounds=1,
                           iterations=1)
    benchmark.extra_info.update(steps=m.step, particles=m.info["n_points"],
                                step_seconds=m.timings.wall["step"])
    sweep = pd.read_csv(ROOT / "results" / "sweep-ratio" / "sweep_ratio.csv")
    row = sweep[np.isclose(sweep.h_ratio, 2.0, rtol=0, atol=1e-9)].iloc[0]
    assert (row["dx"], row["h"], row["dt"]) == (disc.dx, disc.h, disc.dt)
    assert m.step == 874 and m.info["n_points"] == 15621
    assert m.info["mean_neighbours"] == pytest.approx(row["mean_neighbours"], rel=1e-12)
    eps = error_norms(pw, m.fields())
    for k in ("eps_pre", "eps_vel", "eps_rho"):
        assert eps[k] == pytest.approx(row[k], rel=1e-7), k

"""Exact solution of the Gaussian pulse [E21]-[E22]."""
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import j0, j1

from problems import GaussianPulse


@pytest.fixture(scope="module")
def pulse():
    return GaussianPulse()


def test_t0_is_the_initial_gaussian(pulse):
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-16, 16, (2, 5000))
    e = pulse.exact(x, y, 0.0)
    assert np.max(np.abs(e.p - pulse.A * np.exp(-pulse.alpha * (x**2 + y**2)))) <= 1e-12 * pulse.A
    assert np.max(np.abs(e.u)) <= 1e-12 and np.max(np.abs(e.v)) <= 1e-12
    np.testing.assert_allclose(e.rho, e.p / pulse.c0**2, rtol=0, atol=1e-20)


def _quad(pulse, r, t):
    a, c0 = pulse.alpha, pulse.c0
    xi_max = math.sqrt(4 * a * 40)
    g = lambda s: math.exp(-s * s / (4 * a)) * s
    kw = dict(limit=1000, epsabs=1e-12, epsrel=1e-12)  # 1000x tighter than the 1e-9 asserted
    p = quad(lambda s: g(s) * math.cos(c0 * s * t) * j0(s * r), 0, xi_max, **kw)[0]
    u = quad(lambda s: g(s) * math.sin(c0 * s * t) * j1(s * r), 0, xi_max, **kw)[0]
    return pulse.A / (2 * a) * p, pulse.A / (2 * a * pulse.rho0 * c0) * u


def test_matches_adaptive_quadrature(pulse):
    """Within 1e-9 A of scipy.integrate.quad at 200 random (r, t), t <= 45 ms.

    20 random times with 10 random points each: every new time builds a radial table, and
    one call per time is how the solvers use it."""
    rng = np.random.default_rng(7)
    worst_p = worst_u = 0.0
    for ti in rng.uniform(0, 0.045, 20):
        r = rng.uniform(0, 16 * math.sqrt(2), 10)
        theta = rng.uniform(0, 2 * np.pi, 10)
        e = pulse.exact(r * np.cos(theta), r * np.sin(theta), ti)
        for k, ri in enumerate(r):
            qp, qu = _quad(pulse, ri, ti)
            worst_p = max(worst_p, abs(e.p[k] - qp))
            worst_u = max(worst_u, abs(math.hypot(e.u[k], e.v[k]) - abs(qu)))
    assert worst_p <= 1e-9 * pulse.A
    # velocity in units of the acoustic velocity scale A / (rho0 c0)
    assert worst_u <= 1e-9 * pulse.A / (pulse.rho0 * pulse.c0)


def _d(f, z, h):
    """Fourth-order central difference: truncation ~ h^4 f^(5) / 30."""
    return (-f(z + 2 * h) + 8 * f(z + h) - 8 * f(z - h) + f(z - 2 * h)) / (12 * h)


def test_pde_residuals(pulse):
    """[E1]-[E3] by finite differences: residuals tiny against the size of their terms.

    With steps ht = 1e-6 s, hr = 1e-3 m the truncation is ~(c0 xi ht)^4/30 ~ 1e-12 relative
    (xi up to ~3/m carries the pulse), and the round-off of the ~1e-14 interpolated values over
    the step ~1e-8 relative, so residuals above 1e-7 of the terms would be a real error.
    """
    rng = np.random.default_rng(3)
    r = rng.uniform(0.5, 14.0, 400)
    t = 0.02
    y = np.zeros_like(r)
    rho0, c0 = pulse.rho0, pulse.c0
    dp_dt = _d(lambda tt: pulse.exact(r, y, tt).p, t, 1e-6)
    du_dt = _d(lambda tt: pulse.exact(r, y, tt).u, t, 1e-6)
    dp_dr = _d(lambda rr: pulse.exact(rr, y, t).p, r, 1e-3)
    div_u = _d(lambda rr: rr * pulse.exact(rr, y, t).u, r, 1e-3) / r
    # continuity with the state law: d p'/dt = c0^2 d rho'/dt = -rho0 c0^2 div u
    res_c = dp_dt + rho0 * c0**2 * div_u
    res_m = du_dt + dp_dr / rho0
    assert np.max(np.abs(res_c)) <= 1e-7 * np.max(np.abs(dp_dt))
    assert np.max(np.abs(res_m)) <= 1e-7 * np.max(np.abs(du_dt))


def test_radial_symmetry_and_direction(pulse):
    r = 340 * 0.01 + 0.25  # just outside the front radius c0 t: outgoing flow
    x = np.array([r, 0.0, -r, r / math.sqrt(2)])
    y = np.array([0.0, r, 0.0, r / math.sqrt(2)])
    e = pulse.exact(x, y, 0.01)
    np.testing.assert_allclose(e.p, e.p[0], rtol=1e-12)
    np.testing.assert_allclose(np.hypot(e.u, e.v), abs(e.u[0]), rtol=1e-12)
    assert e.u[0] > 0  # outgoing at the front
    assert abs(e.u[2] + e.u[0]) <= 1e-15 and abs(e.v[1] - e.u[0]) <= 1e-15


def _direct(pulse, r, t, chunk=400):
    """[E22] at radii r by composite 20-point Gauss-Legendre quadrature, independent of the
    table's rule: two panels per period of the fastest oscillation (of
    ``cos(c0 xi t) J0(xi r)``, xi-frequency r + c0 t), half the table's panel width, cut at
    ``xi = sqrt(160 alpha)`` (integrand below exp(-40)). Its error is far below round-off;
    the sums' round-off is ~1e-16 of the summed magnitudes, ~1e-15 A."""
    a, c0, A = pulse.alpha, pulse.c0, pulse.A
    xi_max = math.sqrt(4 * a * 40)
    panels = int(math.ceil(xi_max * (float(np.max(r)) + c0 * t) / math.pi)) + 8
    nodes, weights = np.polynomial.legendre.leggauss(20)
    edges = np.linspace(0.0, xi_max, panels + 1)
    half = 0.5 * np.diff(edges)
    xi = ((edges[:-1] + half)[:, None] + half[:, None] * nodes).ravel()
    w = (half[:, None] * weights).ravel() * np.exp(-xi**2 / (4 * a)) * xi
    wp = w * np.cos(c0 * xi * t) * A / (2 * a)
    wu = w * np.sin(c0 * xi * t) * A / (2 * a * pulse.rho0 * c0)
    p, u = np.empty(r.size), np.empty(r.size)
    for s in range(0, r.size, chunk):
        z = np.multiply.outer(r[s:s + chunk], xi)
        p[s:s + chunk] = j0(z) @ wp
        u[s:s + chunk] = j1(z) @ wu
    return p, u


def test_tabulated_solution_within_interpolation_bound(pulse):
    """1e6 random points over the domain at one new time (the table build and the vectorised
    quintic Hermite interpolation the solvers use; its speed is tests/perf's
    test_gaussian_exact): the class docstring's bound ``h^6 max|f^(6)| / 46080 < 1e-13 A`` for
    the interpolation holds against direct quadrature of [E22] at 2000 of the points, and
    the fields have the structure of the solution at all of them (radial velocity,
    rho' = p'/c0^2). Tolerance: the bound, 1e-13 A (and 1e-13 A/(rho0 c0) for the velocity),
    the direct sums' round-off being ~1e-15 A."""
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-16, 16, (2, 1_000_000))
    t = 0.03
    e = pulse.exact(x, y, t)
    assert np.isfinite(e.p).all() and np.isfinite(e.u).all()
    np.testing.assert_array_equal(e.rho, e.p / pulse.c0**2)
    r = np.hypot(x, y)
    ur = e.u * x / r + e.v * y / r
    # u = u_r x/r, v = u_r y/r: u y - v x is round-off of u_r (a few 1e-16)
    assert np.max(np.abs(e.u * y - e.v * x) / r) <= 1e-15 * np.max(np.abs(ur))
    pick = rng.choice(x.size, 2000, replace=False)
    p_d, u_d = _direct(pulse, r[pick], t)
    err_p = np.max(np.abs(e.p[pick] - p_d))
    err_u = np.max(np.abs(ur[pick] - u_d))
    print(f"max |tabulated - direct|: p' {err_p:.2e} A, u {err_u:.2e} A/(rho0 c0)"
          f" (scaled: {err_u * pulse.rho0 * pulse.c0 / pulse.A:.2e})")
    assert err_p <= 1e-13 * pulse.A
    assert err_u <= 1e-13 * pulse.A / (pulse.rho0 * pulse.c0)

"""Exact solution of the pulse beside a rigid wall by the image method [E30], its error
region [E31] (docs/wall-problem.md)."""
import math

import numpy as np
import pytest

from problems import PROBLEMS, GaussianPulse, WallPulse, get_problem

THETAS = (0.0, 15.0, 30.0, 45.0)


def wall_line(w: WallPulse, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points ``d n + s n_perp`` of the wall line."""
    nx, ny = w.normal
    return w.d * nx - s * ny, w.d * ny + s * nx


@pytest.mark.parametrize("theta", THETAS)
def test_normal_velocity_vanishes_on_the_wall(theta):
    """u.n = 0 on the wall line: the image's normal velocity cancels the source's. The two
    terms are the same tabulated u_r at |q| and |q - 2 d n| (equal up to rounding), so the sum
    is round-off of u_r (< 1e-16 A/(rho0 c0) relative to u_r ~ 1e-3); 1e-12 asserted."""
    w = WallPulse(theta=theta)
    nx, ny = w.normal
    qx, qy = wall_line(w, np.linspace(-14.0, 14.0, 4001))
    for t in (0.0, 0.005, 0.01, 0.015, 0.02):
        e = w.exact(qx, qy, t)
        assert np.max(np.abs(e.u * nx + e.v * ny)) <= 1e-12, t
    # and the velocity there is not trivially zero once the pulse has arrived
    e = w.exact(qx, qy, 0.01)
    assert np.max(np.hypot(e.u, e.v)) > 1e-4


def test_t0_is_the_initial_pulse():
    """At t = 0 the fluid holds the Gaussian [E21] at rest. The image's term is
    ``A 2^-(|x - 2 d n|/b)^2``, at most ``A 2^-(d/b)^2`` (1.5e-11 A at d = 3, b = 0.5: on the
    wall), and below 1e-12 A wherever ``|x - 2 d n| >= 3.3 m`` (2^-43.6 = 8e-14); the table's
    interpolation adds < 1e-13 A ([E22])."""
    w = WallPulse()
    g = GaussianPulse()
    rng = np.random.default_rng(5)
    x, y = rng.uniform(-10, 10, (2, 20000))
    fluid = w.geometry.fluid_mask(x, y)
    x, y = x[fluid], y[fluid]
    e = w.exact(x, y, 0.0)
    gauss = w.A * np.exp(-g.alpha * (x**2 + y**2))
    diff = np.abs(e.p - gauss)
    assert np.max(diff) <= w.A * (2.0 ** -((w.d / w.b) ** 2) + 1e-13)
    sx, sy = w.image_centre
    far = np.hypot(x - sx, y - sy) >= 3.3
    assert far.sum() > 10000 and np.max(diff[far]) <= 1e-12 * w.A
    assert np.max(np.hypot(e.u, e.v)) <= 1e-12
    np.testing.assert_array_equal(e.rho, e.p / w.c0**2)


def _c(f, z, h):
    """Second-order central difference: truncation h^2 f'''/6."""
    return (f(z + h) - f(z - h)) / (2 * h)


def _residuals(w: WallPulse, x, y, t, ht):
    """Residuals of dp/dt = -rho0 c0^2 div u and du/dt = -grad p/rho0 with time step ht and
    space step hx = c0 ht (the same phase increment in both)."""
    hx = w.c0 * ht
    rho0, c0 = w.rho0, w.c0
    dp_dt = _c(lambda s: w.exact(x, y, s).p, t, ht)
    du_dt = _c(lambda s: w.exact(x, y, s).u, t, ht)
    dv_dt = _c(lambda s: w.exact(x, y, s).v, t, ht)
    div = _c(lambda s: w.exact(s, y, t).u, x, hx) + _c(lambda s: w.exact(x, s, t).v, y, hx)
    dp_dx = _c(lambda s: w.exact(s, y, t).p, x, hx)
    dp_dy = _c(lambda s: w.exact(x, s, t).p, y, hx)
    res_c = dp_dt + rho0 * c0**2 * div
    res_m = np.hypot(du_dt + dp_dx / rho0, dv_dt + dp_dy / rho0)
    return res_c, res_m, np.max(np.abs(dp_dt)), np.max(np.hypot(du_dt, dv_dt))


@pytest.mark.parametrize("theta", (0.0, 30.0))
def test_pde_residuals(theta):
    """Linear acoustics at random fluid points (many near the wall, where both terms matter),
    t = 12 ms (the pulse on the wall) and 20 ms.

    The pulse's spectrum exp(-xi^2/(4 alpha)) carries wavenumbers up to xi ~ 3 sqrt(alpha) =
    5/m, so the central differences' truncation h^2 f'''/6 is at most ~(c0 xi ht)^2/6 of a
    term: 2e-3 at ht = 1e-5 s; the table's round-off (1e-13 A over 2 ht) is ~1e-11 of a term.
    So the residuals must be truncation: below 2e-3 of the terms and falling 4x (3.5-4.5)
    when the step halves. A wrong sign or centre of the image term leaves O(1) residuals."""
    w = WallPulse(theta=theta)
    rng = np.random.default_rng(11)
    nx, ny = w.normal
    # points within 2.5 m of the wall on the fluid side, spread along it, plus a bulk sample
    s, depth = rng.uniform(-5, 5, 300), rng.uniform(0.05, 2.5, 300)
    x = np.concatenate([w.d * nx - s * ny - depth * nx, rng.uniform(-6, 6, 200)])
    y = np.concatenate([w.d * ny + s * nx - depth * ny, rng.uniform(-6, 6, 200)])
    keep = w.geometry.distance_to_solid(x, y) > 0.05  # the FD stencil stays in the fluid
    x, y = x[keep], y[keep]
    for t in (0.012, 0.02):
        rc1, rm1, sc, sm = _residuals(w, x, y, t, 1e-5)
        rc2, rm2, _, _ = _residuals(w, x, y, t, 0.5e-5)
        assert np.max(np.abs(rc1)) <= 1e-4 * sc and np.max(rm1) <= 1e-4 * sm
        for r1, r2 in ((np.max(np.abs(rc1)), np.max(np.abs(rc2))), (np.max(rm1), np.max(rm2))):
            assert 3.5 <= r1 / r2 <= 4.5, (t, r1, r2)


@pytest.mark.parametrize("half_width", (10.0, 7.0))
@pytest.mark.parametrize("theta", THETAS)
def test_error_region(theta, half_width):
    """[E31] at each output time: the points it keeps are fluid and farther than c0 t + 3 b from
    all eight edge images (computed here from the edge lines directly); it is non-empty and
    holds the reflected pulse's peak ring where it crosses the normal through the source,
    ``(2 d - c0 t) n`` (at distance c0 t from the image 2 d n), whenever that lies inside."""
    w = WallPulse(theta=theta, half_width=half_width)
    hw = half_width
    rng = np.random.default_rng(2)
    x, y = rng.uniform(-hw, hw, (2, 40000))
    nx, ny = w.normal
    solid = (x - w.d * nx) * nx + (y - w.d * ny) * ny >= 0
    for t in w.output_times:
        reach = w.c0 * t + 3 * w.b
        m = w.error_region(x, y, t)
        assert m.sum() > 1000 and not np.any(m & solid)
        for sx, sy in ((0.0, 0.0), (2 * w.d * nx, 2 * w.d * ny)):
            for ix, iy in ((2 * hw - sx, sy), (-2 * hw - sx, sy), (sx, 2 * hw - sy),
                           (sx, -2 * hw - sy)):
                assert np.all(np.hypot(x[m] - ix, y[m] - iy) > reach)
        s = 2 * w.d - w.c0 * t
        px, py = s * nx, s * ny
        if max(abs(px), abs(py)) < hw:
            assert w.error_region(np.array([px]), np.array([py]), t)[0], (t, px, py)
            # the image's term carries the reflected peak there
            img = w.exact(np.array([px]), np.array([py]), t).p[0] - GaussianPulse(
                half_width=hw).exact(np.array([px]), np.array([py]), t).p[0]
            assert img > 0.05 * w.A  # the 2D front decays like r^-1/2: ~0.08 A at 5 m
    # t = None is the last output time
    np.testing.assert_array_equal(w.error_region(x, y), w.error_region(x, y, w.output_times[-1]))


def test_edges_bite_in_a_small_domain():
    """With half_width 7 the incident front (c0 t + 3 b = 8.3 m at 20 ms) has met the edges:
    points near them leave the region, while with the default 10 m none does."""
    x, y = np.meshgrid(np.linspace(-6.9, 6.9, 139), np.linspace(-6.9, 6.9, 139))
    small, big = WallPulse(half_width=7.0), WallPulse()
    fluid = small.geometry.fluid_mask(x, y)
    assert np.array_equal(big.error_region(x, y, 0.02), fluid)
    assert small.error_region(x, y, 0.02).sum() < 0.9 * fluid.sum()


@pytest.mark.parametrize("theta", THETAS)
def test_registered_and_declared(theta):
    w = get_problem("wall", theta=theta)
    assert isinstance(w, WallPulse) and "wall" in PROBLEMS
    nx, ny = math.cos(math.radians(theta)), math.sin(math.radians(theta))
    (o,) = w.geometry.obstacles
    assert o.shape.point == pytest.approx((w.d * nx, w.d * ny), abs=1e-15)
    assert o.shape.normal == pytest.approx((-nx, -ny), abs=1e-15)
    # the source side is fluid, beyond the wall is solid
    assert not w.geometry.in_solid(0.0, 0.0) and w.geometry.in_solid(1.1 * w.d * nx, 1.1 * w.d * ny)
    assert w.describe()["theta"] == theta and w.output_times == (0.015, 0.02) and w.t_end == 0.02


@pytest.mark.parametrize("bad", (math.nan, math.inf, -math.inf))
def test_refuses_non_finite_theta(bad):
    with pytest.raises(ValueError, match="theta must be a finite number"):
        get_problem("wall", theta=bad)


@pytest.mark.parametrize("d", (1.5, 1.0, -3.0))
def test_refuses_wall_inside_the_pulse(d):
    with pytest.raises(ValueError, match=r"d must exceed 3 b = 1\.5 m"):
        WallPulse(d=d)


def test_refuses_wall_outside_the_domain():
    with pytest.raises(ValueError, match="must lie inside the domain"):
        WallPulse(d=12.0, theta=0.0)

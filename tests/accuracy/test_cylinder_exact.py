"""Exact solution of the CAA rigid-cylinder pulse [E38]-[E41] (docs/cylinder-problem.md):
(i) initial data and the quiet probes before arrival, (ii) the rigid wall, (iii) the PDE by
finite differences, (iv) the free pulse before the cylinder is reached; history() against
fields(), the interpolated path against the direct one; and two wrong solutions that the
checks reject (Y part dropped; the steady-state scattering series)."""
import math

import numpy as np
import pytest
from scipy.special import h1vp, hankel1, jv, jvp

from problems.cylinder_exact import RigidCylinderPulse, spectrum
from problems.gaussian import GaussianPulse

CYL = RigidCylinderPulse()
PROBES = {"A": 90.0, "B": 135.0, "C": 180.0}           # r = 5
PX = np.array([5 * math.cos(math.radians(t)) for t in PROBES.values()])
PY = np.array([5 * math.sin(math.radians(t)) for t in PROBES.values()])
#: the pulse is below 1e-10 farther than s10 = b sqrt(log2 1e10) = 1.153 from its centre
S10 = CYL.b * math.sqrt(math.log2(1e10))


def ring_points(n, r_lo, r_hi, seed):
    rng = np.random.default_rng(seed)
    r = rng.uniform(r_lo, r_hi, n)
    th = rng.uniform(-np.pi, np.pi, n)
    return r * np.cos(th), r * np.sin(th)


def p0(x, y):
    return np.exp(-CYL.alpha * ((x - CYL.source_x) ** 2 + y**2))


def test_initial_pulse_is_reproduced():
    """(i) tau = 0: p = p0 to 1e-10 over r in [0.5, 12] (quadrature and mode truncation are
    bounded by 1e-14 [E40]); u = v = 0 exactly (sin(0) = 0)."""
    x, y = ring_points(300, 0.5, 12.0, 1)
    x = np.concatenate([x, [4.0, 4.1, 3.8, 0.5, -0.5]])   # the peak, its flanks, the cylinder
    y = np.concatenate([y, [0.0, 0.05, -0.1, 0.0, 0.0]])
    p, u, v = CYL.fields(x, y, 0.0)
    err = np.max(np.abs(p - p0(x, y)))
    print(f"(i) tau=0 max|p - p0| = {err:.2e}")
    assert err < 1e-10
    assert np.max(np.abs(u)) == 0.0 and np.max(np.abs(v)) == 0.0


def test_probes_quiet_until_the_wave_can_arrive():
    """(i) At A, B, C (r = 5) nothing can arrive before T = |probe - source| - s10: the solution
    at (X, tau) depends only on data within tau of X (speed 1; a path round the cylinder is no
    shorter than the straight line), and the data there are below 1e-10. Then the wave does
    arrive (peak > 1e-2)."""
    taus = np.linspace(0.0, 10.0, 501)
    P = CYL.history(PX, PY, taus)
    T = np.hypot(PX - CYL.source_x, PY) - S10
    for i, name in enumerate(PROBES):
        quiet = np.max(np.abs(P[i, taus < T[i]]))
        print(f"(i) probe {name}: max|p| for tau < {T[i]:.3f} = {quiet:.2e}, peak {np.abs(P[i]).max():.4f}")
        assert quiet < 1e-10
        assert np.abs(P[i]).max() > 1e-2


def test_rigid_wall():
    """(ii) dp/dr = 0 on r = a while the pulse is on the cylinder: each psi_k satisfies the
    Neumann condition identically [E39], so the residual is rounding (bound 1e-8 asserted,
    relative to the peak 1); p itself is not small there."""
    th = np.linspace(-np.pi, np.pi, 25)
    x, y = CYL.radius * np.cos(th), CYL.radius * np.sin(th)
    worst = 0.0
    for tau in (3.0, 3.5, 4.0, 5.0):
        d = CYL.dpdr(x, y, tau)
        worst = max(worst, np.max(np.abs(d)))
        assert np.max(np.abs(d)) < 1e-8, tau
    p, _, _ = CYL.fields(x, y, 3.5)
    print(f"(ii) max|dp/dr| on r=a = {worst:.2e}; max|p| there at tau=3.5 = {np.abs(p).max():.3f}")
    assert np.abs(p).max() > 0.05


def test_pde_residuals():
    """(iii) p_t + div u = 0, u_t + grad p = 0 by central differences (step h) at points near
    the cylinder while the pulse passes. The truncation error of one central difference is
    h^2/6 max|f'''|; every field is bounded by the pulse, whose third derivative is at most
    3.8 alpha^(3/2) = 274 (Gaussian exp(-alpha s^2)); two differences per equation:
    tolerance 2 h^2/6 274 (+ round-off 1e-11/h)."""
    h = 2e-3
    tol = 2 * h**2 / 6 * 3.8 * CYL.alpha**1.5 + 1e-11 / h
    pts = np.array([[2.0, 1.0], [-1.0, 1.5], [0.3, -0.8], [0.6, 0.1], [-0.4, -0.35]])
    worst = 0.0
    for tau in (3.0, 4.0, 5.0):
        x0, y0 = pts[:, 0], pts[:, 1]
        xs = np.concatenate([x0 + h, x0 - h, x0, x0])
        ys = np.concatenate([y0, y0, y0 + h, y0 - h])
        n = len(pts)
        p, u, v = CYL.fields(xs, ys, tau)
        pp, up, vp = CYL.fields(x0, y0, tau + h)
        pm, um, vm = CYL.fields(x0, y0, tau - h)
        px = (p[:n] - p[n:2 * n]) / (2 * h)
        py = (p[2 * n:3 * n] - p[3 * n:]) / (2 * h)
        div = (u[:n] - u[n:2 * n]) / (2 * h) + (v[2 * n:3 * n] - v[3 * n:]) / (2 * h)
        res = [(pp - pm) / (2 * h) + div, (up - um) / (2 * h) + px, (vp - vm) / (2 * h) + py]
        worst = max(worst, max(np.max(np.abs(r)) for r in res))
        # and the terms are not trivially small
        assert np.max(np.abs(px)) > 0.1
    print(f"(iii) max PDE residual = {worst:.2e} (tolerance {tol:.2e})")
    assert worst < tol


@pytest.mark.parametrize("tau", [0.5, 1.5, 2.3])
def test_free_pulse_before_the_cylinder(tau):
    """(iv) Until the pulse (below 1e-10 beyond s10) reaches the cylinder, at
    tau < (d - a) - s10 = 2.347, nothing is scattered: p, u, v are the free pulse [E22]
    (itself tabulated to 1e-13) to 1e-10."""
    assert tau < CYL.source_x - CYL.radius - S10
    x, y = ring_points(200, 0.5, 9.0, 5)
    g = GaussianPulse(A=1.0, b=0.2, c0=1.0, rho0=1.0, half_width=6.0)
    p, u, v = CYL.fields(x, y, tau)
    e = g.exact(x - CYL.source_x, y, tau)
    errs = [np.max(np.abs(p - e.p)), np.max(np.abs(u - e.u)), np.max(np.abs(v - e.v))]
    print(f"(iv) tau={tau}: max|dp|, |du|, |dv| = {errs[0]:.2e}, {errs[1]:.2e}, {errs[2]:.2e}")
    assert max(errs) < 1e-10
    assert np.max(np.abs(e.u)) > 1e-2


def test_history_equals_fields_at_the_probes():
    """history() (the time factor split off) and fields() (direct mode sums) are the same
    quadrature: equal to rounding."""
    taus = np.array([0.0, 4.0, 6.0, 7.5, 9.0])
    P = CYL.history(PX, PY, taus)
    for m, tau in enumerate(taus):
        p, _, _ = CYL.fields(PX, PY, float(tau))
        assert np.max(np.abs(P[:, m] - p)) < 1e-13


def test_interpolated_fields_agree_with_the_direct_sum():
    """fields() on many points interpolates per-mode tables (quintic Hermite, step 0.01);
    against the direct sum (history) at off-grid points: bound h^6 max|f^(6)|/46080 gives
    < 1e-10, 1e-9 asserted."""
    x, y = ring_points(700, 0.5, 6.0, 7)
    p, _, _ = CYL.fields(x, y, 4.0)
    direct = CYL.history(x[:60], y[:60], np.array([4.0]))[:, 0]
    err = np.max(np.abs(p[:60] - direct))
    print(f"interpolated vs direct: {err:.2e}")
    assert err < 1e-9


def test_inside_is_nan_and_parameters_are_validated():
    p, u, v = CYL.fields(np.array([0.0, 0.2]), np.array([0.0, 0.1]), 1.0)
    assert np.all(np.isnan(p)) and np.all(np.isnan(u)) and np.all(np.isnan(v))
    for bad in (dict(radius=0.0), dict(b=-0.1), dict(source_x=1.0), dict(radius=3.5),
                dict(b=float("nan"))):
        with pytest.raises(ValueError):
            RigidCylinderPulse(**bad)
    with pytest.raises(ValueError):
        CYL.fields(np.array([1.0]), np.array([1.0]), -1.0)


def test_dropping_the_y_part_fails_check_i():
    """The checks can fail: with J_k(omega r) sin phi_k in place of psi_k (no Y part) the
    Weber pair is broken and tau = 0 misses the pulse by far more than 1e-10. (Dropping the Y
    part and the sin phi factor gives the free pulse, which fails the wall check (ii).)"""
    spec = spectrum(CYL.radius, CYL.source_x, CYL.b, CYL._L(0.0, 12.0), drop_y=True)
    from problems.cylinder_exact import radial_table
    x, y = ring_points(40, 0.5, 8.0, 11)
    r, th = np.hypot(x, y), np.arctan2(y, x)
    p = CYL._sum_modes(radial_table(spec, r, 0.0), r, th)[0]
    err = np.max(np.abs(p - p0(x, y)))
    print(f"Y part dropped: tau=0 error {err:.2e}")
    assert err > 1e-6


def steady_state_series(r, theta, taus, K=250):
    """The tempting wrong route: free pulse + steady-state scattered series C_k H_k(omega r)
    per frequency (Graf's theorem), C_k = -J_k(d omega) J_k'(omega a) / H_k'(omega a)."""
    a, d, alpha = CYL.radius, CYL.source_x, CYL.alpha
    om, w = np.polynomial.legendre.leggauss(400)
    om_max = math.sqrt(160 * alpha)
    om, w = 0.5 * om_max * (om + 1), 0.5 * om_max * w
    k = np.arange(K + 1)[:, None]
    eps = np.where(k == 0, 1.0, 2.0)
    with np.errstate(invalid="ignore", over="ignore"):
        C = np.nan_to_num(-jv(k, d * om) * jvp(k, a * om) / h1vp(k, a * om))  # 0 where H' = inf
    with np.errstate(invalid="ignore", over="ignore"):
        CH = np.nan_to_num(C * hankel1(k, om * r), nan=0.0, posinf=0.0, neginf=0.0)
    scat = (eps * np.cos(k * theta) * CH).sum(axis=0)
    spec = w * om * np.exp(-om**2 / (4 * alpha)) / (2 * alpha)
    free = np.exp(-alpha * (r**2 + d**2 - 2 * r * d * np.cos(theta)))  # only used at tau = 0
    return np.real(np.exp(-1j * np.outer(taus, om)) @ (spec * scat)), free


def test_steady_state_series_fails_the_checks():
    """The steady-state series also contains what the free pulse's converging phase (t < 0)
    scattered: at r = 5 it is ~1e-2 wrong at tau = 0 and not quiet before arrival at C."""
    scat, free = steady_state_series(5.0, math.pi, np.array([0.0, 3.0, 6.0]))
    print(f"steady-state scattered part at C, tau = 0, 3, 6: {np.abs(scat)}")
    assert free < 1e-30  # so the series' error at C is its scattered part
    assert np.min(np.abs(scat)) > 1e-6

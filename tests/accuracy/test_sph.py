"""Standard SPH [E5]-[E10]: operator consistency, conservation, symmetry, convergence."""
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial import cKDTree
from scipy.special import j0, j1

from harness.analysis.dispersion import omega_numerical, predicted_plane_wave_error
from harness.analysis.norms import error_norms
from methods import get_method, resolve_discretisation
from methods.sph.kernels import KERNELS
from methods.layouts import perturb, regular_lattice
from methods.sph.neighbours import build_csr
from methods.sph.ops import acceleration, continuity_rate, particle_terms
from problems import Domain, GaussianPulse, PlaneWave


def lattice_sum_error(kernel: str, h_ratio: float, n_max: int = 40) -> float:
    """Predicted M_xx - 1 of ``M = -sum_j V_j F_ij x_ij x_ij^T`` on the unit square lattice, by
    Poisson summation: ``sum_{G != 0} [W^(|G|) + G_x^2 W^'(|G|)/|G|]`` with the 2D Fourier
    transform ``W^(k) = 2 pi int W J0(kr) r dr`` at the reciprocal vectors ``G = 2 pi n``.
    This is the kernel-sum truncation error of SPH gradients of linear fields."""
    k, h = KERNELS[kernel], h_ratio
    w = lambda r: k.w(np.array([r]), h)[0]
    kw = dict(limit=400, points=[h])
    cache: dict[int, tuple[float, float]] = {}
    total = 0.0
    for a in range(-n_max, n_max + 1):
        for b in range(-n_max, n_max + 1):
            if a == b == 0:
                continue
            key = a * a + b * b
            if key not in cache:
                g = 2 * np.pi * np.sqrt(key)
                cache[key] = (2 * np.pi * quad(lambda r: w(r) * j0(g * r) * r, 0, 2 * h, **kw)[0],
                              -2 * np.pi * quad(lambda r: w(r) * j1(g * r) * r * r, 0, 2 * h, **kw)[0])
            wh, whp = cache[key]
            g = 2 * np.pi * np.sqrt(key)
            total += wh + (2 * np.pi * a)**2 * whp / g
    return total


def operators_on_linear_fields(kernel, h_ratio, delta=0.0, seed=0):
    """SPH gradient (from the momentum rate [E8]) and divergence (continuity [E6]) of
    p' = g.x and u = G x, on interior particles; returns relative errors and the prediction."""
    dx, rho0, c0 = 1.0, 1.0, 1.0
    h = h_ratio * dx
    x, y = regular_lattice(Domain(-15, 15, -15, 15), dx)
    if delta:
        x, y = perturb(x, y, np.ones(x.size, bool), delta, dx, seed)
    off, nb = build_csr(x, y, 2 * h)
    mass = np.full(x.size, rho0 * dx * dx)
    interior = (np.abs(x) < 15 - 2 * h - 1) & (np.abs(y) < 15 - 2 * h - 1)
    kid = KERNELS[kernel].kid
    eps = 1e-9  # keeps rho = rho0 (1 + O(eps)): the operators are then linear to 1e-9
    g = np.array([0.6, -0.8])
    rho = eps * (g[0] * x + g[1] * y)  # p' = c0^2 rho'
    ax, ay, vol, pterm = (np.empty_like(x) for _ in range(4))
    particle_terms(rho, mass, rho0, c0**2, vol, pterm)
    fpair = np.empty(off[-1])  # F_ij per entry: stored by the momentum pass, read below
    acceleration(x, y, pterm, mass, off, nb, kid, h, np.arange(x.size), fpair, ax, ay)
    grad = -rho0 * np.column_stack([ax, ay])[interior] / eps  # = M g on the lattice
    G = np.array([[0.3, 0.5], [-0.2, 0.7]]) * eps
    u, v = G[0, 0] * x + G[0, 1] * y, G[1, 0] * x + G[1, 1] * y
    d = np.empty_like(x)
    particle_terms(np.zeros_like(x), mass, rho0, c0**2, vol, pterm)
    continuity_rate(x, y, u, v, np.zeros_like(x), vol, off, nb, fpair, rho0, True,
                    np.arange(x.size), d)
    div = -d[interior] / (rho0 * eps)  # exact: trace(G)/eps = 1.0
    grad_err = np.max(np.linalg.norm(grad - g, axis=1)) / np.linalg.norm(g)
    div_err = np.max(np.abs(div - 1.0))
    return grad_err, div_err, grad, div


@pytest.mark.parametrize("kernel, h_ratio", [("cubic", 1.44), ("cubic", 2.0), ("wendland", 1.44)])
def test_linear_field_error_is_the_lattice_sum_truncation(kernel, h_ratio):
    """On the regular interior, SPH gives M g and tr(M G) with M = (1 + e) I; e predicted by
    Poisson summation (to ~1e-4 relative by truncating the reciprocal sum), asserted to 1 %."""
    e = lattice_sum_error(kernel, h_ratio)
    _, _, grad, div = operators_on_linear_fields(kernel, h_ratio)
    g = np.array([0.6, -0.8])
    np.testing.assert_allclose(grad, np.broadcast_to((1 + e) * g, grad.shape), rtol=0,
                               atol=0.01 * abs(e) + 1e-7)
    np.testing.assert_allclose(div, np.full(div.shape, 1 + e), rtol=0, atol=0.01 * abs(e) + 1e-7)
    print(f"{kernel} h/dx={h_ratio}: predicted e = {e:.6e}, measured grad error "
          f"{np.max(np.abs(grad / g - 1)):.6e}")


def pair_moments(x, y, h, kernel="cubic", vol=None):
    """Independent numpy moments of the kernel gradients at every particle:
    ``Gamma_i = sum_j V_j grad_i W_ij`` (zero on the regular lattice by symmetry) and
    ``M_i = -sum_j V_j F_ij x_ij x_ij^T`` (``grad_i W_ij = F_ij x_ij``, ``x_ij = x_i - x_j``)."""
    k = KERNELS[kernel]
    n = x.size
    vol = np.ones(n) if vol is None else vol
    pairs = cKDTree(np.column_stack([x, y])).query_pairs(k.support * h, output_type="ndarray")
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    xij, yij = x[i] - x[j], y[i] - y[j]
    r = np.hypot(xij, yij)
    c = vol[j] * k.dwdr(r, h) / r
    s = lambda w: np.bincount(i, weights=w, minlength=n)
    gamma = np.column_stack([s(c * xij), s(c * yij)])
    M = np.empty((n, 2, 2))
    M[:, 0, 0], M[:, 0, 1], M[:, 1, 1] = s(-c * xij**2), s(-c * xij * yij), s(-c * yij**2)
    M[:, 1, 0] = M[:, 0, 1]
    return gamma, M, (i, j, c, xij, yij)


@pytest.mark.parametrize("delta", [0.05, 0.10])
def test_linear_field_error_on_perturbed_layouts_is_the_moment_error(delta):
    """Standard SPH on a perturbed layout, p' = g.x and u = G x (dx = 1, V_j = 1): linearising
    [E8] (``p'/rho^2 = p'`` to O(eps)), the momentum rate gives ``M_i g + 2 (g.x_i) Gamma_i``
    and [E6] (a difference form) ``tr(M_i G)``, with the moments ``M_i``, ``Gamma_i`` of
    :func:`pair_moments`. On the lattice ``M = (1 + e) I`` and ``Gamma = 0``; off it,
    ``Gamma_i != 0`` is the lost zeroth-order consistency (an error growing with |p'_i|, so
    with the distance from the origin here) and ``M_i - I`` the first-order one.
    Tolerances: the divergence is exact in u (V_j = 1 exactly at rho' = 0): round-off, 1e-12
    of the terms; the gradient carries the O(|rho'|) = 2e-8 linearisation error: 1e-6."""
    reg_g, reg_d, _, _ = operators_on_linear_fields("cubic", 1.44)
    ge, de, grad, div = operators_on_linear_fields("cubic", 1.44, delta=delta, seed=1)
    h = 1.44
    x, y = regular_lattice(Domain(-15, 15, -15, 15), 1.0)
    x, y = perturb(x, y, np.ones(x.size, bool), delta, 1.0, 1)
    interior = (np.abs(x) < 15 - 2 * h - 1) & (np.abs(y) < 15 - 2 * h - 1)
    gamma, M, _ = pair_moments(x, y, h)
    gamma, M, xi = gamma[interior], M[interior], np.column_stack([x, y])[interior]
    g = np.array([0.6, -0.8])
    G = np.array([[0.3, 0.5], [-0.2, 0.7]])
    mg = M @ g
    zeroth = 2 * (xi @ g)[:, None] * gamma
    scale = np.linalg.norm(mg, axis=1) + np.linalg.norm(zeroth, axis=1)
    assert np.max(np.linalg.norm(grad - (mg + zeroth), axis=1) / scale) <= 1e-6
    div_pred = np.einsum("nab,ba->n", M, G)  # tr(M_i G)
    assert np.max(np.abs(div - div_pred)) <= 1e-12 * np.max(np.abs(div_pred))
    # the error is the moments' departure from the lattice values, and it is not small
    # (random offsets of delta dx make |Gamma_i| ~ delta / dx)
    assert np.max(np.abs(gamma)) > 0.5 * delta
    assert ge > 10 * reg_g and de > reg_d
    print(f"delta={delta}: max relative gradient error {ge:.3e}, divergence error {de:.3e} "
          f"(regular lattice: {reg_g:.3e}, {reg_d:.3e}); max |Gamma| {np.max(np.abs(gamma)):.3e}")


def gaussian_run(dx, t, **kw):
    g = GaussianPulse()
    disc = resolve_discretisation(g, dx=dx, **kw)
    m = get_method("sph")(g, disc)
    return g, m, m.advance_to(t)


def test_momentum_conserved_and_symmetry_kept():
    g, m, f = gaussian_run(0.24, 0.0)
    m0 = m.momentum()
    mom_scale = np.sum(m.mass * np.hypot(m.u, m.v))
    f = m.advance_to(0.045)  # past the edges: free surfaces included
    scale = np.sum(m.mass * np.hypot(m.u, m.v))
    # each pair's forces cancel exactly; only the order of summation leaves round-off
    assert np.all(np.abs(m.momentum() - m0) <= 1e-13 * max(scale, mom_scale))
    # 4-fold symmetry of the lattice solution (x -> -x, y -> -y, x <-> y)
    key = lambda X, Y: np.round(X / 0.24).astype(int) * 100000 + np.round(Y / 0.24).astype(int)
    p = dict(zip(key(f.p.x, f.p.y), f.p.values))
    x0, y0 = np.round(f.p.x / 0.24) * 0.24, np.round(f.p.y / 0.24) * 0.24
    for X, Y in ((-x0, y0), (x0, -y0), (y0, x0)):
        mirror = np.array([p[k] for k in key(X, Y)])
        # round-off of differently ordered sums, amplified by at most the step count
        assert np.max(np.abs(mirror - f.p.values)) <= 1e-10 * g.A


def sph_lattice_prediction(g: GaussianPulse, disc, n: int) -> np.ndarray:
    """p' of standard SPH after n leap-frog steps [E10] from the pulse at rest, linearised on
    the regular lattice (unbounded: the domain's lattice, periodic in a box 1.25 times as
    wide, so that no image of the pulse reaches the domain by 10 ms), mode by mode: with the
    symbol K of [E6]/[E8], ``d rho'/dt = -i rho0 K.u``, ``du/dt = -i c0^2 K rho'/rho0``, the
    half kick ``u^{1/2} = u^0 + dt/2 a^0`` from u^0 = 0 gives ``rho'^1 = rho'^0 cos(theta)``
    and the recurrence ``rho'^{n+1} - 2 cos(theta) rho'^n + rho'^{n-1} = 0``, so
    ``p'^n = p'^0 cos(n theta)`` with theta = omega dt of the dispersion relation
    ``sin(omega dt/2) = c0 |K| dt/2`` (:func:`omega_numerical`, results/dispersion).
    Returns p' on the lattice, shape (nx, ny)."""
    xs, ys = g.domain.lattice(disc.dx)
    nx, ny = xs.size, ys.size
    N = int(1.25 * max(nx, ny))
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    p0 = np.pad(g.exact(X, Y, 0.0).p, ((0, N - nx), (0, N - ny)))
    k = 2 * np.pi * np.fft.fftfreq(N) / disc.dx
    KX, KY = np.meshgrid(k, k, indexing="ij")
    theta = omega_numerical("sph", disc, KX, KY, g.medium.c0)[0] * disc.dt
    return np.fft.ifft2(np.fft.fft2(p0) * np.cos(n * theta)).real[:nx, :ny]


def test_gaussian_error_is_the_lattice_dispersion():
    """The pulse to 10 ms at dx 0.24 and 0.12 (h/dx 1.44, C 0.1) on a 16 m square (the front
    is at 3.4 m): the SPH field is the linearised lattice solution of
    :func:`sph_lattice_prediction` to 5e-5 A, eps_pre the predicted one to 6e-5 (against
    eps_pre ~ 1e-2), and the error falls with dx as predicted.

    What is left between the two is what the linearisation drops: rho'/rho0 = A/(rho0 c0^2)
    = 9e-6 (the rho_i of [E6], p'/rho^2 and V = m/rho of [E8]) and the particle
    displacements, ~A b/(rho0 c0^2) = 4e-6 m = 1e-5 h, each moving p' by O(1e-5) A (measured
    6e-6 A at dx 0.24, 4e-6 A at dx 0.12); the free edges, 4.6 m ahead of the front, see only
    the pulse's Gaussian tail (where they are 2 m ahead they put 1e-3 A into the edge rows).
    By the triangle inequality |eps - eps_pred| is at most the RMS of that difference plus the
    exact field's change over the displacements (~|grad p'| 4e-6 m ~ 1e-5 A): 6e-5. A 1 %
    change of either SPH rate (0.5 % of the phase speed, 1.7 cm over the 3.4 m travelled)
    moves p' by ~5e-3 A."""
    g = GaussianPulse(half_width=8.0)
    eps, pred = [], []
    for dx in (0.24, 0.12):
        m = get_method("sph")(g, resolve_discretisation(g, dx=dx))
        f = m.advance_to(0.01)
        p_lat = sph_lattice_prediction(g, m.disc, f.step)
        xs, ys = g.domain.lattice(dx)
        ix = np.round((f.p.x - xs[0]) / dx).astype(int)
        iy = np.round((f.p.y - ys[0]) / dx).astype(int)
        diff = np.max(np.abs(f.p.values - p_lat[ix, iy]))
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        eps_pred = np.sqrt(np.mean((p_lat - g.exact(X, Y, f.t).p)**2)) / g.A
        eps.append(error_norms(g, f)["eps_pre"])
        pred.append(eps_pred)
        print(f"sph gaussian dx={dx} t={f.t:.5f}: max|p - p_lattice| = {diff:.2e} A, "
              f"eps_pre {eps[-1]:.7f}, predicted {eps_pred:.7f}")
        assert diff <= 5e-5 * g.A
        assert abs(eps[-1] - eps_pred) <= 6e-5
    assert eps[0] > eps[1] and pred[0] > pred[1]


def test_plane_wave_velocity_and_density_errors_follow_pressure():
    """[E24]: for a plane wave eps_vel ~ eps_rho ~ (A/(rho0 c0^2)) eps_pre, and eps_pre is the
    phase-lag prediction of the dispersion relation (dx 0.05, h 0.10, C 0.35, 45 ms)."""
    pw = PlaneWave()
    disc = resolve_discretisation(pw, dx=0.05, h=0.10, cfl=0.35)
    m = get_method("sph")(pw, disc)
    e = error_norms(pw, m.advance_to(0.045))
    ratio = pw.A / (pw.rho0 * pw.c0**2)
    # rho' = p'/c0^2 in the solver's output and in the exact solution: an identity (round-off)
    assert e["eps_rho"] == pytest.approx(ratio * e["eps_pre"], rel=1e-9)
    # u = p'/(rho0 c_num) in the scheme's wave, p'/(rho0 c0) in the exact one:
    # du = (dp + d p')/(rho0 c0) with d = c0/c_num - 1 = 1 %; the phase-lag error dp is in
    # quadrature with p', so the extra term adds (d/sqrt 2)^2 / (2 eps_pre^2) ~ 0.2 %
    # (6e-5 measured): 1 % asserted
    assert e["eps_vel"] == pytest.approx(ratio * e["eps_pre"], rel=0.01)
    pred = predicted_plane_wave_error("sph", disc, pw)
    print(f"sph plane wave dx=0.05 h=0.10 C=0.35: {e}, eps_pre predicted {pred:.5f}")
    # and eps_pre is the phase lag the dispersion relation predicts (c_num/c0 = 0.99022 here,
    # results/dispersion; 0.1259). The prediction keeps only the phase: the driven layer's
    # mismatch with the scheme's own wave, O(|c_num/c0 - 1|) = 1-2 % in amplitude a, adds
    # ~a^2/(2 eps^2) <= 1.3 % to eps_pre (0.8 % measured): 2 % asserted. A 1 % change of the
    # continuity rate moves c_num/c0 by 0.5 % and halves eps_pre (0.126 -> 0.062).
    assert e["eps_pre"] == pytest.approx(pred, rel=0.02)
    # the wave stays planar: copied side rows and driven columns keep p' independent of y
    f = m.fields()
    col = np.round(f.p.x / 0.05).astype(int)
    inside = pw.error_region(f.p.x, f.p.y)
    spread = max(np.ptp(f.p.values[inside & (col == c)]) for c in np.unique(col[inside]))
    assert spread <= 1e-9 * pw.A


def test_perturbed_layout_depends_only_on_seed():
    g = GaussianPulse()
    make = lambda seed: get_method("sph")(g, resolve_discretisation(
        g, dx=0.24, layout="perturbed", delta=0.1, seed=seed))
    a, b, c = make(3), make(3), make(4)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.y, b.y)
    assert not np.array_equal(a.x, c.x)
    assert np.max(np.abs(a.x - np.round(a.x / 0.24) * 0.24)) <= 0.1 * 0.24 + 1e-12


def test_rho0_continuity_form_differs_by_the_density_factor():
    """[E6] ``d rho'_i/dt = rho_i sum_j V_j u_ij . grad_i W_ij`` against [E7], the same with
    rho0: at every particle the ratio of the two rates is (rho0 + rho'_i)/rho0 exactly, and
    [E7] is the independent numpy sum. Large rho' (20 % of rho0) makes the factor range over
    0.8 ... 1.2: swapped forms give its inverse. Tolerance: the rates are the same sum times
    one factor, so only one rounding separates them (1e-14); the numpy sum is the same
    ~30 terms in another order (1e-12 of the largest rate)."""
    g = GaussianPulse(half_width=2.0, c0=300.0, rho0=1.3)
    rho0 = g.rho0
    kx, ky = 2 * np.pi / 0.9, 2 * np.pi / 1.3
    rates = {}
    for form in ("rho", "rho0"):
        m = get_method("sph")(g, resolve_discretisation(g, dx=0.1, continuity=form))
        m.rho[:] = 0.2 * rho0 * np.cos(kx * m.x + ky * m.y)
        m.u[:] = np.sin(kx * m.x - 0.3) * np.cos(ky * m.y)
        m.v[:] = np.cos(0.5 * kx * m.x) * np.sin(ky * m.y + 0.2)
        m._acceleration()  # V_j = m_j / rho_j for this rho' (the order of a step [E10])
        m._continuity()
        rates[form] = (m.x.copy(), m.y.copy(), m.rho.copy(), m.u.copy(), m.v.copy(),
                       m.drho.copy(), m.disc.h)
    x, y, rho, u, v, d_rho, h = rates["rho"]
    assert np.array_equal(x, rates["rho0"][0]) and np.array_equal(rho, rates["rho0"][2])
    d_rho0 = rates["rho0"][5]
    factor = (rho0 + rho) / rho0
    assert np.max(np.abs(d_rho - factor * d_rho0)) <= 1e-14 * np.max(np.abs(d_rho))
    assert np.ptp(factor) > 0.35  # the factor is far from 1 here
    # [E7] from scratch: rho0 sum_j V_j (u_i - u_j) . grad_i W_ij, V_j = m_j/(rho0 + rho'_j)
    vol = rho0 * 0.1**2 / (rho0 + rho)
    _, _, (i, j, c, xij, yij) = pair_moments(x, y, h, vol=vol)
    s7 = rho0 * np.bincount(i, weights=c * ((u[i] - u[j]) * xij + (v[i] - v[j]) * yij),
                            minlength=x.size)
    assert np.max(np.abs(d_rho0 - s7)) <= 1e-12 * np.max(np.abs(s7))


def test_bad_options_refused():
    g = GaussianPulse()
    with pytest.raises(ValueError, match="valid choices: cubic, wendland"):
        get_method("sph")(g, resolve_discretisation(g, kernel="nope"))
    with pytest.raises(ValueError, match="valid choices: rho, rho0"):
        get_method("sph")(g, resolve_discretisation(g, continuity="x"))

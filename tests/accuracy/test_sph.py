"""Standard SPH [S5]-[S10]: operator consistency, conservation, symmetry, convergence."""
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import j0, j1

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
    """SPH gradient (from the momentum rate [S8]) and divergence (continuity [S6]) of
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
    acceleration(x, y, pterm, mass, off, nb, kid, h, np.arange(x.size), ax, ay)
    grad = -rho0 * np.column_stack([ax, ay])[interior] / eps  # = M g on the lattice
    G = np.array([[0.3, 0.5], [-0.2, 0.7]]) * eps
    u, v = G[0, 0] * x + G[0, 1] * y, G[1, 0] * x + G[1, 1] * y
    d = np.empty_like(x)
    particle_terms(np.zeros_like(x), mass, rho0, c0**2, vol, pterm)
    continuity_rate(x, y, u, v, np.zeros_like(x), vol, off, nb, kid, h, rho0, True,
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


@pytest.mark.parametrize("delta", [0.05, 0.10])
def test_linear_field_error_on_perturbed_layouts_reported(delta):
    """Standard SPH loses even zeroth-order consistency on perturbed layouts: reported, and
    larger than on the lattice (what corrective SPH fixes)."""
    reg, _, _, _ = operators_on_linear_fields("cubic", 1.44)
    ge, de, _, _ = operators_on_linear_fields("cubic", 1.44, delta=delta, seed=1)
    print(f"delta={delta}: max relative gradient error {ge:.3e}, divergence error {de:.3e} "
          f"(regular lattice: {reg:.3e})")
    assert ge > reg and np.isfinite(ge) and np.isfinite(de)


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


def test_convergence_on_gaussian(order):
    dxs = [0.24, 0.12, 0.06]
    eps = []
    for dx in dxs:
        g, m, f = gaussian_run(dx, 0.02)
        eps.append(error_norms(g, f)["eps_pre"])
    p = order(dxs, eps)
    print(f"sph gaussian t=0.02 eps_pre {eps}, observed order {p:.2f}")
    assert eps[0] > eps[1] > eps[2]
    assert p > 1.0


def test_plane_wave_velocity_and_density_errors_follow_pressure():
    """[S24]: for a plane wave eps_vel ~ eps_rho ~ (A/(rho0 c0^2)) eps_pre."""
    pw = PlaneWave()
    disc = resolve_discretisation(pw, dx=0.05, h=0.10, cfl=0.35)
    m = get_method("sph")(pw, disc)
    e = error_norms(pw, m.advance_to(0.045))
    ratio = pw.A / (pw.rho0 * pw.c0**2)
    assert e["eps_vel"] == pytest.approx(ratio * e["eps_pre"], rel=0.10)
    assert e["eps_rho"] == pytest.approx(ratio * e["eps_pre"], rel=0.10)
    print(f"sph plane wave dx=0.05 h=0.10 C=0.35: {e}")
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


def test_rho0_continuity_form_runs_and_differs_slightly():
    g = GaussianPulse()
    out = {}
    for form in ("rho", "rho0"):
        m = get_method("sph")(g, resolve_discretisation(g, dx=0.24, continuity=form))
        out[form] = m.advance_to(0.01).p.values
    # the forms differ by rho'/rho0 ~ A/(rho0 c0^2) ~ 1e-5 relative
    diff = np.max(np.abs(out["rho"] - out["rho0"]))
    assert 0 < diff <= 1e-4 * g.A


def test_bad_options_refused():
    g = GaussianPulse()
    with pytest.raises(ValueError, match="valid choices: cubic, wendland"):
        get_method("sph")(g, resolve_discretisation(g, kernel="nope"))
    with pytest.raises(ValueError, match="valid choices: rho, rho0"):
        get_method("sph")(g, resolve_discretisation(g, continuity="x"))

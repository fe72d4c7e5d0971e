"""Corrective SPH [E13]-[E16]: exact linear operators, stability, conservation, accuracy."""
import numpy as np
import pytest

from harness.analysis.norms import error_norms
from methods import get_method, resolve_discretisation
from methods.sph import csph_ops
from methods.sph import ops as sph_ops
from methods.sph.kernels import KERNELS
from methods.layouts import perturb, regular_lattice
from methods.sph.neighbours import build_csr
from problems import Domain, GaussianPulse


def one_medium(n: int, rho0: float) -> np.ndarray:
    """The kernels' per-particle medium ``(rho0_i, w_i)`` of a single medium (w = 1)."""
    return np.column_stack([np.full(n, rho0), np.ones(n)])


def linear_operators(delta, seed=0, kernel="cubic", h_ratio=1.44):
    """[E14] gradient of p' = a + g.x and [E15] divergence of u = b + G x on a square patch
    with free edges and corners; standard SPH's [E8]/[E6] on the same particles."""
    dx, rho0, c2 = 0.1, 1.2, 2.0
    h = h_ratio * dx
    x, y = regular_lattice(Domain(0, 2, 0, 2), dx)
    if delta:
        x, y = perturb(x, y, np.ones(x.size, bool), delta, dx, seed)
    off, nb = build_csr(x, y, 2 * h)
    kid, n = KERNELS[kernel].kid, x.size
    pm = one_medium(n, rho0)
    rng = np.random.default_rng(seed)
    rho = rng.uniform(-0.01, 0.01, n)  # any positive densities: V_j = m_j/rho_j varies
    mass = np.full(n, rho0 * dx * dx)
    vol, pterm = np.empty(n), np.empty(n)
    sph_ops.particle_terms(rho, mass, rho0, c2, vol, pterm)
    L, use = np.empty((n, 3)), np.empty(n, bool)
    fpair = np.empty(off[-1])  # F_ij per entry: the first pass stores it, later ones read it
    csph_ops.correction_matrices(x, y, vol, off, nb, kid, h, 1e-3, L, use, fpair)
    g = np.array([0.7, -0.4])
    lin = 3.0 + g[0] * x + g[1] * y  # p' = c2 rho'(lin): we need rho' = lin / c2 ...
    # ... but the densities are fixed above; the operators take p' = c2 rho' from rho, so
    # build the momentum rate from a second density array carrying the linear pressure.
    rho_p = lin / c2
    acc = np.empty((2, n))
    ax, ay = acc
    L2, use2 = np.empty((n, 3)), np.empty(n, bool)
    pterm_p = np.empty(n)
    sph_ops.particle_terms(rho_p, mass, rho0, c2, np.empty(n), pterm_p)
    csph_ops.acceleration_corrected(x, y, rho_p, pterm_p, vol, mass, off, nb, kid, h, pm, c2,
                                    1e-3, True, np.ones(n, bool), L2, use2, fpair, acc)
    assert np.array_equal(L, L2) and np.array_equal(use, use2)  # fused pass, same matrices
    grad = -(rho0 + rho_p)[:, None] * np.column_stack([ax, ay])
    G = np.array([[0.3, 0.5], [-0.2, 0.9]])
    u = 1.0 + G[0, 0] * x + G[0, 1] * y
    v = -2.0 + G[1, 0] * x + G[1, 1] * y
    d = np.empty(n)
    every = np.arange(n)
    csph_ops.continuity_rate(x, y, u, v, rho, vol, off, nb, fpair, pm, True, L,
                             np.zeros((n, 2)), np.zeros(n), every, d)
    div = -d / (rho0 + rho)
    # the consistent form's fused pass (interior everywhere: corrected at edges too) and its
    # continuity rate with the density diffusion on, fed the linear density's gradients
    L3, use3, g_rho = np.empty((n, 3)), np.empty(n, bool), np.empty((n, 2))
    acc3 = np.empty((2, n))
    ax3, ay3 = acc3
    pterm3 = np.empty(n)
    sph_ops.particle_terms(rho_p, mass, rho0, c2, np.empty(n), pterm3)
    csph_ops.acceleration_consistent(x, y, rho_p, pterm3, vol, mass, off, nb, kid, h, pm, c2,
                                     1e-3, np.ones(n, bool), L3, use3, g_rho, fpair, acc3)
    assert np.array_equal(L3, L2) and np.array_equal(use3, use2)
    grad3 = -(rho0 + rho_p)[:, None] * np.column_stack([ax3, ay3])
    d3 = np.empty(n)
    # diffusion of rho' = rho_p with its own (exact) corrected gradients: D = 0 identically
    csph_ops.continuity_rate(x, y, u, v, rho_p, vol, off, nb, fpair, pm, False, L, g_rho,
                             np.full(n, 0.5), every, d3)
    div3 = -d3 / rho0
    # standard SPH on the same particles (sum-form gradient, difference-form divergence)
    sph_ops.particle_terms(rho_p, mass, rho0, c2, np.empty(n), pterm)
    sph_ops.acceleration(x, y, pterm, mass, off, nb, kid, h, every, fpair, ax, ay)
    grad_sph = -(rho0 + rho_p)[:, None] * np.column_stack([ax, ay])
    sph_ops.continuity_rate(x, y, u, v, rho, vol, off, nb, fpair, rho0, True, every, d)
    div_sph = -d / (rho0 + rho)
    edge = (np.minimum.reduce([x, 2 - x, y, 2 - y]) < 2 * h)
    return dict(grad=grad, div=div, g=g, trG=np.trace(G), use=use, edge=edge,
                grad_sph=grad_sph, div_sph=div_sph, grad3=grad3, div3=div3,
                g_rho=g_rho, g_rho_exact=g / c2)


@pytest.mark.parametrize("delta", [0.0, 0.10])
@pytest.mark.parametrize("kernel", ["cubic", "wendland"])
def test_corrected_operators_exact_for_linear_fields(delta, kernel):
    r = linear_operators(delta, seed=4, kernel=kernel)
    assert r["use"].all()  # every M_i invertible on this patch, corners included
    gn = np.linalg.norm(r["g"])
    assert np.max(np.linalg.norm(r["grad"] - r["g"], axis=1)) <= 1e-10 * gn
    assert np.max(np.abs(r["div"] - r["trG"])) <= 1e-10 * abs(r["trG"])
    # the consistent form: same gradient, and the diffusion leaves the divergence exact
    assert np.max(np.linalg.norm(r["grad3"] - r["g"], axis=1)) <= 1e-10 * gn
    assert np.max(np.linalg.norm(r["g_rho"] - r["g_rho_exact"], axis=1)) <= 1e-10 * gn / 2.0
    assert np.max(np.abs(r["div3"] - r["trG"])) <= 1e-10 * abs(r["trG"])
    # the standard operators are not: at free edges they miss most of the gradient
    err_sph = np.linalg.norm(r["grad_sph"] - r["g"], axis=1) / gn
    assert np.max(err_sph[r["edge"]]) > 0.1
    assert np.max(np.abs(r["div_sph"] - r["trG"])[r["edge"]]) > 0.1 * abs(r["trG"])


def cspm_operators(delta, seed=3, dx=0.1, h_ratio=1.44, vol_jitter=0.1):
    """CSPM [E28] (``cross`` False) and the full-matrix correction (``cross`` True) of the
    gradient of p' = c2 rho' and of the divergence, every particle corrected (interior all
    True) on a square patch, volumes ``dx^2 (1 + U(-vol_jitter, vol_jitter))``."""
    rho0, c2 = 1.2, 2.0
    h = h_ratio * dx
    x, y = regular_lattice(Domain(0, 2, 0, 2), dx)
    if delta:
        x, y = perturb(x, y, np.ones(x.size, bool), delta, dx, seed)
    off, nb = build_csr(x, y, 2 * h)
    kid, n = KERNELS["cubic"].kid, x.size
    pm = one_medium(n, rho0)
    mass = np.full(n, rho0 * dx * dx)
    vol = dx * dx * np.random.default_rng(seed).uniform(1 - vol_jitter, 1 + vol_jitter, n)

    def grad(p, cross):
        rho = p / c2
        acc, L, use, pterm = np.empty((2, n)), np.empty((n, 3)), np.empty(n, bool), np.empty(n)
        sph_ops.particle_terms(rho, mass, rho0, c2, np.empty(n), pterm)
        fpair = np.empty(off[-1])
        csph_ops.acceleration_corrected(x, y, rho, pterm, vol, mass, off, nb, kid, h, pm, c2,
                                        1e-3, cross, np.ones(n, bool), L, use, fpair, acc)
        return -(rho0 + rho)[:, None] * acc.T, L, fpair

    def div(u, v, cross):
        _, L, fpair = grad(np.zeros(n), cross)
        out = np.empty(n)
        csph_ops.continuity_rate(x, y, u, v, np.zeros(n), vol, off, nb, fpair, pm, False, L,
                                 np.zeros((n, 2)), np.zeros(n), np.arange(n), out)
        return -out / rho0

    return x, y, grad, div


@pytest.mark.parametrize("delta", [0.05, 0.10])
def test_cspm_exact_for_fields_varying_along_one_axis(delta):
    """On perturbed layouts CSPM's x-derivative is exact for f = a + b x and its
    y-derivative for f = a + c y, at every particle, edges and corners included (the diagonal
    moments are positive wherever a particle has a neighbour off its own row or column);
    the derivative across the field's direction, and a field varying along both axes, show the
    neglected cross moment: an O(1) relative error that the full matrix does not have."""
    x, y, grad, div = cspm_operators(delta)
    b, c = 0.7, -0.4
    gx, _, _ = grad(3.0 + b * x, False)
    gy, _, _ = grad(3.0 + c * y, False)
    assert np.max(np.abs(gx[:, 0] - b)) <= 1e-12 * abs(b)
    assert np.max(np.abs(gy[:, 1] - c)) <= 1e-12 * abs(c)
    assert np.max(np.abs(div(b * x, np.zeros_like(x), False) - b)) <= 1e-12 * abs(b)
    assert np.max(np.abs(div(np.zeros_like(x), c * y, False) - c)) <= 1e-12 * abs(c)
    # the cross terms: d(b x)/dy = b M_yx / M_yy != 0, and the full matrix gets it right
    assert np.max(np.abs(gx[:, 1])) > 1e-2 * abs(b)
    both, _, _ = grad(3.0 + b * x + c * y, False)
    full, _, _ = grad(3.0 + b * x + c * y, True)
    assert np.max(np.abs(both - [b, c])) > 1e-2 * abs(c)
    assert np.max(np.abs(full - [b, c])) <= 1e-12 * abs(b)


def test_cspm_equals_the_full_matrix_on_the_regular_interior():
    """Where the lattice is symmetric about a particle, ``M_xy`` vanishes up to the round-off
    of its sum, so CSPM's operators equal the full-matrix correction's to round-off (not
    bitwise: the sum of the cancelling terms of ``M_xy`` is a few ulps, not zero); at the
    edges, where the support is one-sided, they differ at the corners. Uniform volumes: in a
    run ``V_j = m_j / rho_j`` varies by ``rho'/rho0`` (about 1e-5 for the Gaussian), and so does
    ``M_xy / M_xx``."""
    x, y, grad, div = cspm_operators(0.0, vol_jitter=0.0)
    rng = np.random.default_rng(1)
    p = np.sin(1.3 * x + 0.4) * np.cos(0.8 * y) + rng.normal(0, 0.1, x.size)
    interior = np.minimum.reduce([x, 2 - x, y, 2 - y]) >= 2 * 1.44 * 0.1 + 1e-9
    g_cspm, L_cspm, _ = grad(p, False)
    g_full, L_full, _ = grad(p, True)
    scale = np.max(np.abs(g_full[interior]))
    assert np.max(np.abs(g_cspm - g_full)[interior]) <= 1e-13 * scale
    assert np.max(np.abs(L_full[interior, 1])) <= 1e-13 * np.max(L_full[interior, 0])
    assert np.max(np.abs(g_cspm - g_full)[~interior]) > 1e-6 * scale  # the corners
    u, v = np.cos(x) * y, np.sin(y - x)
    d_cspm, d_full = div(u, v, False), div(u, v, True)
    assert np.max(np.abs(d_cspm - d_full)[interior]) <= 1e-13 * np.max(np.abs(d_full))


def run(method, dx, t_out, **kw):
    g = GaussianPulse()
    m = get_method(method)(g, resolve_discretisation(g, dx=dx, **kw))
    out = []
    for t in t_out:
        f = m.advance_to(t)
        out.append((error_norms(g, f)["eps_pre"], m.energy()))
    return m, out


def _energy_history(layout: str, delta: float, diffusion=None) -> tuple[object, list[float]]:
    """csph (default form) on the Gaussian pulse at dx 0.12, seed 1, to 0.045 s: the method
    and E(t)/E(0) - 1 at t = 0.005, 0.010, ..., 0.045."""
    g = GaussianPulse()
    m = get_method("csph")(g, resolve_discretisation(g, dx=0.12, layout=layout, delta=delta,
                                                     seed=1, diffusion=diffusion))
    e0 = m.energy()
    rel = []
    for t in np.linspace(0.005, 0.045, 9):
        m.advance_to(t)
        rel.append(m.energy() / e0 - 1)
    return m, rel


@pytest.fixture(scope="module")
def long_runs() -> dict:
    """The default form's energy histories on the regular and the 10 % layout (shared by the
    bound test and the test that the diffusion is needed)."""
    return {(lay, d): _energy_history(lay, d) for lay, d in (("regular", 0.0),
                                                             ("perturbed", 0.10))}


@pytest.mark.parametrize("layout, delta", [("regular", 0.0), ("perturbed", 0.10)])
def test_long_run_energy_bounded(layout, delta, long_runs):
    """The default (consistent) form on the Gaussian pulse to 0.045 s at dx 0.12, C 0.1 (the
    front reaches the free edges at 0.047 s; without the diffusion the 10 % layout grows by
    then, see test_consistent_pair_needs_its_diffusion). Growth bound: E(t)/E(0) - 1 <= 1e-3,
    the leap-frog's bounded oscillation O((C k dx)^2/8) at C 0.1; between samples the energy
    rises by no more than 1e-4 of E(0). Loss bound: the diffusion is a fourth-order
    hyperdiffusion, its damping O(delta h^3 k^4 c0 t) per unit energy; 3 % at dx 0.06 scales
    with h^3 to 24 % at dx 0.12 (results/csph_forms has the measured losses)."""
    m, rel = long_runs[(layout, delta)]
    print(f"csph {layout} dx=0.12: E/E0-1 = {np.round(rel, 6).tolist()}, {m.info}")
    assert max(rel) <= 1e-3
    assert np.all(np.diff(rel) <= 1e-4)
    assert rel[-1] >= -0.24
    assert m.info["n_fallback"] == 0
    # the edge band (support radius 2h = 2.88 dx: 3 rows) of a 267 x 267 cloud is standard
    assert m.info["corrected_fraction"] == pytest.approx((1 - 2 * 3 / 267) ** 2, abs=0.01)


def test_consistent_pair_needs_its_diffusion(long_runs):
    """Without the density diffusion the consistent pair grows on a perturbed layout (its
    non-adjoint part feeds particle noise): more energy at 0.045 s than at the start, where
    the stabilised run (the bound test's) has less. dx 0.12, 10 %, seed 1."""
    _, free = _energy_history("perturbed", 0.10, diffusion=0.0)
    stabilised = long_runs[("perturbed", 0.10)][1]
    print(f"E(0.045)/E(0) - 1: delta 0 {free[-1]:.4f}, delta 0.1 {stabilised[-1]:.4f}")
    assert free[-1] > 1e-2 and stabilised[-1] < 0


def test_adjoint_forms_conserve_energy():
    """The two adjoint pairs are stable by construction: the energy stays within the
    leap-frog's O(dt^2) oscillation through several reflections off the free edges; the
    divergence form also conserves momentum to round-off."""
    g = GaussianPulse()
    for form in ("gradient", "divergence"):
        m = get_method("csph")(g, resolve_discretisation(g, dx=0.24, layout="perturbed",
                                                         delta=0.1, seed=2, correction=form))
        e0 = m.energy()
        m.advance_to(0.2)
        assert abs(m.energy() / e0 - 1) <= 1e-3, form
        assert m.info["diffusion_delta"] == 0.0
    assert m.info["momentum_drift_rel"] <= 1e-13


def test_less_sensitive_to_perturbation_than_sph():
    """csph's 10 %-perturbed error stays closer to its regular-layout error than sph's does
    (dx 0.24, t = 0.04 s, two seeds; results/table9 has dx 0.12 and 0.06 over five seeds)."""
    res = {}
    for method in ("sph", "csph"):
        reg = run(method, 0.24, [0.04])[1][0][0]
        pert = [run(method, 0.24, [0.04], layout="perturbed", delta=0.1, seed=s)[1][0][0]
                for s in (1, 2)]
        res[method] = (reg, np.mean(pert), np.std(pert))
        print(f"{method}: regular {reg:.5f}, 10 % mean {np.mean(pert):.5f} +- {np.std(pert):.5f}")
    ratio = {k: v[1] / v[0] for k, v in res.items()}
    assert ratio["csph"] < ratio["sph"]
    assert res["csph"][1] < res["sph"][1]  # and more accurate there outright
    assert all(v[2] < 0.05 * v[1] for v in res.values())  # seeds agree


def test_bad_correction_refused():
    g = GaussianPulse()
    with pytest.raises(ValueError, match="valid choices: consistent, gradient, divergence, cspm"):
        get_method("csph")(g, resolve_discretisation(g, correction="both"))
    with pytest.raises(ValueError, match="belongs to the consistent csph form"):
        get_method("csph")(g, resolve_discretisation(g, correction="gradient", diffusion=0.1))
    with pytest.raises(ValueError, match="must lie in"):
        get_method("csph")(g, resolve_discretisation(g, diffusion=-1.0))


def test_near_singular_matrices_fall_back_to_standard_operators():
    """Particles on one line (a degenerate neighbourhood: M_i has rank 1) take L_i = I and
    are not counted as corrected; a full 2D patch beside them is corrected everywhere."""
    dx, h = 0.1, 0.144
    x1 = np.arange(20) * dx
    x2, y2 = regular_lattice(Domain(0, 1, 5, 6), dx)
    x, y = np.concatenate([x1, x2]), np.concatenate([np.zeros(20), y2])
    off, nb = build_csr(x, y, 2 * h)
    n = x.size
    L, use = np.empty((n, 3)), np.empty(n, bool)
    csph_ops.correction_matrices(x, y, np.full(n, dx * dx), off, nb, KERNELS["cubic"].kid, h,
                                 1e-3, L, use, np.empty(off[-1]))
    assert not use[:20].any() and np.array_equal(L[:20], np.tile([1.0, 0.0, 1.0], (20, 1)))
    assert use[20:].all()

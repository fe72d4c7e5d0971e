"""rbffd [E68]-[E71]: weights exact for polynomials, antisymmetric on the lattice, the
spectrum with and without hyperviscosity, convergence on the Gaussian pulse, bounded energy,
refusals."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from harness.analysis.norms import error_norms
from methods import resolve_discretisation
from methods.layouts import perturb
from methods.rbffd.solver import RBFFD, operator_matrices, step_matrix
from methods.rbffd.weights import monomial_exponents, stencil_weights
from problems.gaussian import GaussianPulse
from problems.wall import WallPulse

from ..stepping import stepping_peak

#: degree -> (stencil, spline power) of the defaults
STENCILS = {2: (21, 3), 4: (37, 5), 6: (61, 7)}


def _cloud(delta: float, dx: float = 0.1, n: int = 10):
    g = np.arange(-n, n + 1) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    return perturb(X.ravel(), Y.ravel(), np.ones(X.size, bool), delta, dx, 0)


@pytest.mark.parametrize("delta", [0.0, 0.1, 0.25])
@pytest.mark.parametrize("degree", [2, 4, 6])
def test_derivatives_of_every_monomial_exact(degree, delta):
    """[E69]: d/dx and d/dy of every monomial of degree <= d, about an off-node point, are
    exact to 1e-10 relative at the central nodes, on regular and perturbed layouts."""
    dx = 0.1
    x, y = _cloud(delta, dx)
    n, m = STENCILS[degree]
    c = np.flatnonzero((np.abs(x) < 3 * dx) & (np.abs(y) < 3 * dx))
    _, st = cKDTree(np.column_stack([x, y])).query(np.column_stack([x[c], y[c]]), k=n)
    wx, wy = stencil_weights(x, y, st, dx, degree, m, ("x", "y"))
    X, Y = x - 0.05, y + 0.02
    for a, b in monomial_exponents(degree):
        f = X**a * Y**b
        fx = a * X ** max(a - 1, 0) * Y**b
        fy = b * X**a * Y ** max(b - 1, 0)
        for w, exact in ((wx, fx), (wy, fy)):
            num = np.sum(w * f[st], axis=1)
            scale = max(np.max(np.abs(exact[c])), 1.0)
            assert np.max(np.abs(num - exact[c])) <= 1e-10 * scale, (a, b)


@pytest.mark.parametrize("delta", [0.0, 0.1, 0.25])
def test_hyperviscosity_weights_apply_lap3_exactly_to_polynomials(delta):
    """[E70]: the Lap^3 weights (degree 6, r^9, 37 nodes) give Lap^3 of every monomial of
    degree <= 6: ``C(3, a/2) a! b!`` for x^a y^b with a + b = 6, a and b even, else 0. The
    bound is the solve's: condition number (2.5e13 at most at 25 %,
    results/rbffd/conditioning.md) times 2.2e-16, relative to the largest value (6! = 720)."""
    dx = 0.1
    x, y = _cloud(delta, dx)
    c = np.flatnonzero((np.abs(x) < 3 * dx) & (np.abs(y) < 3 * dx))
    _, st = cKDTree(np.column_stack([x, y])).query(np.column_stack([x[c], y[c]]), k=37)
    w, = stencil_weights(x, y, st, dx, 6, 9, ("lap",), 3)
    for a, b in monomial_exponents(6):
        exact = (math.comb(3, a // 2) * math.factorial(a) * math.factorial(b)
                 if a + b == 6 and a % 2 == 0 else 0.0)
        num = np.sum(w * (x**a * y**b)[st], axis=1)
        assert np.max(np.abs(num - exact)) <= 2.5e13 * 2.2e-16 * 720, (a, b)


def test_lattice_weights_are_antisymmetric():
    """On the regular lattice a node's stencil is symmetric, so its d/dx weights are odd:
    ``w(-s) = -w(s)`` to round-off, and they sum to 0."""
    x, y = _cloud(0.0)
    c = np.flatnonzero((x == 0) & (y == 0))
    _, st = cKDTree(np.column_stack([x, y])).query(np.column_stack([x[c], y[c]]), k=37)
    (w,) = stencil_weights(x, y, st, 0.1, 4, 5, ("x",))
    s = np.column_stack([x[st[0]], y[st[0]]])
    partner = cKDTree(s).query(-s)[1]
    assert np.max(np.abs(w[0] + w[0][partner])) <= 1e-12 * np.max(np.abs(w))
    assert abs(w[0].sum()) <= 1e-12 * np.max(np.abs(w))


def test_a_stencil_on_too_few_lines_is_refused_or_marked():
    """Nodes on two lines cannot determine the quadratics ((x - 5)(x - 5.1) vanishes on both
    lines): the system is singular, refused naming the stencil, or, for a caller that retries,
    given NaN weights while the good stencils keep theirs."""
    x, y = _cloud(0.1)
    _, good = cKDTree(np.column_stack([x, y])).query([[0.0, 0.0]], k=21)
    xs = np.concatenate([x, np.repeat([5.0, 5.1], 11)])
    ys = np.concatenate([y, np.tile(np.arange(11) * 0.1, 2)])
    bad = np.arange(x.size, xs.size)[None, :21]
    st = np.concatenate([good, bad])
    with pytest.raises(ValueError, match="node 1 cannot carry degree 2"):
        stencil_weights(xs, ys, st, 0.1, 2, 3, ("x",))
    w, = stencil_weights(xs, ys, st, 0.1, 2, 3, ("x",), singular="nan")
    assert np.isfinite(w[0]).all() and np.isnan(w[1]).all()


def test_scaled_systems_do_not_depend_on_the_spacing():
    """[E69] in coordinates divided by dx: the same cloud at dx 0.1 and 1e-3 gives the same
    condition numbers (to round-off) and weights that scale as 1/dx, so that the conditioning
    stated at one level (docs/rbffd.md) holds at every level."""
    from methods.rbffd.weights import condition_numbers
    x, y = _cloud(0.1)
    _, st = cKDTree(np.column_stack([x, y])).query(np.column_stack([x[:40], y[:40]]), k=37)
    s = 1e-3 / 0.1
    k1, k2 = (condition_numbers(x * f, y * f, st, 0.1 * f, 4, 5) for f in (1.0, s))
    np.testing.assert_allclose(k2, k1, rtol=1e-8)
    (w1,), (w2,) = (stencil_weights(x * f, y * f, st, 0.1 * f, 4, 5, ("x",)) for f in (1.0, s))
    np.testing.assert_allclose(w2 * s, w1, rtol=1e-9, atol=1e-9 * np.abs(w1).max())


def _patch(degree: int, delta: float, hv: str = "on") -> RBFFD:
    g = GaussianPulse(half_width=1.0, b=0.3)
    d = resolve_discretisation(g, dx=0.1, cfl=0.9, layout="perturbed" if delta else "regular",
                               delta=delta, seed=0, degree=degree, hyperviscosity=hv)
    return RBFFD(g, d)


@pytest.mark.parametrize("degree", [2, 4, 6])
def test_spectrum_with_and_without_hyperviscosity(degree):
    """[E70] on a 21 x 21 patch with mirror edges at C 0.9: without hyperviscosity the 10 %
    layout's operator has eigenvalues of positive real part (above 1e-3 c0/dx: what the term
    is for); with it, one step's largest amplification is 1 to round-off at 10 % and within
    1e-8 at 25 %. On the regular lattice the operator is skew: largest real part below
    1e-10 c0/dx."""
    c0_dx = 340.0 / 0.1
    L, _ = operator_matrices(_patch(degree, 0.0, "off"))
    assert np.max(np.linalg.eigvals(L).real) < 1e-10 * c0_dx
    L, _ = operator_matrices(_patch(degree, 0.1, "off"))
    assert np.max(np.linalg.eigvals(L).real) > 1e-3 * c0_dx
    for delta, bound in ((0.1, 1e-12), (0.25, 1e-8)):
        growth = np.max(np.abs(np.linalg.eigvals(step_matrix(_patch(degree, delta))))) - 1
        assert growth < bound, (delta, growth)


@functools.lru_cache(maxsize=None)  # deterministic: tests that share a case share its run
def _eps(dx: float, degree: int = 4, delta: float = 0.0, hv: str = "on", t: float = 0.01):
    # half-width 6: at 0.01 s the ring (c0 t = 3.4 m; p' below 1e-7 A beyond 2.5 m of it)
    # meets no edge, so the error is the scheme's alone
    g = GaussianPulse(half_width=6.0)
    d = resolve_discretisation(g, dx=dx, cfl=0.9, layout="perturbed" if delta else "regular",
                               delta=delta, seed=0, degree=degree, hyperviscosity=hv)
    return error_norms(g, RBFFD(g, d).advance_to(t))["eps_pre"]


DXS = [0.12, 0.09, 0.06]
#: degree 2 is pre-asymptotic at dx 0.12 (4.2 points per half-width): one level finer
DXS2 = [0.09, 0.06, 0.045]


@pytest.mark.parametrize("delta", [0.0, 0.1])
def test_degree_4_converges_at_order_3_5(order, delta):
    """Gaussian pulse, eps_pre at 0.01 s, C 0.9: the least-squares order of degree 4 over
    dx 0.12, 0.09, 0.06 (4.2 to 8.3 points per half-width) is at least 3.5 on the regular and
    the 10 % layout."""
    eps = [_eps(dx, 4, delta) for dx in DXS]
    assert order(DXS, eps) >= 3.5, eps
    assert eps[0] > eps[1] > eps[2]


def test_degree_2_converges_at_order_1_8(order):
    """Degree 2 on the 10 % layout over dx 0.09, 0.06, 0.045 (5.6 to 11 points per
    half-width): order at least 1.8."""
    eps = [_eps(dx, 2, 0.1) for dx in DXS2]
    assert order(DXS2, eps) >= 1.8, eps


def test_quarter_perturbation_within_twice_the_tenth():
    """Degree 4 at dx 0.09: the 25 % layout's error within 2x of the 10 % one's."""
    assert _eps(0.09, 4, 0.25) <= 2 * _eps(0.09, 4, 0.1)


def test_hyperviscosity_costs_no_accuracy():
    """[E70] changes eps_pre by less than 1 % on the regular lattice (where the operator is
    stable without it)."""
    a, b = _eps(0.12, 4, 0.0, "on"), _eps(0.12, 4, 0.0, "off")
    assert abs(a / b - 1) < 0.01


def _volumes(m: RBFFD) -> np.ndarray:
    """Each node's area: its Voronoi cell among the nodes and their mirror images (the mirror
    lines are then cell boundaries), the half inside the domain for a node on an edge."""
    from scipy.spatial import ConvexHull, Voronoi

    from methods.rbffd.solver import _mirror_ghosts
    gx, gy, *_ = _mirror_ghosts(m.x, m.y, m.mirrors, 4 * m.disc.dx, m.disc.dx)
    # the edge nodes' own images were dropped (they coincide); put them back for the cells
    vor = Voronoi(np.column_stack([np.concatenate([m.x, gx]), np.concatenate([m.y, gy])]))
    V = np.array([ConvexHull(vor.vertices[vor.regions[vor.point_region[i]]]).volume
                  for i in range(m.x.size)])
    on = sum(np.abs((m.x - p[0]) * n[0] + (m.y - p[1]) * n[1]) < 1e-9 for p, n in m.mirrors)
    return V / 2.0**on


def _energy(m: RBFFD, V: np.ndarray) -> float:
    med = m.problem.medium
    return float(np.sum(V * (m.p**2 / (med.rho0 * med.c0**2) + med.rho0 * (m.u**2 + m.v**2))))


def test_long_run_on_the_quarter_layout_keeps_the_energy_bounded():
    """Ten times the Gaussian's last output time (0.4 s, about 1500 steps at C 0.9, c0 t =
    136 m on a 4 m box with mirror edges: the pulse crosses it 34 times) on the 25 % layout:
    the energy (unweighted node sums, so within the perturbed layout's quadrature error of its
    true value) never rises above its value at the first output time by more than 1e-3, and
    ends within 10 % of it: no growth, and the hyperviscosity takes little."""
    g = GaussianPulse(half_width=2.0, b=0.5)
    m = RBFFD(g, resolve_discretisation(g, dx=0.1, cfl=0.9, layout="perturbed", delta=0.25,
                                        seed=1))
    V = _volumes(m)
    es = []
    for k in range(1, 11):
        m.advance_to(0.04 * k)
        es.append(_energy(m, V))
    assert max(es) <= es[0] * (1 + 1e-3), es
    assert es[-1] >= 0.9 * es[0], es


@pytest.mark.parametrize("degree", [2, 4, 6])
def test_stable_at_095_of_the_limit_and_refused_beyond(degree):
    """The documented limit: 400 steps at 0.95 of it on the 25 % layout stay bounded; 1 %
    beyond it is refused before any work."""
    g = GaussianPulse(half_width=2.0, b=0.5)
    d = resolve_discretisation(g, dx=0.1, cfl=0.5, degree=degree)
    lim = RBFFD.cfl_limit(d)
    m = RBFFD(g, resolve_discretisation(g, dx=0.1, cfl=0.95 * lim, layout="perturbed",
                                        delta=0.25, seed=2, degree=degree))
    V = _volumes(m)
    e0 = _energy(m, V)
    m.advance_to(400 * m.disc.dt)
    assert _energy(m, V) <= e0 * (1 + 1e-3)
    with pytest.raises(ValueError, match="limit"):
        RBFFD(g, resolve_discretisation(g, dx=0.1, cfl=1.01 * lim, degree=degree))


def test_stepping_allocates_nothing():
    g = GaussianPulse(half_width=2.0)
    m = RBFFD(g, resolve_discretisation(g, dx=0.1, cfl=0.9))
    assert stepping_peak(m) < 64 * 1024


@pytest.mark.parametrize("opts, match", [
    ({"degree": 4, "stencil": 14}, "minimum is 15"),
    ({"degree": 2, "phs": 4}, "odd"),
    ({"degree": 3}, "valid choices"),
])
def test_bad_options_refused_before_any_work(opts, match):
    g = GaussianPulse()
    with pytest.raises(ValueError, match=match):
        RBFFD(g, resolve_discretisation(g, dx=0.24, cfl=0.5, **opts))


@pytest.mark.parametrize("name, match", [("cylinder", "radius"),
                                         ("fluid-cylinder", "material regions"),
                                         ("interface", "material regions")])
def test_curved_walls_and_media_refused_with_the_reason(name, match):
    """Material regions; a disc too small for the mirror images of a stencil's reach (the
    cylinder's radius 0.5 m against sqrt(37 / pi) 0.24 m = 0.82 m)."""
    from problems import get_problem
    pb = get_problem(name)
    with pytest.raises(ValueError, match=match):
        RBFFD(pb, resolve_discretisation(pb, dx=0.24, cfl=0.5))


WALL_DXS = [0.12, 0.09, 0.06]


def _wall_eps(dx: float, layout: str = "perturbed", delta: float = 0.1) -> float:
    pb = WallPulse(half_width=6.0, theta=30.0)
    m = RBFFD(pb, resolve_discretisation(pb, dx=dx, cfl=0.9, layout=layout, delta=delta,
                                         seed=0))
    return error_norms(pb, m.advance_to(0.01))["eps_pre"]


def test_wall_at_30_degrees_converges_at_order_3_5(order):
    """The pulse beside a rigid wall at 30 degrees [E30], the wall by mirror ghosts (p even,
    the normal velocity odd through ``I - 2 n n^T``: exact for a plane): eps_pre at 0.01 s (the
    reflection under way; half-width 6, so the ring meets no edge) falls at order >= 3.5 over
    dx 0.12, 0.09, 0.06 on the 10 % perturbed cut lattice, as on the free pulse; at dx 0.06 the
    cut lattice and the body-fitted layout are within 10 % of it (measured: 1.06x, 1.06x)."""
    eps = [_wall_eps(dx) for dx in WALL_DXS]
    assert order(WALL_DXS, eps) >= 3.5, eps
    for layout in ("regular", "fitted"):
        assert abs(_wall_eps(0.06, layout, 0.0) / eps[-1] - 1) < 0.1, layout


def test_mirror_ghosts_are_exact_images():
    """Every ghost of the 30-degree wall's 10 % cloud is the reflection of its source across
    the wall or an edge (``x - 2 ((x - p).n) n``) and carries ``I - 2 n n^T`` (or a product of
    two, in a corner); no ghost lies within dx/4 of a node or of another ghost."""
    from methods.rbffd.solver import _mirror_ghosts
    pb = WallPulse(half_width=3.0, theta=30.0, d=2.0, b=0.3)
    m = RBFFD(pb, resolve_discretisation(pb, dx=0.1, cfl=0.9, layout="perturbed", delta=0.1,
                                         seed=0))
    gx, gy, src, mk, R = _mirror_ghosts(m.x, m.y, m.mirrors, 0.6, 0.1)
    G, S = np.column_stack([gx, gy]), np.column_stack([m.x[src], m.y[src]])
    def reflect(P, p, n):
        return P - 2 * np.outer((P - p) @ n, n)

    def house(n):
        return np.eye(2) - 2 * np.outer(n, n)

    def matches(img, Rm):
        return (np.hypot(*(img - G).T) < 1e-12) & np.all(np.abs(R[mk] - Rm.ravel()) < 1e-12,
                                                          axis=1)
    hit = np.zeros(gx.size, bool)
    for pa, na in m.mirrors:
        hit |= matches(reflect(S, pa, na), house(na))
        for pb_, nb in m.mirrors:  # corners: two reflections
            hit |= matches(reflect(reflect(S, pa, na), pb_, nb), house(nb) @ house(na))
    assert hit.all() and (mk > 0).all()
    assert np.any(np.abs(R[:, 1]) > 0.5)  # the oblique wall's map mixes u and v
    tree = cKDTree(np.column_stack([m.x, m.y]))
    assert tree.query(G)[0].min() > 0.025
    assert cKDTree(G).query(G, k=2)[0][:, 1].min() > 0.025


@pytest.mark.parametrize("theta, layout", [(30.0, "fitted"), (45.0, "perturbed")])
def test_oblique_wall_meeting_a_truncated_edge_grows_nothing(theta, layout):
    """Where an oblique wall meets a mirror edge the two images close into no layout of the
    symmetric problem, and on a 3.2 m patch one step's largest amplification is 1 + 4e-4
    (45, 10 %) to 1 + 7e-3 (30, fitted) without the corner sponge (measured); with it, 1 to
    round-off."""
    pb = WallPulse(half_width=1.6, theta=theta, d=0.6, b=0.15)
    m = RBFFD(pb, resolve_discretisation(pb, dx=0.1, cfl=0.9, layout=layout, delta=0.1,
                                         seed=0))
    assert m._sponge.size > 0
    growth = np.max(np.abs(np.linalg.eigvals(step_matrix(m)))) - 1
    assert growth < 1e-12, growth


def test_nodes_without_ghosts_take_the_same_sums_without_the_mirror_map():
    """The kernels skip the mirror map at nodes whose stencil holds no ghost: marking every
    node as holding an image (the general path, the identity map at real entries) gives the same
    stage and hyperviscosity to the last bit on the 30-degree wall's 10 % cloud."""
    from methods.rbffd import ops
    pb = WallPulse(half_width=3.0, theta=30.0, d=2.0, b=0.3)
    m = RBFFD(pb, resolve_discretisation(pb, dx=0.1, cfl=0.9, layout="perturbed", delta=0.1,
                                         seed=0))
    assert 0 < m.flags.sum() < m.flags.size
    q = np.random.default_rng(3).standard_normal(m.q.shape)
    outs = []
    cr = m.corr
    for flags in (m.flags, np.ones_like(m.flags)):
        acc, out, hv = np.zeros_like(q), np.zeros_like(q), np.zeros_like(q)
        ops.rk4_stage(q, m.idx, m.wx, m.wy, m.mirror, flags, cr.ptr, cr.col, cr.cx, cr.cy, m.R,
                      m.c, q, acc, out, 0.1, 0.2, True)
        ops.hyperviscosity(q, m.idx, m.wh, m.mirror, flags, m.R, 0.3, m.m, hv)
        outs.append((acc, out, hv))
    for a, b in zip(*outs):
        assert np.array_equal(a, b)


def test_plane_wave_from_its_driven_nodes_converges_at_order_4(order):
    """The published plane wave [E20] driven from x <= 0 (the driven nodes set from the exact
    solution at every RK4 stage's time, also before the hyperviscosity; a relaxation band
    beside them), its side rows computed between mirror edges: eps_pre at 45 ms over dx 0.1
    and 0.05 falls at order >= 3.5, and the 10 % and 25 % layouts' errors at dx 0.05 are
    within 10 % of the regular one's."""
    from problems.plane_wave import PlaneWave
    pw = PlaneWave()

    def eps(dx, **kw):
        m = RBFFD(pw, resolve_discretisation(pw, dx=dx, cfl=0.9, **kw))
        return error_norms(pw, m.advance_to(0.045))["eps_pre"]
    dxs = [0.1, 0.05]
    e = [eps(dx) for dx in dxs]
    assert order(dxs, e) >= 3.5, e
    for delta in (0.1, 0.25):
        assert eps(0.05, layout="perturbed", delta=delta, seed=0) <= 1.1 * e[1]


def test_driven_strip_with_its_relaxation_band_is_stable():
    """Beside the driven strip, on the 25 % layout (seed 0, dx 0.05), the operator has modes
    that grow by 3.5e-2 a step at C 0.9; with the relaxation band the step's largest
    amplification over the nodes that are not driven is 1 within 1e-8."""
    from problems.plane_wave import PlaneWave
    pw = PlaneWave(x_max=0.5)
    m = RBFFD(pw, resolve_discretisation(pw, dx=0.05, cfl=0.9, layout="perturbed", delta=0.25,
                                         seed=0))
    assert np.max(np.abs(np.linalg.eigvals(step_matrix(m)))) - 1 < 1e-8
    m._relax = m._relax[:0]  # the same cloud without the band
    assert np.max(np.abs(np.linalg.eigvals(step_matrix(m)))) - 1 > 1e-3


@pytest.mark.parametrize("degree", [2, 4, 6])
def test_dispersion_analysis_predicts_a_standing_mode_to_round_off(degree):
    """On the regular lattice between mirror edges every stencil is the infinite lattice's, so
    ``cos(k (x - x0))`` is an eigenmode: after n steps (hyperviscosity off) it is
    ``amp^n cos(omega n dt)`` times itself, with omega and amp from the dispersion module (the
    method's symbol, RK4's time symbol and gain), to round-off."""
    from harness.analysis.dispersion import omega_numerical
    g = GaussianPulse(half_width=1.2, b=0.3)
    d = resolve_discretisation(g, dx=0.1, cfl=0.9, degree=degree, hyperviscosity="off")
    m = RBFFD(g, d)
    k, n = math.pi * 5 / 2.4, 50  # 5 half-wavelengths across the 2.4 m patch
    mode = np.cos(k * (m.x + 1.2))
    m.q[:] = 0.0
    m.q[:, 0] = mode
    m.advance_to(n * d.dt)
    om, amp = omega_numerical("rbffd", d, np.array([k]), np.array([0.0]), g.c0)
    assert amp[0] ** n < 1.0 - 1e-3  # RK4 damps this mode measurably over 50 steps
    assert np.max(np.abs(m.p - mode * amp[0] ** n * np.cos(om[0] * n * d.dt))) < 1e-12

"""rbffd's wall nodes with pressure ghosts [E72]: body-fitted and cut layouts with nodes on a
curved wall, the weights exact for polynomials up to the wall, the folded gradient exact for
fields with dp/dn = 0 and convergent on others, u . n = 0 kept, the spectrum of a small cloud
around a cylinder, and nothing radiated by the closure at early times."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from harness.analysis.fits import loglog_slope
from methods import resolve_discretisation
from methods.rbffd.closure import gradient_stencils
from methods.rbffd.solver import RBFFD, step_matrix
from methods.rbffd.weights import monomial_exponents, stencil_weights
from problems.cylinder import CylinderPulse
from problems.wall import WallPulse


class _SmallCylinder(CylinderPulse):
    """The workshop cylinder in a box too small for its output times: for clouds whose
    operator is studied, not for runs to c0 t = 10."""

    def __post_init__(self) -> None:
        pass


def _cylinder(dx: float, layout: str = "fitted", delta: float = 0.0, seed: int = 0,
              degree: int = 4, half_width: float = 1.6, wall: str = "ghost", **opts) -> RBFFD:
    pb = _SmallCylinder(half_width=half_width, source_x=1.15, b=0.08)
    d = resolve_discretisation(pb, dx=dx, cfl=0.9, layout=layout, delta=delta, seed=seed,
                               degree=degree, rbffd_wall=wall, **opts)
    return RBFFD(pb, d)


def _gradient(m: RBFFD, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The stepping's pressure gradient (shared stencils and the folded ghosts) of nodal p."""
    gx = np.sum(m.wx * p[m.idx.astype(np.int64)], axis=1)
    gy = np.sum(m.wy * p[m.idx.astype(np.int64)], axis=1)
    cr = m.corr
    r = np.repeat(np.arange(m.x.size), np.diff(cr.ptr))
    gx += np.bincount(r, cr.cx * p[cr.col.astype(np.int64)], m.x.size)
    gy += np.bincount(r, cr.cy * p[cr.col.astype(np.int64)], m.x.size)
    return gx, gy


LAYOUTS = [("fitted", 0.0), ("regular", 0.0), ("perturbed", 0.1)]


@pytest.mark.parametrize("layout, delta", LAYOUTS)
def test_nodes_on_the_wall_half_a_spacing_apart(layout, delta):
    """Wall nodes on the circle at arc spacing closest to dx (they stay there on the
    perturbed layout), every node at least dx/2 from the next, none in the solid."""
    m = _cylinder(0.1, layout, delta)
    r = np.hypot(m.x, m.y)
    assert m.wall.size == round(2 * math.pi * 0.5 / 0.1)
    assert np.allclose(r[m.wall], 0.5, atol=1e-12)
    assert r.min() >= 0.5 - 1e-12
    P = np.column_stack([m.x, m.y])
    assert cKDTree(P).query(P, k=2)[0][:, 1].min() >= 0.05 - 1e-12
    assert np.allclose(m.normal, np.column_stack([m.x[m.wall], m.y[m.wall]]) / 0.5)


@pytest.mark.parametrize("layout, delta", LAYOUTS)
@pytest.mark.parametrize("degree", [2, 4])
def test_near_wall_stencils_are_exact_for_every_monomial(layout, delta, degree):
    """The wall nodes' gradient stencils with their ghosts and the one-sided shared stencils
    near the wall differentiate every monomial of degree <= the degree exactly (1e-9
    relative)."""
    m = _cylinder(0.1, layout, delta, degree=degree)
    near = np.flatnonzero(np.hypot(m.x, m.y) < 0.5 + 4 * 0.1)
    gx, gy, *_ = __import__("methods.rbffd.solver", fromlist=["_mirror_ghosts"])._mirror_ghosts(
        m.x, m.y, m.mirrors, 0.7, 0.1)
    X, Y = np.concatenate([m.x, gx]), np.concatenate([m.y, gy])
    _, st = cKDTree(np.column_stack([X, Y])).query(np.column_stack([m.x, m.y]), k=m.idx.shape[1])
    XX, YY, sw = gradient_stencils(X, Y, st, m.wall, m.normal, 0.1)
    phs = m.opts.resolved()[1]
    for S, XA, YA in ((st[near], X, Y), (sw, XX, YY)):
        wx, wy = stencil_weights(XA, YA, S, 0.1, degree, phs, ("x", "y"))
        cx, cy = XA[S[:, 0]], YA[S[:, 0]]
        for a, b in monomial_exponents(degree):
            f = (XA - 0.3)**a * (YA + 0.2)**b
            ex = a * (cx - 0.3)**max(a - 1, 0) * (cy + 0.2)**b
            ey = b * (cx - 0.3)**a * (cy + 0.2)**max(b - 1, 0)
            scale = 1.0 + np.abs(wx * f[S]).sum(axis=1)
            assert np.max(np.abs((wx * f[S]).sum(axis=1) - ex) / scale) < 1e-9
            assert np.max(np.abs((wy * f[S]).sum(axis=1) - ey) / scale) < 1e-9


def _neumann_field(x, y):
    """p = (r^2 - a^2)^2 + 3, of degree 4 with dp/dr = 0 at r = a, and its gradient."""
    s = x**2 + y**2 - 0.25
    return s**2 + 3, 4 * s * x, 4 * s * y


@pytest.mark.parametrize("layout, delta", LAYOUTS)
def test_folded_gradient_is_exact_for_a_field_with_zero_normal_derivative(layout, delta):
    """A degree-4 field with dp/dn = 0 on the wall: the ghosts' folded values are its own
    (the Neumann stencil is exact for it), so the stepping's gradient is exact at every node
    to 1e-9 relative, and its normal part at the wall nodes is 0 to round-off (u . n stays
    0 there)."""
    m = _cylinder(0.1, layout, delta)
    p, ex, ey = _neumann_field(m.x, m.y)
    gx, gy = _gradient(m, p)
    scale = np.max(np.hypot(ex, ey))
    far = np.abs(m.x) < 1.0  # the mirror edges see the field's images, not the field
    far &= np.abs(m.y) < 1.0
    assert np.max(np.hypot(gx - ex, gy - ey)[far]) < 1e-9 * scale
    gn = m.normal[:, 0] * gx[m.wall] + m.normal[:, 1] * gy[m.wall]
    q = np.random.default_rng(0).standard_normal(m.x.size)  # any field at all
    qx, qy = _gradient(m, q)
    qn = m.normal[:, 0] * qx[m.wall] + m.normal[:, 1] * qy[m.wall]
    assert np.max(np.abs(gn)) < 1e-10 * scale
    assert np.max(np.abs(qn)) < 1e-10 * np.max(np.hypot(qx, qy))


@functools.lru_cache(maxsize=None)
def _wall_gradient_error(dx: float, layout: str, degree: int) -> float:
    """Max error of the stepping's gradient within 3 dx of the wall for a smooth field with
    dp/dn = 0 on it: p = cos(k (r - a)) cos(2 theta), k = 4."""
    m = _cylinder(dx, layout, degree=degree)
    x, y = m.x, m.y
    r = np.hypot(x, y)
    c2 = (x**2 - y**2) / r**2
    k = 4.0
    g, dg = np.cos(k * (r - 0.5)), -k * np.sin(k * (r - 0.5))
    p = g * c2
    # d cos(2 theta)/dx = 4 x y^2 / r^4, d/dy = -4 x^2 y / r^4
    ex = dg * x / r * c2 + g * 4 * x * y**2 / r**4
    ey = dg * y / r * c2 - g * 4 * x**2 * y / r**4
    gx, gy = _gradient(m, p)
    near = r < 0.5 + 3 * dx
    return float(np.max(np.hypot(gx - ex, gy - ey)[near]))


@pytest.mark.parametrize("layout", ["fitted", "regular"])
@pytest.mark.parametrize("degree", [2, 4])
def test_closure_gradient_converges_at_degree_minus_one(layout, degree):
    """The closure's consistency beside the wall: the folded gradient of a smooth field with
    dp/dn = 0 converges at order >= degree - 1 (least squares over dx 0.1, 0.05, 0.025)."""
    dxs = [0.1, 0.05, 0.025]
    order = loglog_slope(dxs, [_wall_gradient_error(d, layout, degree) for d in dxs])
    assert order >= degree - 1, order


@pytest.mark.parametrize("layout, delta", LAYOUTS)
def test_curved_mirror_images_lie_on_the_normals_inside_the_wall(layout, delta):
    """The second-order closure [E72]: each image of a node d from the wall lies d inside
    it on the node's normal and maps the velocity by I - 2 n n^T (the normal part odd, the
    tangential even); no node lies nearer to the wall than ``CURVED_GAP`` dx (the fitted
    layers lie at (k + 1/2) dx)."""
    from methods.rbffd.solver import CURVED_GAP, _mirror_ghosts
    m = _cylinder(0.05, layout, delta, wall="mirror")
    r = np.hypot(m.x, m.y)
    assert m.wall.size == 0 and r.min() - 0.5 >= CURVED_GAP * 0.05 * (1 - 1e-9)
    gx, gy, src, mk, R = _mirror_ghosts(m.x, m.y, m.mirrors, 0.3, 0.05,
                                        [o.shape for o in m.problem.geometry.obstacles])
    inside = np.hypot(gx, gy) < 0.5
    assert inside.sum() > 0
    g, s_, k = np.column_stack([gx, gy])[inside], src[inside], mk[inside]
    rs = r[s_]
    n = np.column_stack([m.x[s_], m.y[s_]]) / rs[:, None]
    assert np.allclose(np.hypot(*g.T), 1.0 - rs, atol=1e-12)  # d inside: radius 2a - r
    assert np.allclose(np.sum(g * n, axis=1), 1.0 - rs, atol=1e-12)  # on the same normal
    u = np.random.default_rng(1).standard_normal((k.size, 2))
    mapped = np.einsum("kij,kj->ki", R[k].reshape(-1, 2, 2), u)
    un, mn = np.sum(u * n, axis=1), np.sum(mapped * n, axis=1)
    assert np.allclose(mn, -un, atol=1e-12)
    assert np.allclose(mapped - mn[:, None] * n, u - un[:, None] * n, atol=1e-12)


@functools.lru_cache(maxsize=None)
def _mirror_gradient_error(dx: float, layout: str) -> float:
    """Max error of the stepping's gradient within 3 dx of the wall, with the curved mirror
    images, for a field with dp/dn = 0 that is not even across the wall:
    p = (cos(k s) + sin(k s)^3) cos(2 theta), s = r - a, k = 4 (its third derivative in s
    jumps there)."""
    m = _cylinder(dx, layout, wall="mirror")
    x, y = m.x, m.y
    r = np.hypot(x, y)
    c2 = (x**2 - y**2) / r**2
    k, s = 4.0, r - 0.5
    g = np.cos(k * s) + np.sin(k * s) ** 3
    dg = -k * np.sin(k * s) + 3 * k * np.sin(k * s) ** 2 * np.cos(k * s)
    ex = dg * x / r * c2 + g * 4 * x * y**2 / r**4
    ey = dg * y / r * c2 - g * 4 * x**2 * y / r**4
    gx, gy = _gradient(m, g * c2)
    near = r < 0.5 + 3 * dx
    return float(np.max(np.hypot(gx - ex, gy - ey)[near]))


@pytest.mark.parametrize("layout", ["fitted", "regular"])
def test_curved_mirror_gradient_is_second_order(layout):
    """The images extend p evenly across the wall, exact to O(s^3) for dp/dn = 0 (the odd
    part of p starts at s^3): the values the stencils see beside the wall are off by
    O(dx^3), their gradient by O(dx^2), whatever the degree (least squares over dx 0.1 to
    0.0125: the order within 0.25 of 2; the cut lattice's distances to the wall change from
    level to level, so its pairwise orders scatter, 1.5-3.1)."""
    dxs = [0.1, 0.05, 0.025, 0.0125]
    order = loglog_slope(dxs, [_mirror_gradient_error(d, layout) for d in dxs])
    assert abs(order - 2.0) < 0.25, order


def test_straight_wall_closure_keeps_the_order(order):
    """The closure on the 30-degree wall [E30] (wall nodes and pressure ghosts instead of the
    mirror images; the edges stay mirrors): eps_pre at 0.01 s falls at order >= 3.5 over dx
    0.12, 0.09, 0.06 on the 10 % layout, as with the mirror images, and at dx 0.06 the two
    closures are within 10 % of each other."""
    from harness.analysis.norms import error_norms
    from tests.accuracy.test_rbffd import WALL_DXS, _wall_eps

    def eps(dx):
        pb = WallPulse(half_width=6.0, theta=30.0)
        m = RBFFD(pb, resolve_discretisation(pb, dx=dx, cfl=0.9, layout="perturbed",
                                             delta=0.1, seed=0, rbffd_wall="ghost"))
        return error_norms(pb, m.advance_to(0.01))["eps_pre"]
    e = [eps(dx) for dx in WALL_DXS]
    assert order(WALL_DXS, e) >= 3.5, e
    assert abs(e[-1] / _wall_eps(0.06) - 1) < 0.1


def test_the_closure_radiates_nothing_before_the_pulse_arrives():
    """Until c0 t = 2 the pulse's centre is still 7.5 b from the wall, where the exact p' is
    below 1e-16. What reaches the wall nodes by then (D/20) is the bulk's own precursor (the
    hyperviscosity and the stencils spread a little of the pulse ahead of c0 t, on every side
    of it): no larger than in the free field at the same distance from the source, away from
    the cylinder, so the closure adds nothing of its own (the fitted layout; on the 10 % one
    the bulk's precursor is itself 2e-6 there, docs/rbffd.md)."""
    layout, delta = "fitted", 0.0
    pb = CylinderPulse()
    m = RBFFD(pb, resolve_discretisation(pb, dx=0.05, cfl=0.9, layout=layout, delta=delta,
                                         seed=0, rbffd_wall="ghost"))
    m.advance_to(1.5 / pb.c0)
    early = float(np.max(np.abs(m.p[m.wall])))
    m.advance_to(2.0 / pb.c0)
    wall = float(np.max(np.abs(m.p[m.wall])))
    d = np.hypot(m.x - pb.source_x, m.y)
    free = (np.abs(d - (pb.source_x - pb.radius)) < 0.05) & (np.hypot(m.x, m.y) > 2.0)
    assert wall <= float(np.max(np.abs(m.p[free]))), wall
    assert early < 1e-10 and wall < 1e-9, (early, wall)


def test_energy_stays_bounded_to_c0t_30_on_the_tenth_layout():
    """D/20 on the 10 % layout to c0 t = 30 (three times the study's last time, 670 steps at
    C 0.9): the energy never rises above its initial value by more than 1e-3 (the edges are
    rigid mirrors, the hyperviscosity only takes)."""
    pb = CylinderPulse()
    m = RBFFD(pb, resolve_discretisation(pb, dx=0.05, cfl=0.9, layout="perturbed", delta=0.1,
                                         seed=0, rbffd_wall="ghost"))
    e0 = m.energy()
    es = []
    for k in range(1, 7):
        m.advance_to(5.0 * k / pb.c0)
        es.append(m.energy() / e0)
    assert max(es) <= 1 + 1e-3, es

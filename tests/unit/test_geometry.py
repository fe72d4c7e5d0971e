"""Declarative geometry (problems/geometry.py): exact signed distances, normals, projections."""
import dataclasses
import math

import numpy as np
import pytest
from matplotlib.path import Path

from problems import GaussianPulse, Medium, PlaneWave
from problems.geometry import Disc, Geometry, HalfPlane, MaterialRegion, Obstacle, Polygon, Shape

# exact geometric identities hold to a few ulps of the coordinates (all O(1) here)
TOL = 1e-12

SQUARE = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))  # counter-clockwise
L_SHAPE = ((0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0))  # reflex (1, 1)


def star(n: int = 5, r_out: float = 1.0, r_in: float = 0.5, centre=(0.3, -0.2)):
    """Non-convex star polygon, counter-clockwise."""
    ang = np.pi / 2 + np.pi * np.arange(2 * n) / n
    r = np.where(np.arange(2 * n) % 2 == 0, r_out, r_in)
    return tuple(zip(centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang)))


def orientations(vertices):
    return [pytest.param(vertices, id="ccw"), pytest.param(tuple(reversed(vertices)), id="cw")]


def off_medial_points(vertices, delta):
    """Points at distance delta from a polygon whose nearest feature is known, independently.

    Edge points ``a + t e +- delta n`` (t in 1/4, 1/2, 3/4) and, at each vertex, the point at
    distance delta along the bisector of the edge normals on the side where the vertex is the
    nearest feature (outside at convex vertices, inside at reflex ones). delta must be small
    against the feature size. Returns x, y, sd, nx, ny.
    """
    v = np.asarray(vertices, dtype=float)
    e = np.roll(v, -1, axis=0) - v
    area2 = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    ccw = 1.0 if area2 > 0 else -1.0
    n = ccw * np.stack([e[:, 1], -e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]
    rows = []
    for i in range(len(v)):
        for t in (0.25, 0.5, 0.75):
            for s in (-1.0, 1.0):
                p = v[i] + t * e[i] + s * delta * n[i]
                rows.append((p[0], p[1], s * delta, n[i, 0], n[i, 1]))
        e_prev, n_prev = e[i - 1], n[i - 1]
        b = (n_prev + n[i]) / np.linalg.norm(n_prev + n[i])
        convex = ccw * (e_prev[0] * e[i, 1] - e_prev[1] * e[i, 0]) > 0
        s = 1.0 if convex else -1.0
        p = v[i] + s * delta * b
        rows.append((p[0], p[1], s * delta, b[0], b[1]))
    return tuple(np.array(c) for c in zip(*rows))


def fd_gradient(shape: Shape, x, y, h: float):
    gx = (shape.signed_distance(x + h, y) - shape.signed_distance(x - h, y)) / (2 * h)
    gy = (shape.signed_distance(x, y + h) - shape.signed_distance(x, y - h)) / (2 * h)
    return gx, gy


# ---------------------------------------------------------------- known points


def test_half_plane_known_points():
    hp = HalfPlane((1.0, 2.0), (3.0, 4.0))
    assert hp.normal == pytest.approx((0.6, 0.8), abs=1e-16)
    x = np.array([4.0, -2.0, 5.0, 1.0])
    y = np.array([6.0, -2.0, -1.0, 2.0])
    np.testing.assert_allclose(hp.signed_distance(x, y), [5.0, -5.0, 0.0, 0.0], rtol=0, atol=TOL)
    assert hp.contains(x, y).tolist() == [False, True, True, True]
    nx, ny = hp.outward_normal(x, y)
    np.testing.assert_allclose(nx, 0.6, rtol=0, atol=TOL)
    np.testing.assert_allclose(ny, 0.8, rtol=0, atol=TOL)
    cx, cy = hp.closest_point(4.0, 6.0)
    np.testing.assert_allclose([cx, cy], [1.0, 2.0], rtol=0, atol=TOL)


def test_disc_known_points():
    d = Disc((1.0, -1.0), 2.0)
    x = np.array([1.0, 4.0, 1.0, 1.0 + 2 * math.cos(0.3), 1.5])
    y = np.array([-1.0, 3.0, 1.0, -1.0 + 2 * math.sin(0.3), -1.0])
    np.testing.assert_allclose(d.signed_distance(x, y), [-2.0, 3.0, 0.0, 0.0, -1.5],
                               rtol=0, atol=TOL)
    nx, ny = d.outward_normal(x[1:], y[1:])
    np.testing.assert_allclose(nx, [0.6, 0.0, math.cos(0.3), 1.0], rtol=0, atol=TOL)
    np.testing.assert_allclose(ny, [0.8, 1.0, math.sin(0.3), 0.0], rtol=0, atol=TOL)
    # the centre is the whole medial axis: any unit normal, with x = c + sd n
    nx, ny = d.outward_normal(1.0, -1.0)
    cx, cy = d.closest_point(1.0, -1.0)
    assert math.hypot(nx, ny) == pytest.approx(1.0, abs=TOL)
    np.testing.assert_allclose([cx - 2.0 * nx, cy - 2.0 * ny], [1.0, -1.0], rtol=0, atol=TOL)


@pytest.mark.parametrize("verts", orientations(SQUARE))
def test_square_known_points(verts):
    sq = Polygon(verts)
    # x, y, sd, nx, ny: inside, edge regions, vertex regions, on an edge
    cases = np.array([
        (0.5, 0.25, -0.25, 0.0, -1.0),
        (0.9, 0.6, -0.1, 1.0, 0.0),
        (0.5, -0.3, 0.3, 0.0, -1.0),
        (1.3, 0.5, 0.3, 1.0, 0.0),
        (0.2, 1.7, 0.7, 0.0, 1.0),
        (-0.3, -0.4, 0.5, -0.6, -0.8),
        (1.3, 1.4, 0.5, 0.6, 0.8),
        (-0.8, 1.6, 1.0, -0.8, 0.6),
        (0.5, 0.0, 0.0, 0.0, -1.0),
        (0.0, 0.3, 0.0, -1.0, 0.0),
    ])
    x, y = cases[:, 0], cases[:, 1]
    np.testing.assert_allclose(sq.signed_distance(x, y), cases[:, 2], rtol=0, atol=TOL)
    nx, ny = sq.outward_normal(x, y)
    np.testing.assert_allclose(nx, cases[:, 3], rtol=0, atol=TOL)
    np.testing.assert_allclose(ny, cases[:, 4], rtol=0, atol=TOL)
    assert sq.contains(x, y).tolist() == [True, True, False, False, False, False, False, False,
                                          True, True]
    # on a vertex: sd 0 and a unit normal inside the cone of the two edge normals
    nx, ny = sq.outward_normal(1.0, 0.0)
    assert sq.signed_distance(1.0, 0.0) == 0.0
    assert math.hypot(nx, ny) == pytest.approx(1.0, abs=TOL)
    assert nx >= 0.0 and ny <= 0.0


@pytest.mark.parametrize("verts", orientations(L_SHAPE))
def test_non_convex_polygon_known_points(verts):
    L = Polygon(verts)
    nan = np.nan  # on the medial axis: the normal is not checked
    cases = np.array([
        (1.2, 1.5, 0.2, 1.0, 0.0),            # in the notch, nearest the inner edge x = 1
        (1.5, 1.5, 0.5, nan, nan),            # the notch's bisector
        (0.8, 0.8, -math.sqrt(0.08), 1 / math.sqrt(2), 1 / math.sqrt(2)),  # nearest reflex vertex
        (0.3, 1.0, -0.3, -1.0, 0.0),          # ray to +x runs along the edge y = 1
        (0.5, 1.0, -0.5, nan, nan),
        (1.5, 0.2, -0.2, 0.0, -1.0),
        (2.5, 1.0, 0.5, 1.0, 0.0),            # nearest the vertex (2, 1), on its cone's edge
        (-0.5, 1.0, 0.5, -1.0, 0.0),
        (-0.5, 2.0, 0.5, -1.0, 0.0),
        (3.0, 2.5, math.sqrt(3.25), 1 / math.sqrt(3.25), 1.5 / math.sqrt(3.25)),
        (1.0, 1.0, 0.0, nan, nan),            # on the reflex vertex
        (1.5, 1.0, 0.0, 0.0, 1.0),            # on an edge
    ])
    x, y = cases[:, 0], cases[:, 1]
    np.testing.assert_allclose(L.signed_distance(x, y), cases[:, 2], rtol=0, atol=TOL)
    nx, ny = L.outward_normal(x, y)
    known = ~np.isnan(cases[:, 3])
    np.testing.assert_allclose(nx[known], cases[known, 3], rtol=0, atol=TOL)
    np.testing.assert_allclose(ny[known], cases[known, 4], rtol=0, atol=TOL)


def test_broadcasting_and_scalars():
    sq = Polygon(SQUARE)
    x = np.linspace(-1, 2, 4)[:, None]
    y = np.linspace(-1, 2, 5)[None, :]
    for shape in (sq, Disc((0.0, 0.0), 1.0), HalfPlane((0.0, 0.0), (1.0, 0.0))):
        assert shape.signed_distance(x, y).shape == (4, 5)
        assert all(a.shape == (4, 5) for a in shape.project(x, y))
    assert np.ndim(sq.signed_distance(0.5, 0.5)) == 0
    assert float(sq.signed_distance(0.5, 0.5)) == pytest.approx(-0.5, abs=TOL)


# ---------------------------------------------------------------- identities


def _shapes():
    return [
        pytest.param(HalfPlane((0.2, -0.1), (-1.0, 2.0)), id="half-plane"),
        pytest.param(Disc((0.3, 0.1), 0.8), id="disc"),
        pytest.param(Polygon(SQUARE), id="square"),
        pytest.param(Polygon(L_SHAPE), id="L"),
        pytest.param(Polygon(star()), id="star-ccw"),
        pytest.param(Polygon(tuple(reversed(star()))), id="star-cw"),
    ]


@pytest.mark.parametrize("shape", _shapes())
def test_projection_identities(shape):
    rng = np.random.default_rng(7)
    x, y = rng.uniform(-2.5, 2.5, (2, 4000))
    p = shape.project(x, y)
    np.testing.assert_allclose(np.hypot(p.nx, p.ny), 1.0, rtol=0, atol=TOL)
    np.testing.assert_allclose(p.cx + p.sd * p.nx, x, rtol=0, atol=TOL)
    np.testing.assert_allclose(p.cy + p.sd * p.ny, y, rtol=0, atol=TOL)
    # the closest point is on the boundary and is its own closest point
    np.testing.assert_allclose(shape.signed_distance(p.cx, p.cy), 0.0, rtol=0, atol=TOL)
    cx2, cy2 = shape.closest_point(p.cx, p.cy)
    np.testing.assert_allclose(cx2, p.cx, rtol=0, atol=TOL)
    np.testing.assert_allclose(cy2, p.cy, rtol=0, atol=TOL)
    assert np.array_equal(shape.contains(x, y), p.sd <= 0)
    assert 0 < shape.contains(x, y).sum() < x.size


@pytest.mark.parametrize("verts", [pytest.param(star(), id="ccw"),
                                   pytest.param(tuple(reversed(star())), id="cw")])
def test_polygon_against_brute_force(verts):
    """Distance over all (point, edge) pairs at once, sign from matplotlib's point-in-path."""
    poly = Polygon(verts)
    rng = np.random.default_rng(11)
    pts = rng.uniform(-1.2, 1.6, (3000, 2)) - [0.0, 0.4]
    a = np.asarray(verts)
    e = np.roll(a, -1, axis=0) - a
    rel = pts[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(rel * e, axis=2) / np.sum(e * e, axis=1), 0.0, 1.0)
    dist = np.linalg.norm(rel - t[:, :, None] * e[None], axis=2).min(axis=1)
    clear = dist > 1e-9  # matplotlib's sign is arbitrary on the boundary
    inside = Path(a).contains_points(pts[clear])
    expected = np.where(inside, -dist[clear], dist[clear])
    got = poly.signed_distance(pts[clear, 0], pts[clear, 1])
    np.testing.assert_allclose(got, expected, rtol=0, atol=TOL)
    assert 0 < inside.sum() < inside.size


# the FD error is rounding eps |x| / h plus truncation h^2 |sd'''| / 6 ~ h^2 / (6 delta^2):
# both far below GRAD_TOL for h = 1e-6 and points at least delta = 0.02 from the medial axis
GRAD_H = 1e-6
GRAD_TOL = 1e-7


@pytest.mark.parametrize("verts", [pytest.param(SQUARE, id="square"),
                                   pytest.param(L_SHAPE, id="L"),
                                   pytest.param(tuple(reversed(L_SHAPE)), id="L-cw"),
                                   pytest.param(star(), id="star"),
                                   pytest.param(tuple(reversed(star())), id="star-cw")])
def test_polygon_normal_is_sd_gradient(verts):
    poly = Polygon(verts)
    x, y, sd, nx_ref, ny_ref = off_medial_points(verts, delta=0.02)
    p = poly.project(x, y)
    np.testing.assert_allclose(p.sd, sd, rtol=0, atol=TOL)
    np.testing.assert_allclose(p.nx, nx_ref, rtol=0, atol=TOL)
    np.testing.assert_allclose(p.ny, ny_ref, rtol=0, atol=TOL)
    gx, gy = fd_gradient(poly, x, y, GRAD_H)
    np.testing.assert_allclose(gx, p.nx, rtol=0, atol=GRAD_TOL)
    np.testing.assert_allclose(gy, p.ny, rtol=0, atol=GRAD_TOL)


def test_disc_and_half_plane_normal_is_sd_gradient():
    rng = np.random.default_rng(3)
    hp = HalfPlane((0.2, -0.1), (-1.0, 2.0))
    x, y = rng.uniform(-2, 2, (2, 500))
    gx, gy = fd_gradient(hp, x, y, GRAD_H)
    nx, ny = hp.outward_normal(x, y)
    np.testing.assert_allclose(gx, nx, rtol=0, atol=GRAD_TOL)
    np.testing.assert_allclose(gy, ny, rtol=0, atol=GRAD_TOL)
    d = Disc((0.3, 0.1), 0.8)
    rho = rng.uniform(0.2, 2.5, 500)  # the centre is the medial axis: keep away from it
    phi = rng.uniform(0, 2 * np.pi, 500)
    x, y = 0.3 + rho * np.cos(phi), 0.1 + rho * np.sin(phi)
    gx, gy = fd_gradient(d, x, y, GRAD_H)
    nx, ny = d.outward_normal(x, y)
    np.testing.assert_allclose(gx, nx, rtol=0, atol=GRAD_TOL)
    np.testing.assert_allclose(gy, ny, rtol=0, atol=GRAD_TOL)
    np.testing.assert_allclose(nx, np.cos(phi), rtol=0, atol=TOL)
    np.testing.assert_allclose(ny, np.sin(phi), rtol=0, atol=TOL)


# ---------------------------------------------------------------- mirror


def test_half_plane_mirror_is_an_isometric_involution():
    hp = HalfPlane((0.2, -0.1), (-1.0, 2.0))
    rng = np.random.default_rng(5)
    x, y = rng.uniform(-3, 3, (2, 1000))
    mx, my = hp.mirror(x, y)
    xx, yy = hp.mirror(mx, my)
    np.testing.assert_allclose(xx, x, rtol=0, atol=TOL)
    np.testing.assert_allclose(yy, y, rtol=0, atol=TOL)
    np.testing.assert_allclose(hp.signed_distance(mx, my), -hp.signed_distance(x, y),
                               rtol=0, atol=TOL)
    np.testing.assert_allclose(np.hypot(mx - x, my - y), 2 * np.abs(hp.signed_distance(x, y)),
                               rtol=0, atol=TOL)
    # distances between points are preserved (a reflection is an isometry)
    np.testing.assert_allclose(np.hypot(np.diff(mx), np.diff(my)),
                               np.hypot(np.diff(x), np.diff(y)), rtol=0, atol=TOL)
    mx, my = HalfPlane((0.0, 1.0), (0.0, 1.0)).mirror(2.0, 3.0)
    assert (float(mx), float(my)) == pytest.approx((2.0, -1.0), abs=TOL)


def test_disc_and_polygon_mirror_across_local_tangent():
    d = Disc((0.0, 0.0), 2.0)
    mx, my = d.mirror(np.array([3.0, 0.0]), np.array([0.0, 1.5]))
    np.testing.assert_allclose(mx, [1.0, 0.0], rtol=0, atol=TOL)
    np.testing.assert_allclose(my, [0.0, 2.5], rtol=0, atol=TOL)
    L = Polygon(L_SHAPE)
    # nearest the edge x = 1 of the notch: reflected across that line
    mx, my = L.mirror(np.array([1.2, 0.3]), np.array([1.5, 1.0]))
    np.testing.assert_allclose(mx, [0.8, -0.3], rtol=0, atol=TOL)
    np.testing.assert_allclose(my, [1.5, 1.0], rtol=0, atol=TOL)


# ---------------------------------------------------------------- disc vs polygon


def test_disc_and_720_gon_agree_to_the_chord_error():
    n, r = 720, 1.3
    centre = (0.4, -0.2)
    ang = 2 * np.pi * np.arange(n) / n
    gon = Polygon(tuple(zip(centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang))))
    disc = Disc(centre, r)
    sagitta = r * (1 - math.cos(math.pi / n))  # Hausdorff distance of circle and inscribed n-gon
    rng = np.random.default_rng(9)
    x, y = rng.uniform(-3, 3, (2, 3000))
    gap = np.abs(gon.signed_distance(x, y) - disc.signed_distance(x, y))
    assert gap.max() <= sagitta + TOL
    # on the circle at the edges' mid-angles the gap is the sagitta itself
    mid = ang + np.pi / n
    xm, ym = centre[0] + r * np.cos(mid), centre[1] + r * np.sin(mid)
    np.testing.assert_allclose(gon.signed_distance(xm, ym), sagitta, rtol=1e-6, atol=0)
    # outside, the normals differ by at most half the polygon's turning angle
    out = disc.signed_distance(x, y) > 0
    nxp, nyp = gon.outward_normal(x[out], y[out])
    nxd, nyd = disc.outward_normal(x[out], y[out])
    assert np.min(nxp * nxd + nyp * nyd) >= math.cos(math.pi / n) - TOL
    # the inscribed polygon lies in the disc; they differ only in the sagitta band
    in_gon, in_disc = gon.contains(x, y), disc.contains(x, y)
    assert not np.any(in_gon & ~in_disc)
    assert np.all(disc.signed_distance(x, y)[in_disc & ~in_gon] >= -sagitta - TOL)


# ---------------------------------------------------------------- geometry


BACKGROUND = Medium(c0=340.0, rho0=1.2)
WATER = Medium(c0=1500.0, rho0=1000.0)
SOFT = Medium(c0=100.0, rho0=2.0)


def composite() -> Geometry:
    return Geometry(
        obstacles=(Obstacle(Disc((0.0, 0.0), 1.0)), Obstacle(HalfPlane((0.0, -2.0), (0.0, 1.0)))),
        regions=(MaterialRegion(HalfPlane((3.0, 0.0), (-1.0, 0.0)), WATER),
                 MaterialRegion(Disc((4.0, 0.0), 0.5), SOFT)),
    )


def test_composite_geometry_masks_media_and_distance():
    g = composite()
    x = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 3.2, 4.0, 4.0, -5.0, 3.0])
    y = np.array([0.0, 1.0, 1.5, -2.5, -2.0, 0.0, 0.0, 0.5, 0.0, 3.0])
    solid = [True, True, False, True, True, False, False, False, False, False]
    assert g.in_solid(x, y).tolist() == solid
    assert g.fluid_mask(x, y).tolist() == [not s for s in solid]
    np.testing.assert_allclose(g.distance_to_solid(x, y),
                               [-1.0, 0.0, 0.5, -0.5, 0.0, 2.0, 2.0, 2.5, 2.0, math.sqrt(18) - 1],
                               rtol=0, atol=TOL)
    rho0, c0 = g.medium_at(x, y, BACKGROUND)
    assert rho0.tolist() == [1.2] * 5 + [1000.0, 2.0, 2.0, 1.2, 1000.0]
    assert c0.tolist() == [340.0] * 5 + [1500.0, 100.0, 100.0, 340.0, 1500.0]
    # later regions win: the other order puts water in the small disc
    swapped = dataclasses.replace(g, regions=tuple(reversed(g.regions)))
    rho0, c0 = swapped.medium_at(x, y, BACKGROUND)
    assert rho0[6] == 1000.0 and c0[6] == 1500.0
    assert not g.is_empty


def test_empty_geometry_is_all_background_fluid():
    g = Geometry()
    x, y = np.meshgrid(np.linspace(-1, 1, 3), np.linspace(-1, 1, 4))
    assert g.is_empty
    assert g.in_solid(x, y).shape == (4, 3) and not g.in_solid(x, y).any()
    assert g.fluid_mask(x, y).all()
    assert np.all(np.isposinf(g.distance_to_solid(x, y)))
    rho0, c0 = g.medium_at(x, y, BACKGROUND)
    assert rho0.shape == (4, 3) and np.all(rho0 == 1.2) and np.all(c0 == 340.0)


def test_geometry_accepts_lists_and_stays_hashable():
    g = Geometry(obstacles=[Obstacle(Polygon([[0, 0], [1, 0], [0, 1]]))])
    assert isinstance(g.obstacles, tuple)
    assert hash(g) == hash(Geometry(obstacles=(Obstacle(Polygon(((0, 0), (1, 0), (0, 1)))),)))


# ---------------------------------------------------------------- validation


@pytest.mark.parametrize("make, match", [
    (lambda: HalfPlane((0, 0), (0, 0)), "non-zero"),
    (lambda: HalfPlane((0, np.nan), (1, 0)), "point must be two finite"),
    (lambda: HalfPlane((0, 0), (1, 0, 0)), "normal must be two finite"),
    (lambda: Disc((0, 0), 0.0), "radius must be positive"),
    (lambda: Disc((0, 0), -1.0), "radius must be positive"),
    (lambda: Disc((0, 0), np.inf), "radius must be positive"),
    (lambda: Disc((0, 0, 0), 1.0), "centre must be two finite"),
    (lambda: Polygon(((0, 0), (1, 0))), "at least 3 vertices"),
    (lambda: Polygon((0, 1, 2, 3)), "sequence of"),
    (lambda: Polygon(((0, 0), (1, np.inf), (0, 1))), "finite"),
    (lambda: Polygon(((0, 0), (1, 1), (2, 2))), "degenerate"),
    (lambda: Polygon(((0, 0), (1, 0), (1, 0), (0, 1))), "repeated consecutive"),
    (lambda: Polygon(((0, 0), (1, 0), (0, 1), (0, 0))), "repeated consecutive"),
    (lambda: Polygon(((0, 0), (1, 1), (1, 0), (0, 1))), "not simple"),           # bow tie
    (lambda: Polygon(((0, 0), (2, 0), (2, 2), (1, 0.0), (0, 2))), "not simple"),  # vertex on edge
    (lambda: Polygon(((0, 0), (2, 0), (1, 0), (1, 1))), "folds back"),
    (lambda: Polygon(((0, 0), (1, 0), (1, 1e-15))), "zero area"),
])
def test_shape_validation(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_region_and_geometry_validation():
    disc = Disc((0, 0), 1.0)
    with pytest.raises(ValueError, match="positive finite c0"):
        MaterialRegion(disc, Medium(c0=0.0, rho0=1.0))
    with pytest.raises(ValueError, match="positive finite rho0"):
        MaterialRegion(disc, Medium(c0=340.0, rho0=-1.0))
    with pytest.raises(TypeError, match="must be a Shape"):
        MaterialRegion((0, 0), WATER)
    with pytest.raises(TypeError, match="must be a Shape"):
        Obstacle("disc")
    with pytest.raises(TypeError, match="Obstacle instances"):
        Geometry(obstacles=(disc,))
    with pytest.raises(TypeError, match="MaterialRegion instances"):
        Geometry(regions=(Obstacle(disc),))
    with pytest.raises(ValueError, match="background medium"):
        Geometry().medium_at(0.0, 0.0, Medium(c0=np.nan, rho0=1.0))


def test_shapes_are_frozen_normalised_and_do_not_alias_inputs():
    hp = HalfPlane([1, 2], np.array([0.0, -5.0]))
    assert hp.point == (1.0, 2.0) and hp.normal == (0.0, -1.0)
    assert hp == HalfPlane((1, 2), (0, -1))
    verts = np.array(SQUARE)
    sq = Polygon(verts)
    assert sq.vertices == SQUARE and sq == Polygon(list(SQUARE))
    assert verts.flags.writeable
    with pytest.raises(dataclasses.FrozenInstanceError):
        sq.vertices = ()
    with pytest.raises(dataclasses.FrozenInstanceError):
        Disc((0, 0), 1.0).radius = 2.0


# ---------------------------------------------------------------- problems


@pytest.mark.parametrize("problem", [PlaneWave(), PlaneWave(x_max=10.0), GaussianPulse(),
                                     GaussianPulse(half_width=4.0)],
                         ids=["plane-wave", "plane-wave-short", "gaussian", "gaussian-small"])
def test_existing_problems_have_empty_geometry(problem):
    assert problem.geometry == Geometry()
    assert problem.geometry.is_empty
    d = problem.domain
    x, y = np.meshgrid(np.linspace(d.xmin, d.xmax, 7), np.linspace(d.ymin, d.ymax, 5))
    assert problem.geometry.fluid_mask(x, y).all()
    rho0, c0 = problem.geometry.medium_at(x, y, problem.medium)
    assert np.all(rho0 == problem.medium.rho0) and np.all(c0 == problem.medium.c0)


def test_a_problem_can_declare_its_geometry():
    class WithCylinder(GaussianPulse):
        @property
        def geometry(self) -> Geometry:
            return Geometry(obstacles=(Obstacle(Disc((2.0, 0.0), 0.5)),))

    p = WithCylinder()
    assert not p.geometry.is_empty
    assert p.geometry.in_solid(np.array([2.0, 0.0]), np.array([0.0, 0.0])).tolist() == [True, False]
    assert GaussianPulse().geometry.is_empty

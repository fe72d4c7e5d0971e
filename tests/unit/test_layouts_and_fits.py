"""The perturbed layout [E23] and the log-log fit behind every observed order."""
from __future__ import annotations

import numpy as np
import pytest

from harness.analysis.fits import loglog_slope
from methods.layouts import perturb, regular_lattice
from problems.base import Domain


@pytest.mark.parametrize("delta", [0.05, 0.10])
def test_perturbation_is_uniform_within_delta_dx(delta):
    """Offsets are uniform on [-delta dx, delta dx] in x and y: none beyond the bound, the
    largest within 1e-3 of it (for n = 40 401 draws the chance that the largest |offset| falls
    below (1 - 1e-3) delta dx is (1 - 1e-3)^n < 1e-17), variance (delta dx)^2/3 to 3 % (its
    relative standard error is sqrt(4/5/n) = 0.4 %); fixed points stay where they are."""
    dx = 0.1
    x, y = regular_lattice(Domain(-10, 10, -10, 10), dx)
    movable = np.ones(x.size, bool)
    movable[::7] = False
    px, py = perturb(x, y, movable, delta, dx, seed=3)
    off = np.concatenate([px - x, py - y])[np.concatenate([movable, movable])]
    bound = delta * dx
    assert np.all(np.abs(off) <= bound)
    assert np.abs(off).max() >= (1 - 1e-3) * bound
    assert np.var(off) == pytest.approx(bound**2 / 3, rel=0.03)
    assert np.array_equal(px[~movable], x[~movable]) and np.array_equal(py[~movable], y[~movable])
    qx, qy = perturb(x, y, movable, delta, dx, seed=3)
    assert np.array_equal(px, qx) and np.array_equal(py, qy)
    rx, _ = perturb(x, y, movable, delta, dx, seed=4)
    assert not np.array_equal(px, rx)


def test_loglog_slope_of_power_laws():
    """Exact power laws give their exponent to rounding; non-positive or non-finite points are
    left out; fewer than two points give nan."""
    x = np.array([0.24, 0.12, 0.06, 0.03])
    for p in (-1.0, 0.5, 1.0, 2.0, 2.7):
        assert loglog_slope(x, 3.0 * x**p) == pytest.approx(p, abs=1e-12)
    y = 5.0 * x**2
    y_bad = y.copy()
    y_bad[1] = np.nan
    assert loglog_slope(x, y_bad) == pytest.approx(2.0, abs=1e-12)
    assert np.isnan(loglog_slope(x[:1], y[:1]))
    # least squares over all points: doubling y at x = 0.12 adds log 2 at a log-abscissa
    # deviation of +L/2 (L = log 2, deviations +-L/2, +-3L/2, their squares sum to 5 L^2),
    # so the slope grows by (L/2) log 2 / (5 L^2) = 0.1 exactly
    y2 = y.copy()
    y2[1] *= 2.0
    assert loglog_slope(x, y2) == pytest.approx(2.1, abs=1e-12)


def _wall_geometry(theta: float, d: float = 3.0):
    from problems.geometry import Geometry, HalfPlane, Obstacle
    n = np.array([np.cos(np.radians(theta)), np.sin(np.radians(theta))])
    return Geometry(obstacles=(Obstacle(HalfPlane(point=tuple(d * n), normal=tuple(-n))),))


def test_on_wall_fitted_layout_continues_a_lattice_parallel_to_its_wall():
    """With its first layer on the wall, the body-fitted layout beside a wall that lies on a
    lattice line is the cut lattice with the wall's points kept: no junction at all."""
    from methods.sph.wall_layouts import cut_lattice, fitted
    dom, geo, dx = Domain(-4.0, 4.0, -4.0, 4.0), _wall_geometry(0.0), 0.1
    c, _ = fitted(dom, geo, dx, 5, on_wall=True)
    x, y, on = cut_lattice(dom, geo, dx, keep_boundary=True)
    key = lambda a, b: set(zip(np.round(a / dx).astype(int), np.round(b / dx).astype(int)))  # noqa: E731
    assert key(c.x, c.y) == key(x, y)
    assert np.allclose(np.hypot(c.x - np.round(c.x / dx) * dx, c.y - np.round(c.y / dx) * dx),
                       0, atol=1e-9)
    assert on.sum() == np.sum(np.abs(c.x - 3.0) < 1e-9)


@pytest.mark.parametrize("theta", [15.0, 30.0, 45.0])
@pytest.mark.parametrize("on_wall", [False, True])
def test_fitted_layout_keeps_half_a_spacing_and_tiles_the_fluid(theta, on_wall):
    """Nodes at least dx/2 apart (the layers are dx apart, and the lattice starts dx/2
    beyond the last one), and the volumes sum to the fluid's area: the layers stand for strips
    of width dx (half of one on the wall) and the lattice tiles what lies beyond, so the sum
    misses or doubles at most a strip of dx/2 along the junction, on average nothing."""
    from scipy.spatial import cKDTree

    from methods.sph.wall_layouts import fitted
    dom, geo, dx = Domain(-4.0, 4.0, -4.0, 4.0), _wall_geometry(theta, 1.0), 0.1
    c, _ = fitted(dom, geo, dx, 5, on_wall=on_wall)
    P = np.column_stack([c.x, c.y])
    assert cKDTree(P).query(P, k=2)[0][:, 1].min() >= 0.5 * dx - 1e-9
    assert geo.distance_to_solid(c.x, c.y).min() >= (-1e-9 if on_wall else 0.5 * dx - 1e-9)
    # the fluid's area in the box the lattice's cells cover, [-4.05, 4.05]^2
    half = 4.0 + 0.5 * dx
    g = (np.arange(4000) + 0.5) / 4000 * 2 * half - half
    X, Y = np.meshgrid(g, g)
    area = (2 * half) ** 2 * np.mean(geo.distance_to_solid(X.ravel(), Y.ravel()) > 0)
    length = 2 * half / max(abs(np.cos(np.radians(theta))), abs(np.sin(np.radians(theta))))
    assert abs(c.vol.sum() - area) < 0.5 * dx * length, (c.vol.sum(), area)

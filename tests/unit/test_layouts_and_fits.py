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

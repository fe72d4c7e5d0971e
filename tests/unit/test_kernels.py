"""Kernels [E5]: normalisation, second moment, derivative, the 2D gradient the solvers use."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from methods.sph.kernels import KERNELS, get_kernel, kernel_f, pair_kernels

# 2D second moments  int r^2 W dA  in units of h^2, by hand:
# cubic: (10/7pi) 2pi [3/28 + 4/35] = 31/49;  Wendland C2: 7/2 * 16 [B(4,5) + 4 B(5,5)] = 5/9
SECOND_MOMENT = {"cubic": 31 / 49, "wendland": 5 / 9}


@pytest.mark.parametrize("name", list(KERNELS))
@pytest.mark.parametrize("h", [0.05, 0.1728, 1.0])
def test_normalised_and_second_moment(name, h):
    k = KERNELS[name]
    w = lambda r: k.w(np.array([r]), h)[0]
    kw = dict(points=[h], epsabs=1e-14, epsrel=1e-13, limit=200)
    m0 = 2 * np.pi * quad(lambda r: w(r) * r, 0, k.support * h, **kw)[0]
    m2 = 2 * np.pi * quad(lambda r: w(r) * r**3, 0, k.support * h, **kw)[0]
    assert abs(m0 - 1) <= 1e-12
    assert abs(m2 / h**2 - SECOND_MOMENT[name]) <= 1e-12


@pytest.mark.parametrize("name", list(KERNELS))
def test_derivative_matches_finite_difference(name):
    k, h = KERNELS[name], 0.3
    r = np.linspace(0.01, 2.2 * h, 301)
    e = 1e-6 * h
    fd = (k.w(r + e, h) - k.w(r - e, h)) / (2 * e)
    # central difference error ~ e^2 W'''/6: tiny, except where W''' jumps (q = 1, 2)
    scale = np.max(np.abs(k.dwdr(r, h)))
    assert np.max(np.abs(fd - k.dwdr(r, h))) <= 1e-6 * scale
    assert np.all(k.w(np.array([k.support * h, 3 * h]), h) == 0)
    assert np.all(k.dwdr(r, h) <= 0)  # monotone: gradient points inward


@pytest.mark.parametrize("name", list(KERNELS))
def test_gradient_matches_2d_finite_difference(name):
    """``grad_i W_ij = F(r) x_ij`` as the solvers form it (``kernel_f``, the numba function the
    pair loops call, not ``dwdr``), against central differences of ``W(|x_i - x_j|)`` in x and
    in y at random 2D offsets over the whole support, a few near r = 0 where F must stay
    finite: catches a wrong factor in any branch of F, a sign (gradient pointing outward) or
    a mismatch between F and W."""
    k, h = KERNELS[name], 0.2
    rng = np.random.default_rng(5)
    r = np.r_[rng.uniform(0, 1.02 * k.support * h, 600), rng.uniform(0, 0.02 * h, 20), 0.0]
    theta = rng.uniform(0, 2 * np.pi, r.size)
    d = np.stack([r * np.cos(theta), r * np.sin(theta)], axis=1)  # x_ij = x_i - x_j
    e = 1e-6 * h
    w = lambda p: k.w(np.hypot(p[:, 0], p[:, 1]), h)  # noqa: E731
    fd = np.stack([(w(d + e * a) - w(d - e * a)) / (2 * e) for a in np.eye(2)], axis=1)
    f = np.array([kernel_f(k.kid, ri, h) for ri in r])
    assert np.all(np.isfinite(f)) and np.all(f[r >= k.support * h] == 0)
    grad = f[:, None] * d
    scale = np.max(np.abs(grad))
    assert np.max(np.abs(fd - grad)) <= 1e-6 * scale


def test_unknown_kernel_names_choices():
    with pytest.raises(ValueError, match="valid choices: cubic, wendland"):
        get_kernel("gauss")


def _piecewise_f(kid: int, r: float, h: float) -> float:
    """The reference ``F = W'(r)/r``, one branch per piece, as the formulas of [E5] and the
    Wendland C2 kernel are written (plain Python floats)."""
    q = r / h
    if kid == KERNELS["cubic"].kid:
        a = 10.0 / (7.0 * math.pi * h**4)
        if q < 1.0:
            return a * (-3.0 + 2.25 * q)
        return -0.75 * a * (2.0 - q) ** 2 / q if q < 2.0 else 0.0
    return -35.0 / (4.0 * math.pi * h**4) * (1.0 - 0.5 * q) ** 3 if q < 2.0 else 0.0


@pytest.mark.parametrize("name", list(KERNELS))
def test_branch_free_kernel_agrees_with_the_piecewise_one_to_a_few_ulps(name):
    """The solvers' branch-free ``kernel_f`` (pieces blended by 0/1 weights) and the per-pair
    values ``fill_f`` stores (vectorised loop) against the piecewise reference, at every
    distance of the support, just either side of q = 1 and q = 2 and at r = 0 (coincident
    particles must give a finite F): at most 4 ulps apart, 0 beyond the support."""
    k, h = KERNELS[name], 0.1728
    rng = np.random.default_rng(11)
    q = np.r_[rng.uniform(0, 2.3, 4000), np.nextafter(1.0, [0.0, 2.0]),
              np.nextafter(2.0, [0.0, 3.0]), 1.0, 2.0, 0.0, 1e-300]
    r = q * h
    ref = np.array([_piecewise_f(k.kid, ri, h) for ri in r])
    one = np.array([kernel_f(k.kid, ri, h) for ri in r])
    # fill_f: one particle at the origin, its "neighbours" at distance r along a direction
    theta = rng.uniform(0, 2 * np.pi, r.size)
    x, y = np.r_[0.0, r * np.cos(theta)], np.r_[0.0, r * np.sin(theta)]
    nbrs = np.arange(1, x.size, dtype=np.int32)
    stored = np.empty(r.size)
    offsets = np.zeros(x.size + 1, np.int64)
    offsets[1:] = r.size
    pair_kernels(x[:1], y[:1], offsets[:2], nbrs, k.kid, h, stored)
    dx, dy = 0.0 - x[1:], 0.0 - y[1:]
    r_seen = np.sqrt(dx * dx + dy * dy)  # the distance fill_f forms from the coordinates
    ref_seen = np.array([_piecewise_f(k.kid, ri, h) for ri in r_seen])
    for got, exp in ((one, ref), (stored, ref_seen)):
        assert np.all(np.isfinite(got))
        ulps = np.abs(got - exp) / np.spacing(np.maximum(np.abs(exp), 1e-300))
        assert np.max(ulps) <= 4, f"{np.max(ulps):.1f} ulps"
        assert np.all(got[q >= 2.0 + 1e-12] == 0)

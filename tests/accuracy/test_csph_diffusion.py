"""csph's density diffusion (the consistent form, methods/sph/csph.py) against its analytic form.

The documented term (delta-SPH, Antuono et al. 2010) is

    D_i = 2 delta h c0 sum_j V_j |F_ij| (rho'_j - rho'_i - (g_i + g_j).(x_j - x_i)/2)

with ``V_j = m_j / (rho0 + rho'_j)``, ``F_ij = (dW/dr)/r`` (``grad_i W_ij = F_ij (x_i - x_j)``,
F < 0 inside the support), ``g`` the corrected gradients [E14] of rho'
``g_i = M_i^{-1} sum_j V_j (rho'_j - rho'_i) grad_i W_ij``,
``M_i = sum_j V_j grad_i W_ij (x) (x_j - x_i)`` [E13], and delta = 0.1 by default.

With u = v = 0 the continuity rate of the solver is D alone. Two checks:

* an independent numpy evaluation of the formula above (own neighbour search, own g), at every
  particle, for a Fourier mode and for a random rho' of 5 % of rho0 (so that V_j, not V_i or
  m_j / rho0, is what the formula must use);
* the closed-form lattice symbol on the regular interior. For rho' = a cos(k.x) (small a, so
  V = dx^2 to 1e-12), sum_s over the lattice vectors s in the support, and the symbol
  ``K(k) = -sum_s dx^2 F(|s|) sin(k.s) s`` of :meth:`SPH.lattice_gradient_symbol`:
  ``M_i = M_xx I`` with ``M_xx = sum_s dx^2 |F| s_x^2``, ``g_i = -a (K / M_xx) sin(k.x_i)``,
  and, using the evenness of the sums in s and ``sum_s dx^2 |F| s sin(k.s) = K``,

      D_i = lambda(k) rho'_i,   lambda(k) = 2 delta h c0 [sum_s dx^2 |F(|s|)| (cos(k.s) - 1)
                                                         + |K(k)|^2 / (2 M_xx)]

  the decay rate of the mode: the two terms cancel to O(k^2) (both are M_xx |k|^2 / 2 there),
  leaving a fourth-order hyperdiffusion, and lambda < 0 (dissipative).

Tolerance 1e-10 relative: both sides are sums of ~30 terms per particle in double precision
(round-off ~1e-15 of the largest term, and the terms exceed D by at most ~10 for the waves
used), and the closed form neglects the O(a / rho0) = 1e-12 variation of V. A 1 % change of the
factor 2, of delta or of h c0 moves D by 1e-2 relative.
"""
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from methods import get_method, resolve_discretisation
from methods.sph.kernels import KERNELS
from methods.sph.solver import SPH
from problems import GaussianPulse

DX, H_RATIO = 0.1, 1.44
#: the documented default delta of the consistent form (methods/sph/csph.py)
DEFAULT_DELTA = 0.1
#: a short oblique wave: 7 dx along 30 degrees
K_VEC = 2 * np.pi / (7 * DX) * np.array([math.cos(math.pi / 6), math.sin(math.pi / 6)])


def solver_rate(rho, diffusion=None):
    """The csph (consistent) continuity rate with u = v = 0 for density rho'(x, y) on the
    regular lattice of a 3.6 m square, and the solver. ``_acceleration`` computes V, L and the
    corrected gradients g, which ``_continuity`` uses (the order of a step [E10])."""
    g = GaussianPulse(half_width=1.8, c0=340.0, rho0=1.2)
    opts = {} if diffusion is None else {"diffusion": diffusion}
    m = get_method("csph")(g, resolve_discretisation(g, dx=DX, h_ratio=H_RATIO, **opts))
    assert m.opts.correction == "consistent"
    m.rho[:] = rho(m.x, m.y)
    m.u[:] = 0.0
    m.v[:] = 0.0
    m._acceleration()
    m._continuity()
    return m, m.drho.copy()


def numpy_diffusion(x, y, rho, rho0, c0, h, delta):
    """The documented D (module docstring) and the corrected gradients g, in numpy."""
    kern = KERNELS["cubic"]
    pairs = cKDTree(np.column_stack([x, y])).query_pairs(kern.support * h, output_type="ndarray")
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    xij, yij = x[i] - x[j], y[i] - y[j]
    r = np.hypot(xij, yij)
    F = kern.dwdr(r, h) / r
    assert np.all(F <= 0)
    V = rho0 * DX**2 / (rho0 + rho)  # m_j = rho0 dx^2
    n = x.size
    s = lambda w: np.bincount(i, weights=w, minlength=n)
    c = V[j] * F
    # M_i^{ab} = sum_j V_j F_ij x_ij^a (x_j - x_i)^b
    M = np.empty((n, 2, 2))
    M[:, 0, 0], M[:, 0, 1] = s(-c * xij * xij), s(-c * xij * yij)
    M[:, 1, 0], M[:, 1, 1] = M[:, 0, 1], s(-c * yij * yij)
    drho = rho[j] - rho[i]
    b = np.column_stack([s(c * drho * xij), s(c * drho * yij)])
    g = np.linalg.solve(M, b[:, :, None])[:, :, 0]
    # (g_i + g_j).(x_j - x_i) / 2, with x_j - x_i = -x_ij
    gterm = -0.5 * ((g[i, 0] + g[j, 0]) * xij + (g[i, 1] + g[j, 1]) * yij)
    D = 2 * delta * h * c0 * s(V[j] * np.abs(F) * (drho - gterm))
    return D, g


@pytest.mark.parametrize("diffusion, delta", [(None, DEFAULT_DELTA), (0.25, 0.25)])
@pytest.mark.parametrize("field", ["mode", "random"])
def test_diffusion_matches_documented_formula(field, diffusion, delta):
    """At every particle (free edges and corners included: g is M^{-1} sum everywhere M is
    invertible), the solver's rate equals the numpy evaluation to 1e-10 relative."""
    a = 0.05 * 1.2  # 5 % of rho0
    if field == "mode":
        rho = lambda x, y: a * np.cos(K_VEC[0] * x + K_VEC[1] * y)
    else:
        rng = np.random.default_rng(11)
        rho = lambda x, y: rng.uniform(-a, a, x.size)
    m, rate = solver_rate(rho, diffusion)
    med = m.problem.medium
    assert m.disc.h == pytest.approx(H_RATIO * DX, rel=1e-15)
    np.testing.assert_array_equal(m.mass, med.rho0 * DX**2)
    D, g = numpy_diffusion(m.x, m.y, m.rho, med.rho0, med.c0, m.disc.h, delta)
    scale = np.max(np.abs(D))
    assert scale > 0
    assert np.max(np.abs(m.g - g)) <= 1e-10 * np.max(np.abs(g))
    assert np.max(np.abs(rate - D)) <= 1e-10 * scale, np.max(np.abs(rate - D)) / scale


def lattice_decay_rate(h, c0, delta, k):
    """lambda(k) of the module docstring, from the kernel and the lattice vectors alone, and
    the pieces it is made of (M_xx, K)."""
    kern = KERNELS["cubic"]
    n = int(np.ceil(kern.support * h / DX))
    sx, sy = (a.ravel() * DX for a in np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1)))
    r = np.hypot(sx, sy)
    keep = (r > 0) & (r < kern.support * h)
    sx, sy, r = sx[keep], sy[keep], r[keep]
    absF = np.abs(kern.dwdr(r, h) / r)
    m_xx = np.sum(DX**2 * absF * sx**2)
    disc = resolve_discretisation(GaussianPulse(), dx=DX, h=h)
    K = SPH.lattice_gradient_symbol(np.array(k[0]), np.array(k[1]), disc)
    # K -> M_xx k for long waves (the same M as above, by another route)
    small = 1e-6 / DX
    K0 = SPH.lattice_gradient_symbol(np.array(small), np.array(0.0), disc)
    assert K0[0] / small == pytest.approx(m_xx, rel=1e-10)
    cos_term = np.sum(DX**2 * absF * (np.cos(k[0] * sx + k[1] * sy) - 1.0))
    lam = 2 * delta * h * c0 * (cos_term + (K[0]**2 + K[1]**2) / (2 * m_xx))
    return lam, m_xx, K, cos_term


@pytest.mark.parametrize("ppw, angle", [(7, 30.0), (4, 0.0), (12, 45.0)])
def test_mode_decay_rate_is_the_lattice_symbol(ppw, angle):
    """rho' = a cos(k.x), a = 1e-12 rho0, u = v = 0: on the regular interior (farther than two
    kernel supports, 4h, from the free edges, so that i and every neighbour j have full
    support) the solver gives g_i = -a (K/M_xx) sin(k.x_i) and D_i = lambda(k) rho'_i with the
    closed-form lambda(k) < 0, to 1e-10 relative; with delta = 0.1 literal."""
    th = math.radians(angle)
    k = 2 * np.pi / (ppw * DX) * np.array([math.cos(th), math.sin(th)])
    a = 1e-12 * 1.2
    phase = lambda x, y: k[0] * x + k[1] * y
    m, rate = solver_rate(lambda x, y: a * np.cos(phase(x, y)))
    med, h = m.problem.medium, m.disc.h
    lam, m_xx, K, cos_term = lattice_decay_rate(h, med.c0, DEFAULT_DELTA, k)
    edge = 4 * h + 1e-9
    inner = ((np.abs(m.x) <= 1.8 - edge) & (np.abs(m.y) <= 1.8 - edge))
    assert inner.sum() >= 400
    rho_i = m.rho[inner]
    # the corrected gradient of the mode
    g_pred = -a * np.outer(np.sin(phase(m.x[inner], m.y[inner])), K / m_xx)
    assert np.max(np.abs(m.g[inner] - g_pred)) <= 1e-10 * a * np.hypot(*K) / m_xx
    # the decay rate: dissipative, and the rate the symbol gives
    assert lam < 0
    assert np.max(np.abs(rate[inner] - lam * rho_i)) <= 1e-10 * abs(lam) * a
    # a genuine hyperdiffusion: the two terms of lambda nearly cancel for long waves only
    print(f"ppw {ppw} angle {angle}: lambda = {lam:.6e} 1/s "
          f"(cos term {2 * DEFAULT_DELTA * h * med.c0 * cos_term:.4e}), "
          f"lambda dt = {lam * m.disc.dt:.3e}")

"""Numba kernels of standard SPH for linear acoustics [E6]-[E10].

Gather form over a CSR list: each particle i sums over its own neighbours, so the parallel
loop has no write conflicts (each pair is evaluated once from each side).
"""
from __future__ import annotations

from numba import njit, prange, uint64

from .kernels import fill_f


@njit(cache=True, parallel=True)
def particle_terms(rho, mass, rho0, c2, vol, pterm):
    """Per-particle factors of the pair sums: ``V_j = m_j / rho_j``, ``p'_j / rho_j^2`` [E8]-[E9]."""
    for j in prange(rho.size):
        r = rho0 + rho[j]
        vol[j] = mass[j] / r
        pterm[j] = c2 * rho[j] / (r * r)


@njit(cache=True, parallel=True)
def continuity_rate(x, y, u, v, rho, vol, offsets, nbrs, f, rho0, form_rho, active, out):
    """[E6] (form_rho) or [E7]: ``d rho'_i/dt = rho_i|rho0 * sum_j V_j u_ij . grad_i W_ij``,
    for the particles i listed in ``active`` (others' rates are overwritten by boundaries).

    ``f`` holds ``F_ij`` per list entry, stored by the last :func:`acceleration` at these same
    positions (in the leap-frog [E10] the momentum pass of step n and the continuity pass of
    step n+1 see the same x^{n+1}), so the kernel is evaluated once per pair and step."""
    for a in prange(active.size):
        i = active[a]
        s = 0.0
        xi, yi, ui, vi = x[i], y[i], u[i], v[i]
        for k in range(uint64(offsets[i]), uint64(offsets[i + 1])):
            j = uint64(nbrs[k])  # unsigned: no negative-index wraparound in the gathers
            dx, dy = xi - x[j], yi - y[j]
            s += vol[j] * f[k] * ((ui - u[j]) * dx + (vi - v[j]) * dy)
        out[i] = (rho0 + rho[i]) * s if form_rho else rho0 * s


@njit(cache=True, inline="always")
def momentum_sum(x, y, xi, yi, pi_, pterm, mass, nbrs, k0, k1, f):
    """``sum_j m_j (p'_i/rho_i^2 + p'_j/rho_j^2) F_ij x_ij`` over the entries k0..k1 of one
    particle, ``f[k] = F_ij`` already stored: (sx, sy), [E8] being ``a_i = -(sx, sy)``."""
    sx = 0.0
    sy = 0.0
    for k in range(k0, k1):
        j = uint64(nbrs[k])
        dx, dy = xi - x[j], yi - y[j]
        c = mass[j] * (pi_ + pterm[j]) * f[k]
        sx += c * dx
        sy += c * dy
    return sx, sy


@njit(cache=True, parallel=True)
def acceleration(x, y, pterm, mass, offsets, nbrs, kid, h, active, f, ax, ay):
    """[E8]: ``a_i = -sum_j m_j (p'_i/rho_i^2 + p'_j/rho_j^2) grad_i W_ij`` (pterm = p'/rho^2),
    for the particles i listed in ``active``; stores ``f[k] = F_ij`` for :func:`continuity_rate`."""
    for a in prange(active.size):
        i = active[a]
        k0, k1 = uint64(offsets[i]), uint64(offsets[i + 1])
        xi, yi = x[i], y[i]
        fill_f(x, y, xi, yi, nbrs, k0, k1, kid, h, f)
        sx, sy = momentum_sum(x, y, xi, yi, pterm[i], pterm, mass, nbrs, k0, k1, f)
        ax[i] = -sx
        ay[i] = -sy


@njit(cache=True, parallel=True)
def kick(u, v, ax, ay, dt):
    for i in prange(u.size):
        u[i] += dt * ax[i]
        v[i] += dt * ay[i]


@njit(cache=True, parallel=True)
def drift(x, y, rho, u, v, drho, dt):
    """[E10] first half of a step: ``rho' += dt D``, ``x += dt u``."""
    for i in prange(x.size):
        rho[i] += dt * drho[i]
        x[i] += dt * u[i]
        y[i] += dt * v[i]


@njit(cache=True)
def copy_from(a, src, dst):
    for k in range(dst.size):
        a[dst[k]] = a[src[k]]


@njit(cache=True)
def max_abs(a) -> float:
    m = 0.0
    for i in range(a.size):
        t = abs(a[i])
        if not t <= m:  # NaN propagates
            m = t
    return m


@njit(cache=True, parallel=True)
def particle_terms_media(rho, mass, rho0, c2, number_density, form_rho, vol, pterm, dens):
    """Per-particle factors with a medium per particle [E51]: ``V_j = m_j/rho_j``; the
    momentum term ``p'_j/rho_j^2`` ([E8]) or ``V_j^2 p'_j`` (number-density form); and the
    factor ``dens_i`` the continuity sum is multiplied by: ``rho_i`` or ``rho0_i`` ([E6],
    [E7]), ``rho_i V_i = m_i`` or ``rho0_i V_i`` (number-density form)."""
    for j in prange(rho.size):
        r = rho0[j] + rho[j]
        vol[j] = mass[j] / r
        p = c2[j] * rho[j]
        if number_density:
            pterm[j] = vol[j] * vol[j] * p
            dens[j] = mass[j] if form_rho else rho0[j] * vol[j]
        else:
            pterm[j] = p / (r * r)
            dens[j] = r if form_rho else rho0[j]


@njit(cache=True, parallel=True)
def scale_rows(ax, ay, s, active):
    """``a_i *= s_i`` for the particles listed in ``active``."""
    for a in prange(active.size):
        i = active[a]
        ax[i] *= s[i]
        ay[i] *= s[i]


@njit(cache=True)
def max_abs_product(a, b) -> float:
    """max |a_i b_i| (NaN propagates)."""
    m = 0.0
    for i in range(a.size):
        t = abs(a[i] * b[i])
        if not t <= m:
            m = t
    return m

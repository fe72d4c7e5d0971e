"""Numba kernels of standard SPH for linear acoustics [S6]-[S10].

Gather form over a CSR list: each particle i sums over its own neighbours, so the parallel
loop has no write conflicts (each pair is evaluated once from each side).
"""
from __future__ import annotations

import math

from numba import njit, prange

from .kernels import kernel_f


@njit(cache=True, parallel=True)
def particle_terms(rho, mass, rho0, c2, vol, pterm):
    """Per-particle factors of the pair sums: ``V_j = m_j / rho_j``, ``p'_j / rho_j^2`` [S8]-[S9]."""
    for j in prange(rho.size):
        r = rho0 + rho[j]
        vol[j] = mass[j] / r
        pterm[j] = c2 * rho[j] / (r * r)


@njit(cache=True, parallel=True)
def continuity_rate(x, y, u, v, rho, vol, offsets, nbrs, kid, h, rho0, form_rho, active, out):
    """[S6] (form_rho) or [S7]: ``d rho'_i/dt = rho_i|rho0 * sum_j V_j u_ij . grad_i W_ij``,
    for the particles i listed in ``active`` (others' rates are overwritten by boundaries)."""
    for a in prange(active.size):
        i = active[a]
        s = 0.0
        xi, yi, ui, vi = x[i], y[i], u[i], v[i]
        for k in range(offsets[i], offsets[i + 1]):
            j = nbrs[k]
            dx, dy = xi - x[j], yi - y[j]
            f = kernel_f(kid, math.sqrt(dx * dx + dy * dy), h)
            s += vol[j] * f * ((ui - u[j]) * dx + (vi - v[j]) * dy)
        out[i] = (rho0 + rho[i]) * s if form_rho else rho0 * s


@njit(cache=True, parallel=True)
def acceleration(x, y, pterm, mass, offsets, nbrs, kid, h, active, ax, ay):
    """[S8]: ``a_i = -sum_j m_j (p'_i/rho_i^2 + p'_j/rho_j^2) grad_i W_ij`` (pterm = p'/rho^2),
    for the particles i listed in ``active``."""
    for a in prange(active.size):
        i = active[a]
        sx = 0.0
        sy = 0.0
        xi, yi, pi_ = x[i], y[i], pterm[i]
        for k in range(offsets[i], offsets[i + 1]):
            j = nbrs[k]
            dx, dy = xi - x[j], yi - y[j]
            c = mass[j] * (pi_ + pterm[j]) * kernel_f(kid, math.sqrt(dx * dx + dy * dy), h)
            sx += c * dx
            sy += c * dy
        ax[i] = -sx
        ay[i] = -sy


@njit(cache=True, parallel=True)
def kick(u, v, ax, ay, dt):
    for i in prange(u.size):
        u[i] += dt * ax[i]
        v[i] += dt * ay[i]


@njit(cache=True, parallel=True)
def drift(x, y, rho, u, v, drho, dt):
    """[S10] first half of a step: ``rho' += dt D``, ``x += dt u``."""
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

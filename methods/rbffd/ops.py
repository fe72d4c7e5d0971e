"""Numba kernels of ``rbffd``: the fused right-hand side of linear acoustics [E68] inside an
RK4 stage [E71], and the hyperviscosity step [E70].

A stencil is a row of ``idx`` (N, n), the source node of each entry, with the weights of
``d/dx`` and ``d/dy`` in ``wx``, ``wy``. Mirror ghosts are not stored: an entry that stands
for a ghost points at its source node, and ``flip`` (int8) says whether the mirror reverses
that node's u (bit 0) and v (bit 1). Per node, ``cp``, ``cu``, ``cv`` scale the rates
(``rho0 c0^2`` and ``1/rho0``; 0 where a field is held: the normal velocity of a wall node, the
fields of driven and copied nodes).
"""
from __future__ import annotations

from numba import njit, prange


@njit(cache=True, inline="always")
def _signs(f):
    return 1.0 - 2.0 * (f & 1), 1.0 - 2.0 * ((f >> 1) & 1)


@njit(cache=True, parallel=True, fastmath=False)
def rk4_stage(p, u, v, idx, wx, wy, flip, cp, cu, cv, p0, u0, v0, ap, au, av, op, ou, ov,
              a, b, first):
    """One RK4 stage at every node i from the stage state (p, u, v): ``k = f(p, u, v)``
    [E68], then ``acc += a k`` (``acc = y0 + a k`` on the first stage) and
    ``out = y0 + b k`` (the next stage's state)."""
    n_nodes, n = idx.shape
    for i in prange(n_nodes):
        gp = 0.0
        gx = 0.0
        gy = 0.0
        for s in range(n):  # one pass over the stencil for the gradient and the divergence
            j = idx[i, s]
            su, sv = _signs(flip[i, s])
            pj = p[j]
            gx += wx[i, s] * pj
            gy += wy[i, s] * pj
            gp += wx[i, s] * (su * u[j]) + wy[i, s] * (sv * v[j])
        kp = -cp[i] * gp
        ku = -cu[i] * gx
        kv = -cv[i] * gy
        if first:
            ap[i] = p0[i] + a * kp
            au[i] = u0[i] + a * ku
            av[i] = v0[i] + a * kv
        else:
            ap[i] += a * kp
            au[i] += a * ku
            av[i] += a * kv
        op[i] = p0[i] + b * kp
        ou[i] = u0[i] + b * ku
        ov[i] = v0[i] + b * kv


@njit(cache=True, parallel=True, fastmath=False)
def hyperviscosity(p, u, v, idx, wh, flip, coef, mp, mu, mv, op, ou, ov):
    """``out = y + coef m Lap^k y`` for each field [E70]; ``m`` (per node, 0 or 1) holds the
    fields a boundary sets."""
    n_nodes, n = idx.shape
    for i in prange(n_nodes):
        hp = 0.0
        hu = 0.0
        hv = 0.0
        for s in range(n):
            j = idx[i, s]
            su, sv = _signs(flip[i, s])
            w = wh[i, s]
            hp += w * p[j]
            hu += w * (su * u[j])
            hv += w * (sv * v[j])
        op[i] = p[i] + coef * mp[i] * hp
        ou[i] = u[i] + coef * mu[i] * hu
        ov[i] = v[i] + coef * mv[i] * hv

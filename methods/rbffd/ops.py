"""Numba kernels of ``rbffd``: the fused right-hand side of linear acoustics [E68] inside an
RK4 stage [E71], and the hyperviscosity step [E70].

A stencil is a row of ``idx`` (N, n, uint32: numba adds no negative-index wrap to an
unsigned gather), the source node of each entry, with the weights of ``d/dx`` and ``d/dy`` in
``wx``, ``wy``. Mirror ghosts are not stored: an entry that stands for a ghost points at its
source node, and ``mirror`` (int8) indexes the table ``R`` (M, 4) of the 2 x 2 maps (row-major)
that give the ghost's velocity from its source's, ``I - 2 n n^T`` for a wall of normal n (0:
the identity, a real node). ``flags`` (N, uint8) marks with bit 1 the nodes whose stencil holds
a mirror image, so that the others, nearly all of them, neither read ``mirror`` nor branch on
it, and with bit 2 those whose pressure gradient has a correction: ``ptr``, ``col``, ``cx``,
``cy`` in CSR, the folded pressure ghosts of a wall's nodes [E72]. Per node, ``c`` scales the
three rates (0 where a field is held: the normal velocity of a node on a wall along an axis,
the fields of driven nodes).
"""
from __future__ import annotations

from numba import njit, prange


@njit(cache=True, inline="always")
def _velocity(q, j, f, R):
    """Velocity of stencil entry (j, f): node j's, or its mirror image's."""
    u, v = q[j, 1], q[j, 2]
    if f == 0:
        return u, v
    return R[f, 0] * u + R[f, 1] * v, R[f, 2] * u + R[f, 3] * v


@njit(cache=True, inline="always")
def _gradient_divergence(q, idx, wx, wy, mirror, R, i, ghosted):
    """d/dx p, d/dy p and div u at node i in one pass over its stencil."""
    gp = 0.0
    gx = 0.0
    gy = 0.0
    if ghosted:
        for s in range(idx.shape[1]):
            j = idx[i, s]
            pj = q[j, 0]
            uj, vj = _velocity(q, j, mirror[i, s], R)
            gx += wx[i, s] * pj
            gy += wy[i, s] * pj
            gp += wx[i, s] * uj + wy[i, s] * vj
    else:  # the same sums in the same order, without the mirror map
        for s in range(idx.shape[1]):
            j = idx[i, s]
            pj = q[j, 0]
            gx += wx[i, s] * pj
            gy += wy[i, s] * pj
            gp += wx[i, s] * q[j, 1] + wy[i, s] * q[j, 2]
    return gx, gy, gp


@njit(cache=True, parallel=True, fastmath=False)
def rk4_stage(q, idx, wx, wy, mirror, flags, ptr, col, cx, cy, R, c, q0, acc, out, a, b,
              first):
    """One RK4 stage at every node i from the stage state ``q`` (N, 3: p', u, v, one row a
    node so that a neighbour's three values are one gather): ``k = f(q)`` [E68], then
    ``acc += a k`` (``acc = q0 + a k`` on the first stage) and ``out = q0 + b k`` (the next
    stage's state). ``c`` (N, 3): the rates' scales ``-rho0 c0^2``, ``-1/rho0``, ``-1/rho0``."""
    for i in prange(idx.shape[0]):
        f = flags[i]
        gx, gy, gp = _gradient_divergence(q, idx, wx, wy, mirror, R, i, f & 1)
        if f & 2:
            for e in range(ptr[i], ptr[i + 1]):
                pj = q[col[e], 0]
                gx += cx[e] * pj
                gy += cy[e] * pj
        k0, k1, k2 = c[i, 0] * gp, c[i, 1] * gx, c[i, 2] * gy
        if first:
            acc[i, 0] = q0[i, 0] + a * k0
            acc[i, 1] = q0[i, 1] + a * k1
            acc[i, 2] = q0[i, 2] + a * k2
        else:
            acc[i, 0] += a * k0
            acc[i, 1] += a * k1
            acc[i, 2] += a * k2
        out[i, 0] = q0[i, 0] + b * k0
        out[i, 1] = q0[i, 1] + b * k1
        out[i, 2] = q0[i, 2] + b * k2


@njit(cache=True, parallel=True, fastmath=False)
def hyperviscosity(q, idx, wh, mirror, flags, R, coef, m, out):
    """``out = q + coef m Lap^k q`` for each field [E70]; ``m`` (N, 3, 0 or 1) holds the
    fields a boundary sets."""
    n_nodes, n = idx.shape
    for i in prange(n_nodes):
        hp = 0.0
        hu = 0.0
        hv = 0.0
        if flags[i] & 1:
            for s in range(n):
                j = idx[i, s]
                uj, vj = _velocity(q, j, mirror[i, s], R)
                w = wh[i, s]
                hp += w * q[j, 0]
                hu += w * uj
                hv += w * vj
        else:
            for s in range(n):
                j = idx[i, s]
                w = wh[i, s]
                hp += w * q[j, 0]
                hu += w * q[j, 1]
                hv += w * q[j, 2]
        out[i, 0] = q[i, 0] + coef * m[i, 0] * hp
        out[i, 1] = q[i, 1] + coef * m[i, 1] * hu
        out[i, 2] = q[i, 2] + coef * m[i, 2] * hv


@njit(cache=True)
def scale_rows(q, rows, keep):
    """``q[rows] *= keep`` (a sponge's damping once a step) without a temporary."""
    for r in range(rows.size):
        i = rows[r]
        q[i, 0] *= keep[r]
        q[i, 1] *= keep[r]
        q[i, 2] *= keep[r]

"""Numba kernels of the fourth-order staggered scheme (2,4) [E64]-[E66].

The fourth-order difference on the staggered half-points is Yee's applied to a corrected
field: ``G4 p = G2 (p - S L p / 24)`` and ``D4 u = (I - L S / 24) D2 u``, with ``L`` the
second difference along the difference's direction and ``S`` a 0/1 mask per cell and
direction (1 where the five cells of the row, two each side, are regular: [E65]). Where ``S``
is 1 around a face this is ``9/8 (p_i - p_{i-1}) - 1/24 (p_{i+1} - p_{i-2})``; where it is 0 it
is Yee's. ``L`` is symmetric and ``S`` diagonal, so ``D4 = -G4^T`` for any mask: the discrete
energy of the (weighted) scheme is kept exactly as for (2,2).

Each kernel takes the mask as four coefficients per face (velocity) or cell (pressure) on the
taps ``i+1, i, i-1, i-2`` (faces) and ``i+2, i+1, i, i-1`` (cells), built once in the set-up
(:func:`face_taps`, :func:`cell_taps`). The taps that would leave the grid always have
coefficient 0 (the mask is 0 on the two outer cells), so the first and last face or cell use
Yee's two taps and no index is clamped.

``acc`` and ``scale`` let one kernel both advance the fields (``acc = scale = 1``: exact, so
the leap-frog update is ``u - g dp``) and form the fourth-order-in-time correction of
[E66] into a work array (``acc = 0``).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .ops import copy_rows

C24 = 1.0 / 24.0


def face_taps(m: np.ndarray) -> np.ndarray:
    """Coefficients (4, n+1) of ``G2 (p - S L p/24)`` at faces 0..n from the cell mask ``m``
    (n,) along one direction: taps on cells ``f+1, f, f-1, f-2``."""
    n = m.size
    s = np.concatenate([[0.0], m, [0.0]])  # s[k + 1] = m[k], 0 outside
    f = np.arange(n + 1)
    sr, sl = s[f + 1], s[f]  # mask of the cells right (f) and left (f - 1) of face f
    return np.stack([-sr * C24, 1.0 + (2.0 * sr + sl) * C24, -(1.0 + (sr + 2.0 * sl) * C24),
                     sl * C24])


def cell_taps(m: np.ndarray) -> np.ndarray:
    """Coefficients (4, n) of ``(I - L S/24) D2 u`` at cells 0..n-1 from the mask ``m`` (n,):
    taps on faces ``c+2, c+1, c, c-1``."""
    s = np.concatenate([[0.0], m, [0.0]])
    c = np.arange(m.size)
    sl, s0, sr = s[c], s[c + 1], s[c + 2]
    return np.stack([-sr * C24, 1.0 + (2.0 * s0 + sr) * C24, -(1.0 + (2.0 * s0 + sl) * C24),
                     sl * C24])


# ------------------------------------------------------------------ uniform medium, no walls

@njit(cache=True, parallel=True, fastmath=False)
def velocity4(p, u, v, cu, fx, fy, acc):
    """``u = acc u - cu G4x p``, ``v = acc v - cu G4y p`` on interior faces (taps ``fx``,
    ``fy`` from :func:`face_taps`)."""
    nx, ny = p.shape
    for i in prange(nx):
        if ny > 1:
            v[i, 1] = acc * v[i, 1] - cu * (p[i, 1] - p[i, 0])
        for j in range(2, ny - 1):
            v[i, j] = acc * v[i, j] - cu * (fy[0, j] * p[i, j + 1] + fy[1, j] * p[i, j]
                                            + fy[2, j] * p[i, j - 1] + fy[3, j] * p[i, j - 2])
        if ny > 2:
            v[i, ny - 1] = acc * v[i, ny - 1] - cu * (p[i, ny - 1] - p[i, ny - 2])
        if i == 1 or (i == nx - 1 and i > 0):
            for j in range(ny):
                u[i, j] = acc * u[i, j] - cu * (p[i, j] - p[i - 1, j])
        elif i > 1:
            a0, a1, a2, a3 = fx[0, i], fx[1, i], fx[2, i], fx[3, i]
            for j in range(ny):
                u[i, j] = acc * u[i, j] - cu * (a0 * p[i + 1, j] + a1 * p[i, j]
                                                + a2 * p[i - 1, j] + a3 * p[i - 2, j])


@njit(cache=True, parallel=True, fastmath=False)
def pressure4(out, base, u, v, cp, cx, cy, scale):
    """``out = base - scale cp D4 u`` (taps ``cx``, ``cy`` from :func:`cell_taps`)."""
    nx, ny = out.shape
    for i in prange(nx):
        # the outer cells' taps are Yee's (0, 1, -1, 0): their clamped indices read 0 times
        b0, b1, b2, b3 = cx[0, i], cx[1, i], cx[2, i], cx[3, i]
        ip2 = min(i + 2, nx)
        im1 = max(i - 1, 0)
        for j in range(min(1, ny)):
            dvx = b0 * u[ip2, j] + b1 * u[i + 1, j] + b2 * u[i, j] + b3 * u[im1, j]
            out[i, j] = base[i, j] - scale * cp * (dvx + v[i, j + 1] - v[i, j])
        for j in range(1, ny - 1):  # branch-free, so that it vectorises
            dvx = b0 * u[ip2, j] + b1 * u[i + 1, j] + b2 * u[i, j] + b3 * u[im1, j]
            dvy = (cy[0, j] * v[i, j + 2] + cy[1, j] * v[i, j + 1] + cy[2, j] * v[i, j]
                   + cy[3, j] * v[i, j - 1])
            out[i, j] = base[i, j] - scale * cp * (dvx + dvy)
        for j in range(max(ny - 1, 1), ny):
            dvx = b0 * u[ip2, j] + b1 * u[i + 1, j] + b2 * u[i, j] + b3 * u[im1, j]
            out[i, j] = base[i, j] - scale * cp * (dvx + v[i, j + 1] - v[i, j])


# ---------------------------------------------------------------- weighted: walls and media

@njit(cache=True, parallel=True, fastmath=False)
def velocity4_walls(p, u, v, gu, gv, sx, sy, acc):
    """[E65] with the weighted scheme's face coefficients ``g`` (0 on closed faces) and the
    per-cell masks ``sx``, ``sy`` (nx, ny)."""
    nx, ny = p.shape
    for i in prange(nx):
        for j in range(1, ny):
            sr, sl = sy[i, j], sy[i, j - 1]
            d = p[i, j] - p[i, j - 1]
            if sr != 0.0 or sl != 0.0:  # both taps inside: the mask is 0 at j < 2, j > ny-3
                d = (-sr * C24 * p[i, j + 1] + (1.0 + (2.0 * sr + sl) * C24) * p[i, j]
                     - (1.0 + (sr + 2.0 * sl) * C24) * p[i, j - 1] + sl * C24 * p[i, j - 2])
            v[i, j] = acc * v[i, j] - gv[i, j] * d
        if i > 0:
            for j in range(ny):
                sr, sl = sx[i, j], sx[i - 1, j]
                d = p[i, j] - p[i - 1, j]
                if sr != 0.0 or sl != 0.0:
                    d = (-sr * C24 * p[i + 1, j] + (1.0 + (2.0 * sr + sl) * C24) * p[i, j]
                         - (1.0 + (sr + 2.0 * sl) * C24) * p[i - 1, j] + sl * C24 * p[i - 2, j])
                u[i, j] = acc * u[i, j] - gu[i, j] * d


@njit(cache=True, parallel=True, fastmath=False)
def pressure4_walls(out, base, u, v, Au, Av, cpv, sx, sy, scale):
    """``out = base - scale cpv (I - L S/24) D2(A u)`` per direction [E65]."""
    nx, ny = out.shape
    for i in prange(nx):
        for j in range(ny):
            wx = Au[i + 1, j] * u[i + 1, j] - Au[i, j] * u[i, j]
            s0 = sx[i, j]
            sl = sx[i - 1, j] if i > 0 else 0.0
            sr = sx[i + 1, j] if i < nx - 1 else 0.0
            if sl != 0.0 or s0 != 0.0 or sr != 0.0:  # then 1 <= i <= nx - 2
                wl = Au[i, j] * u[i, j] - Au[i - 1, j] * u[i - 1, j]
                wr = Au[i + 2, j] * u[i + 2, j] - Au[i + 1, j] * u[i + 1, j]
                wx = wx - (sr * wr - 2.0 * s0 * wx + sl * wl) * C24
            wy = Av[i, j + 1] * v[i, j + 1] - Av[i, j] * v[i, j]
            s0 = sy[i, j]
            sl = sy[i, j - 1] if j > 0 else 0.0
            sr = sy[i, j + 1] if j < ny - 1 else 0.0
            if sl != 0.0 or s0 != 0.0 or sr != 0.0:
                wl = Av[i, j] * v[i, j] - Av[i, j - 1] * v[i, j - 1]
                wr = Av[i, j + 2] * v[i, j + 2] - Av[i, j + 1] * v[i, j + 1]
                wy = wy - (sr * wr - 2.0 * s0 * wy + sl * wl) * C24
            out[i, j] = base[i, j] - scale * cpv[i, j] * (wx + wy)


# ------------------------------------------------------------------------------- stepping

@njit(cache=True)
def steps4(p, u, v, cu, cp, fx, fy, cx, cy, nsteps, copy_src, copy_dst, dablain, tu, tv, ph):
    """``nsteps`` steps of (2,4), leap-frog or with the correction of [E66] (``dablain``)."""
    for _ in range(nsteps):
        q = p
        if dablain:
            velocity4(p, tu, tv, cu, fx, fy, 0.0)
            copy_rows(tu, copy_src, copy_dst)
            pressure4(ph, p, tu, tv, cp, cx, cy, 1.0 / 12.0)
            copy_rows(ph, copy_src, copy_dst)
            q = ph
        velocity4(q, u, v, cu, fx, fy, 1.0)
        copy_rows(u, copy_src, copy_dst)
        pressure4(p, p, u, v, cp, cx, cy, 1.0)
        copy_rows(p, copy_src, copy_dst)


@njit(cache=True)
def steps4_walls(p, u, v, gu, gv, Au, Av, cpv, sx, sy, nsteps, copy_src, copy_dst, dablain,
                 tu, tv, ph):
    """``nsteps`` steps of the weighted (2,4) scheme [E65]-[E66]."""
    for _ in range(nsteps):
        q = p
        if dablain:
            velocity4_walls(p, tu, tv, gu, gv, sx, sy, 0.0)
            copy_rows(tu, copy_src, copy_dst)
            pressure4_walls(ph, p, tu, tv, Au, Av, cpv, sx, sy, 1.0 / 12.0)
            copy_rows(ph, copy_src, copy_dst)
            q = ph
        velocity4_walls(q, u, v, gu, gv, sx, sy, 1.0)
        copy_rows(u, copy_src, copy_dst)
        pressure4_walls(p, p, u, v, Au, Av, cpv, sx, sy, 1.0)
        copy_rows(p, copy_src, copy_dst)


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
# The loops over j run on row views sliced so that every index is the loop counter plus a
# constant >= 0: numba then emits no negative-index wrap-around and LLVM vectorises them. The
# taps along j are the same column over the interior (:func:`uniform_run`), so the interior
# loop takes them as scalars; the few columns outside it read the tap arrays.


@njit(cache=True)
def uniform_run(t: np.ndarray, lo: int, hi: int) -> tuple[int, int]:
    """The run ``[a, b)`` inside ``[lo, hi)`` of tap columns ``t[:, j]`` equal to the middle
    one (``a == b`` if the range is empty)."""
    if hi <= lo:
        return lo, lo
    mid = (lo + hi) // 2
    a, b = mid, mid + 1
    while a > lo and _same_column(t, a - 1, mid):
        a -= 1
    while b < hi and _same_column(t, b, mid):
        b += 1
    return a, b


@njit(cache=True, inline="always")
def _same_column(t, j, k):
    return t[0, j] == t[0, k] and t[1, j] == t[1, k] and t[2, j] == t[2, k] and t[3, j] == t[3, k]


@njit(cache=True, inline="always")
def _v_face(pi, vi, j, cu, fy, acc):
    vi[j] = acc * vi[j] - cu * (fy[0, j] * pi[j + 1] + fy[1, j] * pi[j] + fy[2, j] * pi[j - 1]
                                + fy[3, j] * pi[j - 2])


@njit(cache=True, parallel=True, fastmath=False)
def velocity4(p, u, v, cu, fx, fy, acc):
    """``u = acc u - cu G4x p``, ``v = acc v - cu G4y p`` on interior faces (taps ``fx``,
    ``fy`` from :func:`face_taps`)."""
    nx, ny = p.shape
    lo, hi = uniform_run(fy, 2, ny - 1)
    c = min(lo, ny)  # a column that exists (the loop below is empty when lo does not)
    a0, a1, a2, a3 = fy[0, c], fy[1, c], fy[2, c], fy[3, c]
    for i in prange(nx):
        pi, vi = p[i], v[i]
        if ny > 1:
            vi[1] = acc * vi[1] - cu * (pi[1] - pi[0])
        for j in range(2, lo):
            _v_face(pi, vi, j, cu, fy, acc)
        pw, vw = pi[max(lo - 2, 0):], vi[lo:hi]
        for k in range(hi - lo):  # face lo + k
            vw[k] = acc * vw[k] - cu * (a0 * pw[k + 3] + a1 * pw[k + 2] + a2 * pw[k + 1]
                                        + a3 * pw[k])
        for j in range(max(hi, 2), ny - 1):
            _v_face(pi, vi, j, cu, fy, acc)
        if ny > 2:
            vi[ny - 1] = acc * vi[ny - 1] - cu * (pi[ny - 1] - pi[ny - 2])
        if i == 1 or (i == nx - 1 and i > 0):
            ui, pl = u[i], p[i - 1]
            for j in range(ny):
                ui[j] = acc * ui[j] - cu * (pi[j] - pl[j])
        elif i > 1:
            b0, b1, b2, b3 = fx[0, i], fx[1, i], fx[2, i], fx[3, i]
            ui, pr, pl, pll = u[i], p[i + 1], p[i - 1], p[i - 2]
            for j in range(ny):
                ui[j] = acc * ui[j] - cu * (b0 * pr[j] + b1 * pi[j] + b2 * pl[j] + b3 * pll[j])


@njit(cache=True, inline="always")
def _p_cell(oi, bi, ua, ub, uc, ud, vi, j, s, b0, b1, b2, b3, cy):
    dvx = b0 * ua[j] + b1 * ub[j] + b2 * uc[j] + b3 * ud[j]
    dvy = cy[0, j] * vi[j + 2] + cy[1, j] * vi[j + 1] + cy[2, j] * vi[j] + cy[3, j] * vi[j - 1]
    oi[j] = bi[j] - s * (dvx + dvy)


@njit(cache=True, parallel=True, fastmath=False)
def pressure4(out, base, u, v, cp, cx, cy, scale):
    """``out = base - scale cp D4 u`` (taps ``cx``, ``cy`` from :func:`cell_taps`); ``out``
    may be ``base`` (the update in place)."""
    nx, ny = out.shape
    lo, hi = uniform_run(cy, 1, ny - 1)
    c = min(lo, ny - 1)
    c0, c1, c2, c3 = cy[0, c], cy[1, c], cy[2, c], cy[3, c]
    s = scale * cp
    # in place, the interior loop reads and writes one view: two views of one array would
    # fail LLVM's overlap check and run scalar
    inplace = out.ctypes.data == base.ctypes.data
    for i in prange(nx):
        b0, b1, b2, b3 = cx[0, i], cx[1, i], cx[2, i], cx[3, i]
        # the outer cells' taps are Yee's (0, 1, -1, 0): their clamped rows are read 0 times
        ua, ub, uc, ud = u[min(i + 2, nx)], u[i + 1], u[i], u[max(i - 1, 0)]
        oi, bi, vi = out[i], base[i], v[i]
        for j in range(min(1, ny)):
            dvx = b0 * ua[j] + b1 * ub[j] + b2 * uc[j] + b3 * ud[j]
            oi[j] = bi[j] - s * (dvx + vi[j + 1] - vi[j])
        for j in range(1, lo):
            _p_cell(oi, bi, ua, ub, uc, ud, vi, j, s, b0, b1, b2, b3, cy)
        ow, vw = oi[lo:hi], vi[max(lo - 1, 0):]
        uaw, ubw, ucw, udw = ua[lo:hi], ub[lo:hi], uc[lo:hi], ud[lo:hi]
        if inplace:
            for k in range(hi - lo):  # cell lo + k
                dvx = b0 * uaw[k] + b1 * ubw[k] + b2 * ucw[k] + b3 * udw[k]
                dvy = c0 * vw[k + 3] + c1 * vw[k + 2] + c2 * vw[k + 1] + c3 * vw[k]
                ow[k] = ow[k] - s * (dvx + dvy)
        else:
            bw = bi[lo:hi]
            for k in range(hi - lo):
                dvx = b0 * uaw[k] + b1 * ubw[k] + b2 * ucw[k] + b3 * udw[k]
                dvy = c0 * vw[k + 3] + c1 * vw[k + 2] + c2 * vw[k + 1] + c3 * vw[k]
                ow[k] = bw[k] - s * (dvx + dvy)
        for j in range(max(hi, 1), ny - 1):
            _p_cell(oi, bi, ua, ub, uc, ud, vi, j, s, b0, b1, b2, b3, cy)
        for j in range(max(ny - 1, 1), ny):
            dvx = b0 * ua[j] + b1 * ub[j] + b2 * uc[j] + b3 * ud[j]
            oi[j] = bi[j] - s * (dvx + vi[j + 1] - vi[j])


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


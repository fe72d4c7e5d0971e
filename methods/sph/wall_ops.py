"""Numba kernels of the SPH wall particles [E35]-[E36] (orchestration: :mod:`.walls`).

Shapes reach the kernels as rows ``(kind, a, b, c, d)``: a half-plane (kind 0) as its point
``(a, b)`` and its unit normal ``(c, d)`` out of the solid; a disc (kind 1) as its centre
``(a, b)`` and radius ``c``. Every wall particle ``w`` carries the row of its obstacle.
"""
from __future__ import annotations

import math

from numba import njit, prange, uint64

from .kernels import kernel_w

HALF_PLANE, DISC = 0, 1


@njit(cache=True, inline="always")
def _closest(shape, px, py):
    """Closest boundary point and outward unit normal (out of the solid) of the point p."""
    if shape[0] == HALF_PLANE:
        nx, ny = shape[3], shape[4]
        sd = (px - shape[1]) * nx + (py - shape[2]) * ny
        return px - sd * nx, py - sd * ny, nx, ny
    dx, dy = px - shape[1], py - shape[2]
    r = math.hypot(dx, dy)
    if r == 0.0:
        nx, ny = 1.0, 0.0
    else:
        nx, ny = dx / r, dy / r
    return shape[1] + shape[3] * nx, shape[2] + shape[3] * ny, nx, ny


@njit(cache=True, parallel=True)
def mirror_positions(x, y, src, dst, shapes, shape_of):
    """Ghost ``dst[k]`` at the mirror image of fluid particle ``src[k]`` across the tangent at
    its closest wall point, ``x_g = 2 c - x_s`` (exact reflection for a half-plane)."""
    for k in prange(dst.size):
        s, g = src[k], dst[k]
        cx, cy, _, _ = _closest(shapes[shape_of[k]], x[s], y[s])
        x[g] = 2.0 * cx - x[s]
        y[g] = 2.0 * cy - y[s]


@njit(cache=True, parallel=True)
def mirror_density(rho, src, dst):
    """Ghosts carry their fluid particle's rho' (and so its p')."""
    for k in prange(dst.size):
        rho[dst[k]] = rho[src[k]]


@njit(cache=True, parallel=True)
def mirror_velocity(x, y, u, v, src, dst, shapes, shape_of):
    """Ghost velocity: the fluid particle's with its normal component reversed,
    ``u_g = u_s - 2 (u_s . n) n``, n the wall normal at the fluid particle's closest point."""
    for k in prange(dst.size):
        s, g = src[k], dst[k]
        _, _, nx, ny = _closest(shapes[shape_of[k]], x[s], y[s])
        un = u[s] * nx + v[s] * ny
        u[g] = u[s] - 2.0 * un * nx
        v[g] = v[s] - 2.0 * un * ny


@njit(cache=True, parallel=True)
def mirror_rows(x, y, g, src, dst, shapes, shape_of):
    """``g[dst[k]] = g_s - 2 (g_s . n) n`` for an (n, 2) vector field g."""
    for k in prange(dst.size):
        s, t = src[k], dst[k]
        _, _, nx, ny = _closest(shapes[shape_of[k]], x[s], y[s])
        gn = g[s, 0] * nx + g[s, 1] * ny
        g[t, 0] = g[s, 0] - 2.0 * gn * nx
        g[t, 1] = g[s, 1] - 2.0 * gn * ny


@njit(cache=True, parallel=True)
def mirror_sym(x, y, L, use, src, dst, shapes, shape_of):
    """``L[dst[k]] = R L_s R`` for symmetric 2x2 rows ``(xx, xy, yy)``, ``R = I - 2 n n``
    (a reflection: ``R = R^T = R^-1``), and ``use`` copied."""
    for k in prange(dst.size):
        s, t = src[k], dst[k]
        _, _, nx, ny = _closest(shapes[shape_of[k]], x[s], y[s])
        rxx, rxy, ryy = 1.0 - 2.0 * nx * nx, -2.0 * nx * ny, 1.0 - 2.0 * ny * ny
        a, b, c = L[s, 0], L[s, 1], L[s, 2]
        # (R L) then (R L) R, R symmetric
        mxx, mxy = rxx * a + rxy * b, rxx * b + rxy * c
        myx, myy = rxy * a + ryy * b, rxy * b + ryy * c
        L[t, 0] = mxx * rxx + mxy * rxy
        L[t, 1] = mxx * rxy + mxy * ryy
        L[t, 2] = myx * rxy + myy * ryy
        use[t] = use[s]


@njit(cache=True, parallel=True)
def dummy_fields(x, y, rho, u, v, offsets, nbrs, n_fluid, walls, normals, kid, h, density):
    """Adami et al. (2012) fixed wall particles, without gravity or wall acceleration:
    ``rho'_w = sum_f rho'_f W_wf / sum_f W_wf`` over the fluid neighbours f (``density`` True)
    or ``u_w = u~ - 2 (u~ . n_w) n_w`` with ``u~`` the same Shepard mean of the fluid velocity
    (free slip: the normal velocity reversed, the tangential kept). A wall particle with no
    fluid neighbour gets zero. Fluid particles are the indices below ``n_fluid``."""
    for a in prange(walls.size):
        w = walls[a]
        sw = 0.0
        s0 = 0.0
        s1 = 0.0
        xw, yw = x[w], y[w]
        for k in range(uint64(offsets[w]), uint64(offsets[w + 1])):
            j = uint64(nbrs[k])
            if j >= n_fluid:
                continue
            wk = kernel_w(kid, math.hypot(xw - x[j], yw - y[j]), h)
            sw += wk
            if density:
                s0 += wk * rho[j]
            else:
                s0 += wk * u[j]
                s1 += wk * v[j]
        if density:
            rho[w] = s0 / sw if sw > 0.0 else 0.0
        else:
            if sw > 0.0:
                s0 /= sw
                s1 /= sw
            nx, ny = normals[a, 0], normals[a, 1]
            un = s0 * nx + s1 * ny
            u[w] = s0 - 2.0 * un * nx
            v[w] = s1 - 2.0 * un * ny


@njit(cache=True, parallel=True)
def kernel_sums(x, y, offsets, nbrs, kid, h, targets, out):
    """``out[a] = sum_j W(|x_i - x_j|) + W(0)`` for ``i = targets[a]`` (self included): the
    number density whose inverse estimates a particle's volume."""
    w0 = kernel_w(kid, 0.0, h)
    for a in prange(targets.size):
        i = targets[a]
        s = w0
        for k in range(uint64(offsets[i]), uint64(offsets[i + 1])):
            j = uint64(nbrs[k])
            s += kernel_w(kid, math.hypot(x[i] - x[j], y[i] - y[j]), h)
        out[a] = s

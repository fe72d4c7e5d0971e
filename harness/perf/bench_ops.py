"""Numba kernels used only to measure the machine (``harness bench``)."""
from __future__ import annotations

import math

from numba import njit, prange, uint64

from methods.sph.kernels import kernel_f


@njit(cache=True, parallel=True)
def stream_copy(a, b):
    """STREAM copy ``b = a``: 16 bytes moved per float64 element (one read, one write)."""
    for i in prange(a.size):
        b[i] = a[i]


@njit(cache=True, parallel=True)
def sph_rhs_roofline(offsets, x, y, sx, sy, sp, sm, su, sv, svol, pterm, u, v, rho, rho0, kid, h,
                     f, out):
    """The SPH right-hand side's arithmetic without its neighbour gathers: a compute roofline.

    The same operations per list entry as :func:`methods.sph.ops.acceleration` followed by
    :func:`methods.sph.ops.continuity_rate` (squared distance, square root, kernel, stored
    ``F``, momentum and continuity sums), on the same CSR ranges, but the neighbour's
    position and fields come from short contiguous arrays (one lattice stencil, in L1)
    indexed by the entry's slot instead of gathers ``x[nbrs[k]]``; ``x, y`` of the particle
    itself are read contiguously (zeros: the stencil holds the neighbours' offsets)."""
    for i in prange(pterm.size):
        k0, k1 = uint64(offsets[i]), uint64(offsets[i + 1])
        xi, yi, pi_, ui, vi = x[i], y[i], pterm[i], u[i], v[i]
        for k in range(k0, k1):
            s = k - k0
            dx, dy = xi - sx[s], yi - sy[s]
            f[k] = dx * dx + dy * dy
        for k in range(k0, k1):
            f[k] = kernel_f(kid, math.sqrt(f[k]), h)
        ax = 0.0
        ay = 0.0
        for k in range(k0, k1):
            s = k - k0
            dx, dy = xi - sx[s], yi - sy[s]
            c = sm[s] * (pi_ + sp[s]) * f[k]
            ax += c * dx
            ay += c * dy
        d = 0.0
        for k in range(k0, k1):
            s = k - k0
            dx, dy = xi - sx[s], yi - sy[s]
            d += svol[s] * f[k] * ((ui - su[s]) * dx + (vi - sv[s]) * dy)
        out[0, i] = -ax
        out[1, i] = -ay
        out[2, i] = (rho0 + rho[i]) * d



# -- references of the CI speed guard (harness.perf.guard) ------------------------------------
# Plain loops with the memory pattern of each hot path and none of its code, so that a change
# of ours cannot move them while a slower or faster CPU moves both alike. Frozen: editing one
# invalidates the committed baseline.

@njit(cache=True, parallel=True)
def ref_stencil(p, q, steps):
    """``steps`` sweeps of a 5-point stencil between two grids: streaming like the Yee update."""
    n, m = p.shape
    for _ in range(steps):
        for i in prange(1, n - 1):
            for j in range(1, m - 1):
                q[i, j] = 0.25 * (p[i - 1, j] + p[i + 1, j] + p[i, j - 1] + p[i, j + 1])
        for i in prange(1, n - 1):
            for j in range(1, m - 1):
                p[i, j] = q[i, j]


@njit(cache=True, parallel=True)
def ref_gather(offsets, nbrs, x, y, a, out):
    """Per particle, a sum over its CSR entries with the gathers, a square root and a
    division per entry: the latency-bound pattern of the SPH passes."""
    for i in prange(x.size):
        s = 0.0
        xi, yi = x[i], y[i]
        for k in range(offsets[i], offsets[i + 1]):
            j = nbrs[k]
            dx, dy = xi - x[j], yi - y[j]
            s += a[j] / (1.0 + math.sqrt(dx * dx + dy * dy))
        out[i] = s


@njit(cache=True, parallel=True)
def ref_cell_scan(x, y, cell, ncx, ncy, start, members, r2, out):
    """Per particle, a scan of the 3 x 3 cells around it counting the points within r: the
    pattern of a cell-linked neighbour search (``start``/``members`` from a counting sort)."""
    for i in prange(x.size):
        cx = min(int(x[i] / cell), ncx - 1)
        cy = min(int(y[i] / cell), ncy - 1)
        c = 0
        for ax in range(max(cx - 1, 0), min(cx + 2, ncx)):
            for ay in range(max(cy - 1, 0), min(cy + 2, ncy)):
                b = ax * ncy + ay
                for s in range(start[b], start[b + 1]):
                    j = members[s]
                    dx, dy = x[i] - x[j], y[i] - y[j]
                    if dx * dx + dy * dy < r2:
                        c += 1
        out[i] = c

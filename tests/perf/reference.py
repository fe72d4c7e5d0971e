"""Independent numpy implementations of the schemes, for exact checks of the numba kernels.

Written from the equations of docs/equations.md, not from the kernels (no import from ``methods``): the
cubic spline [E5] and ``F = W'(r)/r``; the SPH rates [E6] and [E8]; corrective SPH's
consistent form [E13]-[E16] (corrected divergence and gradient at particles with full kernel
support, delta-SPH density diffusion with delta = 0.1, standard [E6]/[E8] at truncated edges,
as the csph module docstring states); and the Yee update [E17]-[E18] with rigid outer faces.

Particle neighbours come from ``scipy.spatial.cKDTree`` (not the suite's CSR lists), padded
to a fixed width: a missing neighbour is the particle itself with ``F = 0``, so it adds
nothing. Rates are evaluated for a few particles only, so a check costs milliseconds at any N.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

#: kernel support in units of h (cubic spline [E5])
SUPPORT = 2.0
#: csph consistent form: delta of the density diffusion, and the relative-determinant guard
CSPH_DELTA = 0.1
CSPH_MIN_REL_DET = 1e-3


def cubic_w(r, h: float) -> np.ndarray:
    """[E5] ``W(r, h)``: ``a (1 - 1.5 q^2 + 0.75 q^3)`` on [0, 1), ``a/4 (2 - q)^3`` on [1, 2)."""
    q = np.asarray(r, float) / h
    a = 10.0 / (7.0 * math.pi * h * h)
    t = np.clip(2.0 - q, 0.0, None)
    return a * np.where(q < 1.0, 1.0 - 1.5 * q**2 + 0.75 * q**3, 0.25 * t**3)


def cubic_f(r, h: float) -> np.ndarray:
    """``F = W'(r)/r`` of [E5] for r > 0 (``grad_i W_ij = F x_ij``); 0 beyond the support."""
    r = np.asarray(r, float)
    q = r / h
    a = 10.0 / (7.0 * math.pi * h * h)
    t = np.clip(2.0 - q, 0.0, None)
    dw_dq = np.where(q < 1.0, -3.0 * q + 2.25 * q**2, -0.75 * t**2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(r > 0, a * dw_dq / (h * r), 0.0)


class Pairs:
    """Every neighbour within the kernel support of the particles ``idx``, padded.

    ``j[a, :]`` are the neighbours of particle ``idx[a]`` (itself where there are fewer than
    the width), ``dx, dy = x_i - x_j``, ``f = F(|x_ij|)`` (0 for the padding and beyond 2h)."""

    def __init__(self, tree: cKDTree, x, y, h: float, idx, width: int = 32):
        idx = np.asarray(idx)
        n = x.size
        while True:  # widen until every neighbourhood ends in padding
            _, j = tree.query(np.column_stack([x[idx], y[idx]]), k=width,
                              distance_upper_bound=SUPPORT * h * (1 + 1e-9))
            if np.all(j[:, -1] >= n):
                break
            width *= 2
        j = np.where(j >= n, idx[:, None], j)
        self.idx, self.j = idx, j
        self.move(x, y, h)

    def move(self, x, y, h: float) -> Pairs:
        """The same pairs at new positions (acoustic displacements never change them)."""
        j, idx = self.j, self.idx
        self.dx = x[idx][:, None] - x[j]
        self.dy = y[idx][:, None] - y[j]
        r = np.hypot(self.dx, self.dy)
        self.f = np.where(j == idx[:, None], 0.0, cubic_f(r, h))
        return self

    def neighbours(self) -> np.ndarray:
        return np.unique(self.j)


def tree_of(x, y) -> cKDTree:
    return cKDTree(np.column_stack([x, y]))


def sph_rates(x, y, rho, u, v, mass, h, rho0, c2, idx=None, form_rho: bool = True,
              pairs: Pairs | None = None):
    """[E6] (form "rho") or [E7] and [E8] at the particles ``idx`` (or those of ``pairs``):
    (drho/dt, ax, ay)."""
    P = pairs if pairs is not None else Pairs(tree_of(x, y), x, y, h, idx)
    i, j = P.idx[:, None], P.j
    vol = mass / (rho0 + rho)
    pterm = c2 * rho / (rho0 + rho) ** 2
    s = np.sum(vol[j] * P.f * ((u[i] - u[j]) * P.dx + (v[i] - v[j]) * P.dy), axis=1)
    drho = ((rho0 + rho[P.idx]) if form_rho else rho0) * s
    c = mass[j] * (pterm[i] + pterm[j]) * P.f
    return drho, -np.sum(c * P.dx, axis=1), -np.sum(c * P.dy, axis=1)


def full_support(x, y, h) -> np.ndarray:
    """Particles whose support disc lies inside the cloud's bounding box (csph's interior)."""
    r = SUPPORT * h
    return (x >= x.min() + r) & (x <= x.max() - r) & (y >= y.min() + r) & (y <= y.max() - r)


def _csph_matrices(P: Pairs, vol, rho):
    """[E13] ``M_i = sum_j V_j d_a W_ij (x_j - x_i)^b``, its guarded inverse, and the
    corrected gradient [E14] of rho' (the plain sum where M_i is near-singular)."""
    j = P.j
    w = vol[j] * P.f
    M = np.empty((P.idx.size, 2, 2))
    M[:, 0, 0] = -np.sum(w * P.dx * P.dx, axis=1)
    M[:, 0, 1] = M[:, 1, 0] = -np.sum(w * P.dx * P.dy, axis=1)
    M[:, 1, 1] = -np.sum(w * P.dy * P.dy, axis=1)
    det = np.linalg.det(M)
    half_tr = 0.5 * (M[:, 0, 0] + M[:, 1, 1])
    ok = (half_tr > 0) & (det > CSPH_MIN_REL_DET * half_tr**2)
    Minv = np.where(ok[:, None, None], np.linalg.inv(np.where(ok[:, None, None], M, np.eye(2))),
                    np.eye(2))
    d = rho[j] - rho[P.idx][:, None]
    s = np.stack([np.sum(w * d * P.dx, axis=1), np.sum(w * d * P.dy, axis=1)], axis=1)
    g = np.einsum("nab,nb->na", Minv, s)
    return Minv, ok, g


def csph_rates(x, y, rho, u, v, mass, h, rho0, c0, idx, interior):
    """csph, consistent form, at the particles ``idx``: (drho/dt, ax, ay) with
    ``drho_i = -rho_i tr(L_i sum_j V_j (u_j - u_i) (x) grad_i W_ij) + D_i`` [E15]-[E16],
    ``D_i = -2 delta h c0 sum_j V_j F_ij (rho'_j - rho'_i + (g_i + g_j).x_ij / 2)``, and
    ``a_i = -c0^2 g_i / rho_i`` [E14]/[E16]; ``L_i = I`` and the standard [E8] where the support
    is truncated (not ``interior``) or ``M_i`` is near-singular."""
    tree = tree_of(x, y)
    vol = mass / (rho0 + rho)
    c2 = c0 * c0
    P = Pairs(tree, x, y, h, idx)
    ring = P.neighbours()
    Minv, ok, g_i = _csph_matrices(P, vol, rho)
    g = np.full((x.size, 2), np.nan)  # only where computed: a use elsewhere shows as NaN
    g[ring] = _csph_matrices(Pairs(tree, x, y, h, ring), vol, rho)[2]
    g[P.idx] = g_i
    corrected = interior[P.idx] & ok
    L = np.where(corrected[:, None, None], Minv, np.eye(2))
    i, j = P.idx[:, None], P.j
    c = vol[j] * P.f
    du, dv = u[j] - u[i], v[j] - v[i]
    bxx, bxy = np.sum(c * du * P.dx, axis=1), np.sum(c * du * P.dy, axis=1)
    byx, byy = np.sum(c * dv * P.dx, axis=1), np.sum(c * dv * P.dy, axis=1)
    div = L[:, 0, 0] * bxx + L[:, 0, 1] * (bxy + byx) + L[:, 1, 1] * byy
    gx, gy = g[:, 0], g[:, 1]
    sd = np.sum(c * (rho[j] - rho[i] + 0.5 * ((gx[i] + gx[j]) * P.dx + (gy[i] + gy[j]) * P.dy)),
                axis=1)
    nu = CSPH_DELTA * h * c0
    drho = -(rho0 + rho[P.idx]) * div - 2.0 * nu * sd
    pterm = c2 * rho / (rho0 + rho) ** 2
    cs = mass[j] * (pterm[i] + pterm[j]) * P.f
    std = np.stack([-np.sum(cs * P.dx, axis=1), -np.sum(cs * P.dy, axis=1)], axis=1)
    acc = np.where(corrected[:, None], -c2 / (rho0 + rho[P.idx])[:, None] * g_i, std)
    return drho, acc[:, 0], acc[:, 1]


# -- Yee [E17]-[E18] -------------------------------------------------------------------------
def yee_step(p, u, v, cu: float, cp: float) -> None:
    """One step in place: ``u -= cu grad p`` on interior faces, then ``p -= cp div u``.
    ``cu = dt/(rho0 dx)``, ``cp = rho0 c0^2 dt/dx``; the outermost faces (walls) stay 0."""
    u[1:-1, :] -= cu * (p[1:, :] - p[:-1, :])
    v[:, 1:-1] -= cu * (p[:, 1:] - p[:, :-1])
    p -= cp * (u[1:, :] - u[:-1, :] + v[:, 1:] - v[:, :-1])


def yee_energy(p, u, v, cu: float, cp: float) -> float:
    """The discrete energy Yee conserves exactly with rigid walls, up to a constant factor:
    ``|p^n|^2 / cp + (u^{n-1/2} . u^{n+1/2}) / cu``, with ``u^{n+1/2} = u^{n-1/2} - cu grad p^n``
    on the interior faces, i.e. ``|p|^2/cp + |u|^2/cu - u_interior . grad p``."""
    gx = u[1:-1, :] * (p[1:, :] - p[:-1, :])
    gy = v[:, 1:-1] * (p[:, 1:] - p[:, :-1])
    return float(np.vdot(p, p) / cp + (np.vdot(u, u) + np.vdot(v, v)) / cu - gx.sum() - gy.sum())


def yee_block(p, u, v, cu: float, cp: float, steps: int, rows: slice, cols: slice):
    """p, u, v of the cells ``[rows, cols]`` (and their faces) after ``steps`` steps from the
    arrays given, in numpy, on that block widened by ``steps + 2`` cells where it does not
    reach the grid's edge: a step only reaches one cell farther, so the frozen faces of the
    widened block's cut edges cannot reach the cells returned."""
    nx, ny = p.shape
    m = steps + 2
    a0, a1 = max(rows.start - m, 0), min(rows.stop + m, nx)
    b0, b1 = max(cols.start - m, 0), min(cols.stop + m, ny)
    pb, ub, vb = p[a0:a1, b0:b1].copy(), u[a0:a1 + 1, b0:b1].copy(), v[a0:a1, b0:b1 + 1].copy()
    for _ in range(steps):
        yee_step(pb, ub, vb, cu, cp)
    i, j = slice(rows.start - a0, rows.stop - a0), slice(cols.start - b0, cols.stop - b0)
    fi = slice(i.start, i.stop + 1)
    fj = slice(j.start, j.stop + 1)
    return pb[i, j], ub[fi, j], vb[i, fj]


def sample(x, y, h, n_random: int = 24, n_edge: int = 12, seed: int = 0) -> np.ndarray:
    """Particle indices to check: random ones, and ones within the support of the cloud's
    edge (truncated neighbourhoods), the four corners among them."""
    rng = np.random.default_rng(seed)
    d_edge = np.minimum.reduce([x - x.min(), x.max() - x, y - y.min(), y.max() - y])
    band = np.flatnonzero(d_edge < SUPPORT * h)
    corners = [np.argmin(x + y), np.argmax(x + y), np.argmin(x - y), np.argmax(x - y)]
    pick = [rng.choice(x.size, n_random, replace=False), rng.choice(band, n_edge, replace=False),
            corners]
    return np.unique(np.concatenate(pick))

"""Numba kernels of corrective SPH [E13]-[E16] (kernel-gradient correction).

The 2x2 symmetric matrices ``L = M^{-1}`` are stored as ``L[:, 0] = L_xx, L[:, 1] = L_xy,
L[:, 2] = L_yy``. Two adjoint pairs (see :mod:`methods.sph.csph`): the corrected gradient [E14]
(:func:`acceleration_corrected`) with its adjoint divergence (:func:`continuity_adjoint`), and
the corrected divergence [E15] (:func:`continuity_rate`) with its adjoint gradient
(:func:`acceleration_adjoint`); and the consistent pair, both operators corrected
(:func:`acceleration_consistent` with :func:`continuity_rate` and its density diffusion).
The first pass of a step at new positions stores ``F_ij`` per list entry in ``fpair``; the passes
after it at the same positions read it instead of evaluating the kernel again.
"""
from __future__ import annotations

from numba import njit, prange, uint64

from .correction import _L_mul, _L_mul_add, _moment_add, _store_identity, _store_inverse, _sym_mul
from .kernels import fill_f
from .ops import momentum_sum


@njit(cache=True, parallel=True)
def correction_matrices(x, y, vol, offsets, nbrs, kid, h, min_rel_det, L, use, fpair):
    """[E13] ``M_i^{ab} = sum_j V_j d_a W_ij (x_j - x_i)^b`` and its guarded inverse; stores
    ``fpair[k] = F_ij`` for the passes after it at the same positions."""
    for i in prange(x.size):
        mxx = 0.0
        mxy = 0.0
        myy = 0.0
        xi, yi = x[i], y[i]
        fill_f(x, y, xi, yi, nbrs, uint64(offsets[i]), uint64(offsets[i + 1]), kid, h, fpair)
        for k in range(uint64(offsets[i]), uint64(offsets[i + 1])):
            j = uint64(nbrs[k])
            dx, dy, fk = xi - x[j], yi - y[j], fpair[k]
            mxx, mxy, myy = _moment_add(mxx, mxy, myy, vol[j] * fk, dx, dy)
        _store_inverse(i, mxx, mxy, myy, min_rel_det, L, use)


@njit(cache=True, parallel=True)
def acceleration_corrected(x, y, rho, pterm, vol, mass, offsets, nbrs, kid, h, pm, c2,
                           min_rel_det, cross, interior, L, use, fpair, acc):
    """[E13] and [E16] with the corrected gradient [E14] in one pass over the pairs:
    ``a_i = -(1/rho_i) L_i sum_j V_j (p'_j - p'_i) grad_i W_ij``, ``p'_i = c2 w_i rho'_i``
    (``pm[i] = (rho0_i, w_i)``, ``w_i = c0_i^2 / c2``: the particle's medium), where
    ``interior[i]``; elsewhere ``L_i = I`` and the standard symmetric [E8] (pterm = p'/rho^2).
    ``cross`` False drops the cross moment ``M_xy`` (CSPM [E28]: ``L_i = diag(1/M_xx, 1/M_yy)``).
    Stores L and ``fpair[k] = F_ij`` (used by the next continuity rate at the same positions);
    the acceleration is one (2, n) array ``acc`` (see :func:`acceleration_consistent`)."""
    for i in prange(x.size):
        mxx = 0.0
        mxy = 0.0
        myy = 0.0
        sx = 0.0
        sy = 0.0
        xi, yi = x[i], y[i]
        pi_ = c2 * (pm[i, 1] * rho[i])
        k0, k1 = uint64(offsets[i]), uint64(offsets[i + 1])
        fill_f(x, y, xi, yi, nbrs, k0, k1, kid, h, fpair)
        for k in range(k0, k1):
            j = uint64(nbrs[k])
            dx, dy, fk = xi - x[j], yi - y[j], fpair[k]
            f = vol[j] * fk
            mxx, mxy, myy = _moment_add(mxx, mxy, myy, f, dx, dy)
            c = (c2 * (pm[j, 1] * rho[j]) - pi_) * f
            sx += c * dx
            sy += c * dy
        if not interior[i]:  # a truncated edge: the standard adjoint pair [E8]/[E6]
            _store_identity(i, L, use)
            tx, ty = momentum_sum(x, y, xi, yi, pterm[i], pterm, mass, nbrs, k0, k1, fpair)
            acc[0, i] = -tx
            acc[1, i] = -ty
            continue
        if not cross:
            mxy = 0.0
        lxx, lxy, lyy = _store_inverse(i, mxx, mxy, myy, min_rel_det, L, use)
        gx, gy = _sym_mul(lxx, lxy, lyy, sx, sy)
        inv_rho = 1.0 / (pm[i, 0] + rho[i])
        acc[0, i] = -inv_rho * gx
        acc[1, i] = -inv_rho * gy


@njit(cache=True, parallel=True)
def acceleration_consistent(x, y, rho, pterm, vol, mass, offsets, nbrs, kid, h, pm, c2,
                            min_rel_det, interior, L, use, g, fpair, acc):
    """[E13], the corrected gradient [E14] of ``q = p'/c2`` and the momentum rate [E16], one
    pass (``pm[i] = (rho0_i, w_i)``, ``q_i = w_i rho'_i``, ``w_i = c0_i^2/c2``; in one medium
    ``w = 1`` and q is rho' [E52]).

    Every particle gets ``g_i = L_i sum_j V_j (q_j - q_i) grad_i W_ij`` (the plain sum
    where ``M_i`` is near-singular), which the density diffusion of :func:`continuity_rate`
    needs at neighbours too; ``g`` is one (n, 2) array and the acceleration one (2, n) array
    ``acc`` because a parallel numba function of 20 or more arguments leaks memory on every
    call (numba 0.68); ``fpair[k] = F_ij`` is stored for the continuity pass. Where
    ``interior`` (full kernel support) and ``M_i`` is invertible: ``use[i]``, ``a_i = -c2 g_i / rho_i``;
    elsewhere ``L_i = I`` and the standard symmetric [E8], which with [E6] is an adjoint pair
    at truncated edges."""
    for i in prange(x.size):
        mxx = 0.0
        mxy = 0.0
        myy = 0.0
        sx = 0.0
        sy = 0.0
        xi, yi, ri = x[i], y[i], rho[i]
        qi = pm[i, 1] * ri
        k0, k1 = uint64(offsets[i]), uint64(offsets[i + 1])
        fill_f(x, y, xi, yi, nbrs, k0, k1, kid, h, fpair)
        for k in range(k0, k1):
            j = uint64(nbrs[k])
            dx, dy, fk = xi - x[j], yi - y[j], fpair[k]
            f = vol[j] * fk
            mxx, mxy, myy = _moment_add(mxx, mxy, myy, f, dx, dy)
            c = (pm[j, 1] * rho[j] - qi) * f
            sx += c * dx
            sy += c * dy
        lxx, lxy, lyy = _store_inverse(i, mxx, mxy, myy, min_rel_det, L, use)
        g_x, g_y = _sym_mul(lxx, lxy, lyy, sx, sy)
        g[i, 0] = g_x
        g[i, 1] = g_y
        if interior[i] and use[i]:
            s = -c2 / (pm[i, 0] + ri)
            acc[0, i] = s * g_x
            acc[1, i] = s * g_y
        else:  # the standard sum only where it is used: truncated edges, singular M_i
            _store_identity(i, L, use)
            tx, ty = momentum_sum(x, y, xi, yi, pterm[i], pterm, mass, nbrs, k0, k1, fpair)
            acc[0, i] = -tx
            acc[1, i] = -ty


@njit(cache=True, parallel=True)
def acceleration_adjoint(x, y, pterm, mass, offsets, nbrs, fpair, L, active, ax, ay):
    """Momentum rate adjoint to the corrected continuity [E15]-[E16]:
    ``a_i = -sum_j m_j (p'_i/rho_i^2 L_i + p'_j/rho_j^2 L_j) grad_i W_ij`` (pterm = p'/rho^2).

    The symmetric form [E8] with corrected kernel gradients (Bonet & Lok 1999): pair forces
    stay antisymmetric, so momentum is conserved, and the pair (this, [E15]) is a discrete
    adjoint pair, so the acoustic energy is conserved. Only the particles in ``active``.
    """
    for a in prange(active.size):
        i = active[a]
        s1x = 0.0
        s1y = 0.0
        s2x = 0.0
        s2y = 0.0
        xi, yi = x[i], y[i]
        for k in range(uint64(offsets[i]), uint64(offsets[i + 1])):
            j = uint64(nbrs[k])
            dx, dy, fk = xi - x[j], yi - y[j], fpair[k]
            f = mass[j] * fk
            s1x += f * dx
            s1y += f * dy
            g = f * pterm[j]
            lx, ly = _L_mul(L, j, dx, dy)
            s2x += g * lx
            s2y += g * ly
        pi_ = pterm[i]
        lx, ly = _L_mul(L, i, s1x, s1y)
        ax[i] = -(pi_ * lx + s2x)
        ay[i] = -(pi_ * ly + s2y)


@njit(cache=True, parallel=True)
def continuity_rate(x, y, u, v, rho, vol, offsets, nbrs, fpair, pm, form_rho, L, g, nuw,
                    active, out):
    """[E16] ``d rho'_i/dt = -rho_i|rho0_i div u_i + D_i`` with the corrected divergence [E15]
    ``div u_i = tr(L_i sum_j V_j (u_j - u_i) (x) grad_i W_ij)``; with ``L_i = I`` this is the
    standard [E6]/[E7]. Only the particles in ``active``.

    ``D_i = -(2 nu_i / w_i) sum_j V_j F_ij (q_j - q_i - (g_i + g_j).(x_j - x_i)/2)`` is the
    density diffusion of delta-SPH (Antuono et al. 2010) with the gradients ``g`` (n, 2) of
    ``q = w rho'`` (``pm[i] = (rho0_i, w_i)``, ``nuw[i] = nu_i / w_i``; in one medium ``w = 1``,
    q is rho' [E52]): it vanishes for linear fields when g is exact, and for ``nu = 0`` the rate
    is bitwise the one without it."""
    for a in prange(active.size):
        i = active[a]
        bxx = 0.0
        bxy = 0.0
        byx = 0.0
        byy = 0.0
        sd = 0.0
        xi, yi, ui, vi, ri, gxi, gyi = x[i], y[i], u[i], v[i], rho[i], g[i, 0], g[i, 1]
        qi = pm[i, 1] * ri
        for k in range(uint64(offsets[i]), uint64(offsets[i + 1])):
            j = uint64(nbrs[k])
            dx, dy, fk = xi - x[j], yi - y[j], fpair[k]
            c = vol[j] * fk
            du, dv = u[j] - ui, v[j] - vi
            bxx += c * du * dx
            bxy += c * du * dy
            byx += c * dv * dx
            byy += c * dv * dy
            sd += c * (pm[j, 1] * rho[j] - qi + 0.5 * ((gxi + g[j, 0]) * dx
                                                       + (gyi + g[j, 1]) * dy))
        div = L[i, 0] * bxx + L[i, 1] * (bxy + byx) + L[i, 2] * byy
        out[i] = -((pm[i, 0] + ri) if form_rho else pm[i, 0]) * div - 2.0 * nuw[i] * sd


@njit(cache=True, parallel=True)
def continuity_adjoint(x, y, u, v, rho, vol, offsets, nbrs, fpair, pm, form_rho, L, active,
                       out):
    """Continuity rate adjoint to the corrected gradient [E14]:
    ``d rho'_i/dt = -rho_i|rho0_i sum_j V_j (L_i u_i + L_j u_j) . grad_i W_ij``
    (``pm[i, 0] = rho0_i``).

    ``<u, G p> = -<D u, p>`` in the volume-weighted inner product for this D and [E14]'s G, for
    any L, so the acoustic energy is conserved. Only the particles in ``active``."""
    for a in prange(active.size):
        i = active[a]
        s = 0.0
        xi, yi = x[i], y[i]
        wxi, wyi = _L_mul(L, i, u[i], v[i])
        for k in range(uint64(offsets[i]), uint64(offsets[i + 1])):
            j = uint64(nbrs[k])
            dx, dy, fk = xi - x[j], yi - y[j], fpair[k]
            f = vol[j] * fk
            wx, wy = _L_mul_add(wxi, wyi, L, j, u[j], v[j])
            s += f * (wx * dx + wy * dy)
        out[i] = -((pm[i, 0] + rho[i]) if form_rho else pm[i, 0]) * s

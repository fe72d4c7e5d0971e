"""Inline per-pair and per-particle algebra of corrective SPH [E13]-[E15], for :mod:`.csph_ops`.

``L = M^{-1}`` is 2x2 symmetric, stored as ``L[i, 0] = L_xx, L[i, 1] = L_xy, L[i, 2] = L_yy``.
Each helper keeps the exact floating-point evaluation order of the expression it replaced, so
the kernels' results are bitwise unchanged. Editing this module does not invalidate numba's
cache of the kernels that inline it: clear their ``__pycache__`` after a change here.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def _moment_add(mxx, mxy, myy, f, dx, dy):
    """One pair's term of [E13] ``M_i^{ab} = sum_j V_j d_a W_ij (x_j - x_i)^b`` with
    ``f = V_j F_ij`` and ``(dx, dy) = x_i - x_j``: returns ``M - f x_ij (x) x_ij``."""
    return mxx - f * dx * dx, mxy - f * dx * dy, myy - f * dy * dy


@njit(cache=True, inline="always")
def _store_identity(i, L, use):
    """``L_i = I``, ``use[i]`` False (the uncorrected operator at i)."""
    use[i] = False
    L[i, 0] = 1.0
    L[i, 1] = 0.0
    L[i, 2] = 1.0


@njit(cache=True, inline="always")
def _store_inverse(i, mxx, mxy, myy, min_rel_det, L, use):
    """``L_i = M_i^{-1}``; guard: where ``det M / (tr M / 2)^2 < min_rel_det`` (a sparse or
    degenerate neighbourhood, e.g. neighbours on one line) ``L_i = I`` and ``use[i]`` is False.
    Returns the stored (L_xx, L_xy, L_yy)."""
    det = mxx * myy - mxy * mxy
    half_tr = 0.5 * (mxx + myy)
    if half_tr > 0.0 and det > min_rel_det * half_tr * half_tr:
        lxx = myy / det
        lxy = -mxy / det
        lyy = mxx / det
        use[i] = True
        L[i, 0] = lxx
        L[i, 1] = lxy
        L[i, 2] = lyy
    else:
        lxx = 1.0
        lxy = 0.0
        lyy = 1.0
        _store_identity(i, L, use)
    return lxx, lxy, lyy


@njit(cache=True, inline="always")
def _sym_mul(lxx, lxy, lyy, sx, sy):
    """``L s`` for a local symmetric ``L = (lxx, lxy, lyy)``."""
    return lxx * sx + lxy * sy, lxy * sx + lyy * sy


@njit(cache=True, inline="always")
def _L_mul(L, i, sx, sy):
    """``L_i s`` for the stored ``L_i``."""
    return _sym_mul(L[i, 0], L[i, 1], L[i, 2], sx, sy)


@njit(cache=True, inline="always")
def _L_mul_add(wx, wy, L, i, sx, sy):
    """``w + L_i s`` for the stored ``L_i``, summed left to right (``(w + L_xx s_x) + L_xy s_y``),
    not as ``w + (L_i s)``."""
    return wx + L[i, 0] * sx + L[i, 1] * sy, wy + L[i, 1] * sx + L[i, 2] * sy

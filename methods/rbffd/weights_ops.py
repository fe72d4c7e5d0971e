"""Numba kernel of the RBF-FD weights [E69]: each stencil's scaled saddle-point system built
and solved by LU with partial pivoting, the stencils in parallel (orchestration in
:mod:`.weights`)."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

#: operator codes of :func:`solve_stencils`
OP_X, OP_Y, OP_LAP = 0, 1, 2


@njit(cache=True, inline="always")
def _odd_power(r2, m):
    """``r^m`` for odd m from r^2, by products (pow is slow)."""
    out = np.sqrt(r2)
    for _ in range(m // 2):
        out *= r2
    return out


@njit(cache=True, parallel=True)
def solve_stencils(x, y, st, dx, exps, phs, ops, k, lap_c, lap_poly, out, singular):
    """Weights ``out[o, i, :]`` of operator ``ops[o]`` (:data:`OP_X`, :data:`OP_Y`: first
    derivatives; :data:`OP_LAP`: ``Lap^k``, whose spline term is ``lap_c r^(phs - 2k)`` and
    polynomial right-hand side ``lap_poly``) at each stencil ``st[i]`` (column 0 the centre),
    in coordinates shifted to the centre and scaled by dx, times the operator's dx scaling.
    ``singular[i]`` is set to 1 (and its weights to NaN) where a pivot vanishes."""
    N, n = st.shape
    npoly = exps.shape[0]
    m = n + npoly
    nops = ops.shape[0]
    for i in prange(N):
        A = np.zeros((m, m))
        b = np.zeros((m, nops))
        X = np.empty(n)
        Y = np.empty(n)
        piv = np.empty(m)  # the pivot row apart from A, so that the update loop vectorises
        c = st[i, 0]
        for j in range(n):
            X[j] = (x[st[i, j]] - x[c]) / dx
            Y[j] = (y[st[i, j]] - y[c]) / dx
        for a in range(n):
            for j in range(a + 1, n):
                v = _odd_power((X[a] - X[j]) ** 2 + (Y[a] - Y[j]) ** 2, phs)
                A[a, j] = v
                A[j, a] = v
            for q in range(npoly):
                v = X[a] ** exps[q, 0] * Y[a] ** exps[q, 1]
                A[a, n + q] = v
                A[n + q, a] = v
            r2 = X[a] ** 2 + Y[a] ** 2
            for o in range(nops):
                if ops[o] == OP_X:
                    b[a, o] = -phs * _odd_power(r2, phs - 2) * X[a] if r2 > 0 else 0.0
                elif ops[o] == OP_Y:
                    b[a, o] = -phs * _odd_power(r2, phs - 2) * Y[a] if r2 > 0 else 0.0
                else:
                    b[a, o] = lap_c * _odd_power(r2, phs - 2 * k) if r2 > 0 else 0.0
        for o in range(nops):
            if ops[o] == OP_X:
                b[n + 1, o] = 1.0
            elif ops[o] == OP_Y:
                b[n + 2, o] = 1.0
            else:
                for q in range(npoly):
                    b[n + q, o] = lap_poly[q]
        # LU with partial pivoting, applied to b as it goes
        ok = True
        for col in range(m):
            p = col
            best = abs(A[col, col])
            for r in range(col + 1, m):
                if abs(A[r, col]) > best:
                    best = abs(A[r, col])
                    p = r
            if best < 1e-13:
                ok = False
                break
            if p != col:
                for q in range(m):
                    A[col, q], A[p, q] = A[p, q], A[col, q]
                for o in range(nops):
                    b[col, o], b[p, o] = b[p, o], b[col, o]
            inv = 1.0 / A[col, col]
            for q in range(col + 1, m):
                piv[q] = A[col, q]
            for r in range(col + 1, m):
                f = A[r, col] * inv
                if f != 0.0:
                    row = A[r]
                    for q in range(col + 1, m):
                        row[q] -= f * piv[q]
                    for o in range(nops):
                        b[r, o] -= f * b[col, o]
        if not ok:
            singular[i] = 1
            for o in range(nops):
                for j in range(n):
                    out[o, i, j] = np.nan
            continue
        for o in range(nops):
            for r in range(m - 1, -1, -1):
                s = b[r, o]
                for q in range(r + 1, m):
                    s -= A[r, q] * b[q, o]
                b[r, o] = s / A[r, r]
            scale = dx ** (-2 * k) if ops[o] == OP_LAP else 1.0 / dx
            for j in range(n):
                out[o, i, j] = b[j, o] * scale

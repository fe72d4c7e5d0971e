"""Numba kernel of the RBF-FD weights [E69]: each stencil's scaled saddle-point system built
and solved by LAPACK's LU with partial pivoting (dgesv, through numba's own binding, the one
``np.linalg.solve`` uses, which unlike it leaves a singular system to the caller), the
stencils in parallel (orchestration in :mod:`.weights`)."""
from __future__ import annotations

import numpy as np
from numba import njit, prange, types
from numba.np.linalg import _LAPACK, F_INT_nptype, ensure_lapack

ensure_lapack()
#: LAPACK's dgesv(kind, n, nrhs, a, lda, ipiv, b, ldb) -> info, resolved by name (cacheable);
#: 2.4x faster than an LU written in the kernel at the 52- and 65-row systems
_xgesv = _LAPACK().numba_xgesv(types.float64)
_KIND = ord("d")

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
        A = np.zeros((m, m))  # symmetric: its C order is LAPACK's column order
        b = np.zeros((nops, m))  # column o the right-hand side of ops[o], in LAPACK's order
        X = np.empty(n)
        Y = np.empty(n)
        ipiv = np.empty(m, F_INT_nptype)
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
                    b[o, a] = -phs * _odd_power(r2, phs - 2) * X[a] if r2 > 0 else 0.0
                elif ops[o] == OP_Y:
                    b[o, a] = -phs * _odd_power(r2, phs - 2) * Y[a] if r2 > 0 else 0.0
                else:
                    b[o, a] = lap_c * _odd_power(r2, phs - 2 * k) if r2 > 0 else 0.0
        for o in range(nops):
            if ops[o] == OP_X:
                b[o, n + 1] = 1.0
            elif ops[o] == OP_Y:
                b[o, n + 2] = 1.0
            else:
                for q in range(npoly):
                    b[o, n + q] = lap_poly[q]
        info = _xgesv(_KIND, m, nops, A.ctypes, m, ipiv.ctypes, b.ctypes, m)
        # a vanishing pivot (the U factor's diagonal, the largest entry left in its column):
        # the nodes do not determine the polynomials; info > 0 is the exactly singular case
        ok = info == 0 and ipiv[0] > 0  # (reading ipiv keeps it alive through the call)
        for r in range(m):
            if not abs(A[r, r]) >= 1e-13:
                ok = False
        if not ok:
            singular[i] = 1
            for o in range(nops):
                for j in range(n):
                    out[o, i, j] = np.nan
            continue
        for o in range(nops):
            scale = dx ** (-2 * k) if ops[o] == OP_LAP else 1.0 / dx
            for j in range(n):
                out[o, i, j] = b[o, j] * scale

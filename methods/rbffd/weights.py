"""RBF-FD weights: polyharmonic splines plus polynomials on scattered nodes [E69].

For a centre node c and its stencil of n nodes x_j, the weights w of a linear operator L
solve the local saddle-point system

    [ Phi  P ] [w]   [L phi(|x - x_j|) at x_c]
    [ P^T  0 ] [l] = [L p_a(x) at x_c        ]

with ``Phi_ij = |x_i - x_j|^m`` (odd m) and ``P`` the monomials of total degree <= d. The
polynomial block makes the weights exact for every polynomial of degree d; the spline part
fills the rest of the stencil (Flyer, Fornberg, Bayona & Barnett, JCP 321:21, 2016). Each
system is written in coordinates shifted to the centre and scaled by dx, so that its entries
are O(1) whatever the spacing, and solved by LU in a numba kernel (:mod:`.weights_ops`).
"""
from __future__ import annotations

import math

import numpy as np

from .weights_ops import OP_LAP, OP_X, OP_Y, solve_stencils

#: operators this module builds: first derivatives and the k-th power of the Laplacian
OPERATORS = ("x", "y", "lap")


def monomial_exponents(degree: int) -> np.ndarray:
    """(a, b) of the monomials x^a y^b with a + b <= degree, by total degree."""
    return np.array([(t - b, b) for t in range(degree + 1) for b in range(t + 1)], dtype=int)


def n_monomials(degree: int) -> int:
    return (degree + 1) * (degree + 2) // 2


def _lap_k_phs(r: np.ndarray, m: int, k: int) -> np.ndarray:
    """``Lap^k r^m`` in 2D: ``prod_{i<k} (m - 2i)^2 r^(m - 2k)`` (``Lap r^m = m^2 r^(m-2)``)."""
    c = math.prod((m - 2 * i) ** 2 for i in range(k))
    return c * r ** (m - 2 * k)


def _lap_k_monomials(exps: np.ndarray, k: int) -> np.ndarray:
    """``Lap^k`` of each monomial x^a y^b at the origin: nonzero only for a + b = 2k, where it
    is the sum over i of C(k, i) a! b! [a = 2i, b = 2(k - i)]."""
    out = np.zeros(len(exps))
    for row, (a, b) in enumerate(exps):
        if a + b == 2 * k and a % 2 == 0:
            out[row] = math.comb(k, a // 2) * math.factorial(a) * math.factorial(b)
    return out


def _systems(x, y, st, dx, exps, phs):
    """The scaled saddle-point matrices (b, n + npoly, n + npoly) of the stencils ``st``, and
    the stencil nodes' scaled offsets from their centres."""
    n, npoly = st.shape[1], len(exps)
    X = (x[st] - x[st[:, :1]]) / dx  # shifted to the centre and scaled
    Y = (y[st] - y[st[:, :1]]) / dx
    A = np.zeros((st.shape[0], n + npoly, n + npoly))
    # r^m by products (an odd m: r (r^2)^((m-1)/2)), not by pow, which is slow
    R2 = (X[:, :, None] - X[:, None, :]) ** 2 + (Y[:, :, None] - Y[:, None, :]) ** 2
    Phi = np.sqrt(R2)
    for _ in range(phs // 2):
        Phi *= R2
    A[:, :n, :n] = Phi
    d = int(exps.sum(axis=1).max())
    Xp, Yp = [np.ones_like(X)], [np.ones_like(Y)]
    for _ in range(d):
        Xp.append(Xp[-1] * X)
        Yp.append(Yp[-1] * Y)
    for c, (ea, eb) in enumerate(exps):
        A[:, :n, n + c] = A[:, n + c, :n] = Xp[ea] * Yp[eb]
    return A, X, Y


def condition_numbers(x: np.ndarray, y: np.ndarray, stencils: np.ndarray, dx: float,
                      degree: int, phs: int) -> np.ndarray:
    """2-norm condition number of each stencil's scaled local system."""
    A, _, _ = _systems(x, y, stencils, dx, monomial_exponents(degree), phs)
    return np.linalg.cond(A)


def stencil_weights(x: np.ndarray, y: np.ndarray, stencils: np.ndarray, dx: float,
                    degree: int, phs: int, ops: tuple[str, ...], k: int = 1,
                    singular: str = "raise") -> list[np.ndarray]:
    """Weights (N, n) of each operator in ``ops`` at every node, from the stencils (N, n)
    whose column 0 is the centre node: ``"x"``, ``"y"`` (first derivatives) or ``"lap"``
    (``Lap^k``). One LU per stencil serves every operator. A stencil whose nodes do not
    determine the polynomials of ``degree`` (all on ``degree`` lines, say) has a singular
    system: ``singular="raise"`` refuses it naming the node, ``"nan"`` gives it NaN weights
    (for a caller that retries those at a lower degree)."""
    for op in ops:
        if op not in OPERATORS:
            raise ValueError(f"unknown operator {op!r}; valid: {', '.join(OPERATORS)}")
    if phs % 2 == 0 or phs < 1:
        raise ValueError(f"the polyharmonic spline power must be odd and positive, got {phs}")
    if "lap" in ops and phs <= 2 * k:
        raise ValueError(f"Lap^{k} of r^{phs} is singular at the centre: the power must be "
                         f"above {2 * k}")
    exps = monomial_exponents(degree)
    npoly = len(exps)
    N, n = stencils.shape
    if n < npoly:
        raise ValueError(f"a stencil of {n} nodes cannot carry degree {degree}: it needs at "
                         f"least {npoly} (the monomials of degree <= {degree})")
    codes = np.array([{"x": OP_X, "y": OP_Y, "lap": OP_LAP}[op] for op in ops], np.int64)
    out = np.empty((len(ops), N, n))
    bad = np.zeros(N, np.int8)
    lap_c = float(math.prod((phs - 2 * i) ** 2 for i in range(k)))
    solve_stencils(np.ascontiguousarray(x, float), np.ascontiguousarray(y, float),
                   np.ascontiguousarray(stencils, np.int64), float(dx), exps.astype(np.int64),
                   int(phs), codes, int(k), lap_c, _lap_k_monomials(exps, k), out, bad)
    if singular == "raise" and bad.any():
        raise ValueError(f"the stencil of node {int(np.argmax(bad))} cannot carry degree "
                         f"{degree}: its local system is singular (nodes on too few lines)")
    return list(out)


def interpolation_weights(x: np.ndarray, y: np.ndarray, stencils: np.ndarray, px: np.ndarray,
                          py: np.ndarray, dx: float, degree: int, phs: int) -> np.ndarray:
    """Weights (P, n) that interpolate a field from the nodes ``stencils`` (P, n) to the
    points (px, py): the same saddle-point systems with the point, not a node, as centre
    (a handful of points: numpy, not the kernel)."""
    exps = monomial_exponents(degree)
    n, npoly = stencils.shape[1], len(exps)
    out = np.empty(stencils.shape)
    for i, st in enumerate(stencils):
        X, Y = (x[st] - px[i]) / dx, (y[st] - py[i]) / dx
        A = np.zeros((n + npoly, n + npoly))
        A[:n, :n] = np.hypot(X[:, None] - X[None, :], Y[:, None] - Y[None, :]) ** phs
        P = np.column_stack([X**a * Y**b for a, b in exps])
        A[:n, n:], A[n:, :n] = P, P.T
        rhs = np.concatenate([np.hypot(X, Y) ** phs, (exps.sum(axis=1) == 0) * 1.0])
        out[i] = np.linalg.solve(A, rhs)[:n]
    return out

"""SPH smoothing kernels in 2D: value, radial derivative, support [E5].

Each kernel is a small unit (as PySPH's ``kernels.py``): a normalisation, a shape in
``q = r/h`` and its derivative. The numba functions dispatch on an integer id so that the
solver kernels can be compiled once and cached; the Python registry maps names to ids.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange, uint64

CUBIC, WENDLAND_C2 = 0, 1


@dataclass(frozen=True)
class Kernel:
    """A registered kernel: numba id and support radius in units of h."""

    name: str
    kid: int
    support: float
    description: str

    def w(self, r: np.ndarray, h: float) -> np.ndarray:
        """W(r, h), vectorised (tests and analysis; the solvers use the numba functions)."""
        return _vec_w(self.kid, np.asarray(r, float), h)

    def dwdr(self, r: np.ndarray, h: float) -> np.ndarray:
        """dW/dr (r, h), vectorised."""
        return _vec_dwdr(self.kid, np.asarray(r, float), h)


KERNELS: dict[str, Kernel] = {k.name: k for k in (
    Kernel("cubic", CUBIC, 2.0, "cubic spline, Monaghan & Lattanzio 1985 [E5]"),
    Kernel("wendland", WENDLAND_C2, 2.0, "Wendland C2 (Wendland 1995), support 2h"),
)}


def get_kernel(name: str) -> Kernel:
    try:
        return KERNELS[name]
    except KeyError:
        raise ValueError(f"unknown kernel {name!r}; valid choices: {', '.join(KERNELS)}") from None


@njit(cache=True, inline="always")
def kernel_w(kid: int, r: float, h: float) -> float:
    """W(r, h) of kernel ``kid``."""
    q = r / h
    if kid == CUBIC:
        a = 10.0 / (7.0 * math.pi * h * h)
        if q < 1.0:
            return a * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        if q < 2.0:
            t = 2.0 - q
            return 0.25 * a * t * t * t
        return 0.0
    # Wendland C2: 7/(4 pi h^2) (1 - q/2)^4 (1 + 2q)
    if q < 2.0:
        t = 1.0 - 0.5 * q
        return 7.0 / (4.0 * math.pi * h * h) * t * t * t * t * (1.0 + 2.0 * q)
    return 0.0


@njit(cache=True, inline="always")
def kernel_f(kid: int, r: float, h: float) -> float:
    """``F = (dW/dr) / r``, so that ``grad_i W_ij = F x_ij``; finite at r = 0 for both kernels.

    Branch-free: both pieces are evaluated and blended by 0/1 weights, which gives bitwise the
    piecewise values (``1 * a + 0 * b == a`` for finite b; the outer piece divides by
    ``max(q, 1)`` so that it stays finite where it is not used). On perturbed layouts the
    piece a pair falls in is random, and a branch would be mispredicted about one pair in
    three."""
    q = r / h
    inner = 1.0 if q < 1.0 else 0.0
    within = 1.0 if q < 2.0 else 0.0
    if kid == CUBIC:
        a = 10.0 / (7.0 * math.pi * h * h * h * h)
        t = 2.0 - q
        return within * (inner * (a * (-3.0 + 2.25 * q))
                         + (1.0 - inner) * (-0.75 * a * t * t / max(q, 1.0)))
    t = 1.0 - 0.5 * q
    return within * (-5.0 * 7.0 / (4.0 * math.pi * h * h * h * h) * t * t * t)


@njit(cache=True, inline="always")
def fill_f(x, y, xi, yi, nbrs, k0, k1, kid, h, f):
    """``f[k] = F(|x_i - x_j|)`` for one particle's neighbour entries ``k0 <= k < k1``.

    Two loops: the gathers first (squared distances into ``f``), then the square root and the
    kernel on contiguous data, which the compiler vectorises (the divider, not memory, bounds
    the fused loop). The values are bitwise those of :func:`kernel_f` on each pair."""
    for k in range(k0, k1):
        j = uint64(nbrs[k])
        dx, dy = xi - x[j], yi - y[j]
        f[k] = dx * dx + dy * dy
    for k in range(k0, k1):
        f[k] = kernel_f(kid, math.sqrt(f[k]), h)


@njit(cache=True, parallel=True)
def pair_kernels(x, y, offsets, nbrs, kid, h, f):
    """``f[k] = F_ij`` for every entry of a CSR list (what the momentum passes store)."""
    for i in prange(x.size):
        fill_f(x, y, x[i], y[i], nbrs, uint64(offsets[i]), uint64(offsets[i + 1]), kid, h, f)


@njit(cache=True)
def _vec_w(kid, r, h):
    out = np.empty(r.shape)
    for i in range(r.size):
        out.flat[i] = kernel_w(kid, r.flat[i], h)
    return out


@njit(cache=True)
def _vec_dwdr(kid, r, h):
    out = np.empty(r.shape)
    for i in range(r.size):
        out.flat[i] = kernel_f(kid, r.flat[i], h) * r.flat[i]
    return out

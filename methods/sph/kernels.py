"""SPH smoothing kernels in 2D: value, radial derivative, support [S5].

Each kernel is a small unit (as PySPH's ``kernels.py``): a normalisation, a shape in
``q = r/h`` and its derivative. The numba functions dispatch on an integer id so that the
solver kernels can be compiled once and cached; the Python registry maps names to ids.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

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
    Kernel("cubic", CUBIC, 2.0, "cubic spline, Monaghan & Lattanzio 1985 [S5]"),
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
    """``F = (dW/dr) / r``, so that ``grad_i W_ij = F x_ij``; finite at r = 0 for both kernels."""
    q = r / h
    if kid == CUBIC:
        a = 10.0 / (7.0 * math.pi * h * h * h * h)
        if q < 1.0:
            return a * (-3.0 + 2.25 * q)
        if q < 2.0:
            t = 2.0 - q
            return -0.75 * a * t * t / q
        return 0.0
    if q < 2.0:
        t = 1.0 - 0.5 * q
        return -5.0 * 7.0 / (4.0 * math.pi * h * h * h * h) * t * t * t
    return 0.0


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

"""Numba kernels used only to measure the machine (``harness bench``)."""
from __future__ import annotations

from numba import njit, prange


@njit(cache=True, parallel=True)
def stream_copy(a, b):
    """STREAM copy ``b = a``: 16 bytes moved per float64 element (one read, one write)."""
    for i in prange(a.size):
        b[i] = a[i]

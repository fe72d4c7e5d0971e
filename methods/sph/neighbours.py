"""O(N) neighbour search: cell-linked list -> CSR (Verlet) list with a skin [E11].

The list holds, for every particle, all others within ``radius = support*h + skin`` at build
time. It stays valid while no particle has moved more than ``skin/2`` since (two particles then
approach by at most ``skin``); acoustic displacements are ~u/omega, sub-millimetre, so a list is
typically built once per run.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def _bin(x, y, cell, xmin, ymin, ncx, ncy):
    n = x.size
    cid = np.empty(n, np.int64)
    for i in range(n):
        cx = min(max(int((x[i] - xmin) / cell), 0), ncx - 1)
        cy = min(max(int((y[i] - ymin) / cell), 0), ncy - 1)
        cid[i] = cx * ncy + cy
    count = np.zeros(ncx * ncy + 1, np.int64)
    for i in range(n):
        count[cid[i] + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    members = np.empty(n, np.int64)
    for i in range(n):
        members[fill[cid[i]]] = i
        fill[cid[i]] += 1
    return cid, start, members


@njit(cache=True, parallel=True)
def _scan(x, y, radius, cid, start, members, ncy, ncx, offsets, nbrs, fill):
    """Count (fill=False) or write (fill=True) the neighbours of each particle."""
    r2 = radius * radius
    n = x.size
    for i in prange(n):
        cx, cy = cid[i] // ncy, cid[i] % ncy
        k = offsets[i] if fill else 0
        for ax in range(max(cx - 1, 0), min(cx + 2, ncx)):
            for ay in range(max(cy - 1, 0), min(cy + 2, ncy)):
                c = ax * ncy + ay
                for s in range(start[c], start[c + 1]):
                    j = members[s]
                    if j != i:
                        dx, dy = x[i] - x[j], y[i] - y[j]
                        if dx * dx + dy * dy < r2:
                            if fill:
                                nbrs[k] = j
                            k += 1
        if not fill:
            offsets[i + 1] = k


def cell_order(x: np.ndarray, y: np.ndarray, cell: float) -> np.ndarray:
    """Permutation sorting particles into cell order (row-major cells) for memory locality."""
    ncx, ncy, xmin, ymin, cell = _grid(x, y, cell)
    return _bin(x, y, cell, xmin, ymin, ncx, ncy)[2]


def _grid(x, y, cell):
    """Cells of side >= ``cell`` covering the particles, at most ~4 per particle (a scattered
    cloud, e.g. a run blowing up, must not allocate a huge empty grid)."""
    xmin, ymin = float(x.min()), float(y.min())
    wx, wy = float(x.max()) - xmin, float(y.max()) - ymin
    cell = max(cell, np.sqrt(wx * wy / (4.0 * x.size + 1024.0)))
    ncx = max(int(wx / cell) + 1, 1)
    ncy = max(int(wy / cell) + 1, 1)
    return ncx, ncy, xmin, ymin, cell


def build_csr(x: np.ndarray, y: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """CSR neighbour list: neighbours of i are ``nbrs[offsets[i]:offsets[i+1]]`` (self excluded),
    every j with ``|x_i - x_j| < radius``. Cells of side ``radius`` make it O(N)."""
    ncx, ncy, xmin, ymin, cell = _grid(x, y, radius)
    cid, start, members = _bin(x, y, cell, xmin, ymin, ncx, ncy)
    offsets = np.zeros(x.size + 1, np.int64)
    empty = np.zeros(0, np.int32)
    _scan(x, y, radius, cid, start, members, ncy, ncx, offsets, empty, False)
    offsets = np.cumsum(offsets)
    nbrs = np.empty(offsets[-1], np.int32)  # half the index traffic of int64
    _scan(x, y, radius, cid, start, members, ncy, ncx, offsets, nbrs, True)
    return offsets, nbrs


@njit(cache=True, parallel=True)
def max_displacement(x, y, x0, y0) -> float:
    """Largest |x - x0| over the particles (the list-validity test of [E11])."""
    best = 0.0
    for i in prange(x.size):
        best = max(best, (x[i] - x0[i]) ** 2 + (y[i] - y0[i]) ** 2)
    return np.sqrt(best)


class NeighbourList:
    """A CSR list with skin, rebuilt only when the largest displacement exceeds skin/2."""

    def __init__(self, x: np.ndarray, y: np.ndarray, cutoff: float, skin: float):
        self.cutoff, self.skin = cutoff, skin
        self.builds = 0
        self.build(x, y)

    def build(self, x: np.ndarray, y: np.ndarray) -> None:
        self.offsets, self.nbrs = build_csr(x, y, self.cutoff + self.skin)
        self.x0, self.y0 = x.copy(), y.copy()
        self.builds += 1

    def stale(self, x: np.ndarray, y: np.ndarray) -> bool:
        """True when some particle moved more than skin/2 since the last build."""
        return max_displacement(x, y, self.x0, self.y0) > 0.5 * self.skin

    def update(self, x: np.ndarray, y: np.ndarray) -> bool:
        """Rebuild if needed; True when it did."""
        if self.stale(x, y):
            self.build(x, y)
            return True
        return False

    @property
    def mean_neighbours(self) -> float:
        n = self.offsets.size - 1
        return float(self.offsets[-1]) / n if n else 0.0

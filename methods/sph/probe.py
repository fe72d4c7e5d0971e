"""Values of a particle field at fixed points by a first-order corrected kernel interpolation
[E42] (the probes of problems with pressure histories)."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .kernels import Kernel


class KernelProbe:
    """``f(x_p) ~ sum_j V_j W_j (a + b.(x_j - x_p)) f_j`` over the particles near each probe
    point, with ``a``, ``b`` chosen per point and call so that constants and linear fields
    are reproduced exactly (a moving-least-squares fit of order 1 with kernel weights [E42]).

    The particles within ``support*h + margin`` of each point are found once; the weights
    use their current positions, so particles may move by up to ``margin``.
    """

    def __init__(self, kernel: Kernel, h: float, x: np.ndarray, y: np.ndarray,
                 xp: np.ndarray, yp: np.ndarray, margin: float):
        self.kernel, self.h = kernel, h
        self.xp, self.yp = np.asarray(xp, float).copy(), np.asarray(yp, float).copy()
        tree = cKDTree(np.column_stack([x, y]))
        self.near = [np.asarray(tree.query_ball_point((px, py), r=kernel.support * h + margin),
                                dtype=np.int64)
                     for px, py in zip(self.xp, self.yp)]
        for k, idx in enumerate(self.near):
            if idx.size < 3:
                raise ValueError(f"probe point ({self.xp[k]:g}, {self.yp[k]:g}) has {idx.size} "
                                 "particles within the kernel support; it needs at least 3 "
                                 "(is it outside the fluid?)")

    def matches(self, xp: np.ndarray, yp: np.ndarray) -> bool:
        return (np.shape(xp) == self.xp.shape and np.array_equal(xp, self.xp)
                and np.array_equal(yp, self.yp))

    def __call__(self, x: np.ndarray, y: np.ndarray, mass: np.ndarray, rho: np.ndarray,
                 rho0, scale=1.0) -> np.ndarray:
        """The interpolated ``scale * rho'`` (p' for ``scale = c0^2``) at the probe points;
        volumes ``m_j/(rho0 + rho'_j)``; ``rho0`` and ``scale`` numbers or per-particle arrays
        (indexed at the nearby particles only)."""
        out = np.empty(self.xp.size)
        for k, idx in enumerate(self.near):
            dx, dy = x[idx] - self.xp[k], y[idx] - self.yp[k]
            r0 = rho0[idx] if np.ndim(rho0) else rho0
            w = mass[idx] / (r0 + rho[idx]) * self.kernel.w(np.hypot(dx, dy), self.h)
            P = np.stack([np.ones_like(dx), dx / self.h, dy / self.h])  # scaled: M is O(1)
            M = (P * w) @ P.T
            c = np.linalg.solve(M, np.array([1.0, 0.0, 0.0]))
            if np.ndim(scale):
                out[k] = np.sum(w * (c @ P) * scale[idx] * rho[idx])
            else:
                out[k] = scale * np.sum(w * (c @ P) * rho[idx])
        return out

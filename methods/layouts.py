"""Particle layouts [E23]: the regular lattice of a problem and its seeded perturbation."""
from __future__ import annotations

import numpy as np

from problems.base import Domain


def regular_lattice(domain: Domain, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Square lattice ``(i dx, j dx)`` filling the domain, flattened x-major."""
    xs, ys = domain.lattice(dx)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return X.ravel(), Y.ravel()


def perturb(x: np.ndarray, y: np.ndarray, movable: np.ndarray, delta: float, dx: float,
            seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Move each movable point by independent uniform offsets in ``[-delta dx, delta dx]``.

    Offsets are drawn for every lattice point in lattice order from
    ``numpy.random.default_rng(seed)``, so the layout depends only on the lattice and the seed.
    """
    rng = np.random.default_rng(seed)
    off = rng.uniform(-delta * dx, delta * dx, size=(2, x.size))
    return np.where(movable, x + off[0], x), np.where(movable, y + off[1], y)

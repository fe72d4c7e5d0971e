"""Per-cell media of the Yee grid for material regions [E50] (Moczo et al. 2002).

Set-up only. The density lives where the velocity is updated (faces), the bulk modulus
``K = rho0 c0^2`` where the pressure is (cell centres); where an interface cuts the square of
side dx around such a point, the density is the arithmetic and the modulus the harmonic
average over the square, weighted by each medium's area fraction there (the fractions of
:func:`.cutcell.square_fractions`: exact for a straight interface).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from problems.geometry import Geometry
from problems.medium import Medium

from .cutcell import square_fractions


@dataclass(frozen=True)
class CellMedia:
    """``rho_u`` (nx+1, ny) and ``rho_v`` (nx, ny+1): density at the x- and y-faces; ``K``
    (nx, ny): bulk modulus at the cell centres; ``c2`` (nx, ny): c0^2 of the medium at each
    centre (rho' = p'/c0^2 there); ``c_max``: the largest sound speed."""

    rho_u: np.ndarray
    rho_v: np.ndarray
    K: np.ndarray
    c2: np.ndarray
    c_max: float


def _shares(geometry: Geometry, X: np.ndarray, Y: np.ndarray, dx: float) -> list[np.ndarray]:
    """Area fraction of each region in the squares of side dx centred at (X, Y)."""
    out = [1.0 - square_fractions(r.shape.signed_distance, X, Y, dx) for r in geometry.regions]
    if out and np.any(np.sum(out, axis=0) > 1.0 + 1e-9):
        raise ValueError("fdtd: material regions overlap; their per-cell averages need "
                         "disjoint regions")
    return out


def square_averages(geometry: Geometry, background: Medium, X: np.ndarray, Y: np.ndarray,
                    dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Arithmetic density and harmonic bulk modulus over the squares centred at (X, Y)."""
    shares = _shares(geometry, X, Y, dx)
    rest = 1.0 - sum(shares) if shares else np.ones(X.shape)
    rho = rest * background.rho0
    inv_k = rest / (background.rho0 * background.c0**2)
    for share, r in zip(shares, geometry.regions):
        rho = rho + share * r.medium.rho0
        inv_k = inv_k + share / (r.medium.rho0 * r.medium.c0**2)
    return rho, 1.0 / inv_k


def cell_media(geometry: Geometry, background: Medium, xc: np.ndarray, yc: np.ndarray,
               dx: float) -> CellMedia:
    """[E50] on the grid with cell centres ``xc`` x ``yc``."""
    h = 0.5 * dx
    xf = np.concatenate([xc - h, [xc[-1] + h]])
    yf = np.concatenate([yc - h, [yc[-1] + h]])
    rho_u, _ = square_averages(geometry, background, *np.meshgrid(xf, yc, indexing="ij"), dx)
    rho_v, _ = square_averages(geometry, background, *np.meshgrid(xc, yf, indexing="ij"), dx)
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    _, K = square_averages(geometry, background, X, Y, dx)
    _, c0 = geometry.medium_at(X, Y, background)
    c_max = max([background.c0] + [r.medium.c0 for r in geometry.regions])
    return CellMedia(rho_u=rho_u, rho_v=rho_v, K=K, c2=c0**2, c_max=float(c_max))

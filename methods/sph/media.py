"""A medium per particle for problems with material regions, and the momentum-continuity
pairs that see it [E51] (docs/media.md).

Each particle keeps the medium (rho0_i, c0_i) of the point it started from (acoustic
displacements are tiny: no particle changes side); its mass is ``rho0_i V_i``. Two pairs:

- ``standard``: the symmetric momentum [E8] ``a_i = -sum_j m_j (p'_i/rho_i^2 + p'_j/rho_j^2)
  grad_i W_ij`` with the continuity [E6]/[E7], each with the particles' own rho0 and c0.
  Across a density jump its weights ``m_j/rho_j^2`` differ on the two sides, so a uniform
  pressure exerts a net force on the particles near the interface;
- ``number-density`` (Hu & Adams 2006): ``a_i = -(1/m_i) sum_j (V_i^2 p'_i + V_j^2 p'_j)
  grad_i W_ij`` with ``d rho'_i/dt = rho_i V_i sum_j u_ij . grad_i W_ij`` (or ``rho0_i V_i``):
  the weights are the volumes, equal on both sides of an interface on one lattice, so a
  uniform pressure exerts none; the pair is the discrete adjoint that conserves
  ``sum V (p'^2/(2 rho0 c0^2) + rho0 |u|^2/2)`` in the linear limit.

Both run on the standard kernels (:mod:`.ops`) with per-particle factor arrays.
"""
from __future__ import annotations

import numpy as np

from problems.geometry import Geometry
from problems.medium import Medium

from . import ops

FORMS = ("standard", "number-density")


class ParticleMedia:
    """rho0, c0^2 per particle and the buffers of the per-step factors."""

    def __init__(self, rho0: np.ndarray, c0: np.ndarray, form: str, continuity_rho: bool):
        self.rho0 = np.ascontiguousarray(rho0, dtype=float)
        self.c0 = np.ascontiguousarray(c0, dtype=float)
        self.c2 = self.c0**2
        self.number_density = form == "number-density"
        self.form_rho = continuity_rho
        n = self.rho0.size
        self.dens = np.zeros(n)
        self.ones = np.ones(n)

    @staticmethod
    def classify(geometry: Geometry, background: Medium, x: np.ndarray,
                 y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(rho0, c0) at the points (the problem's regions over its background medium)."""
        return geometry.medium_at(x, y, background)

    @staticmethod
    def keep_sides(geometry: Geometry, background: Medium, x0: np.ndarray, y0: np.ndarray,
                   x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Perturbed positions (x, y) of the lattice points (x0, y0), each put back on its
        lattice point where the perturbation carried it into another medium."""
        r0, c0 = geometry.medium_at(x0, y0, background)
        r1, c1 = geometry.medium_at(x, y, background)
        crossed = (r0 != r1) | (c0 != c1)
        return np.where(crossed, x0, x), np.where(crossed, y0, y)

    def terms(self, rho: np.ndarray, mass: np.ndarray, vol: np.ndarray,
              pterm: np.ndarray) -> None:
        ops.particle_terms_media(rho, mass, self.rho0, self.c2, self.number_density,
                                 self.form_rho, vol, pterm, self.dens)

    def momentum_mass(self, mass: np.ndarray) -> np.ndarray:
        """The per-neighbour weight of the momentum sum: m_j, or 1 (number-density form)."""
        return self.ones if self.number_density else mass

    def continuity_volume(self, vol: np.ndarray) -> np.ndarray:
        """The per-neighbour weight of the continuity sum: V_j, or 1 (number-density form)."""
        return self.ones if self.number_density else vol

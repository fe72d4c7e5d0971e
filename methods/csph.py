"""Corrective SPH [S13]-[S16]: the kernel-gradient correction on top of :class:`SPH`.

Everything but the two rates is inherited: kernels, neighbour list, layouts, boundaries and
the leap-frog [S10]. ``L_i = M_i^{-1}`` [S13] is recomputed from the current positions before
every momentum evaluation, and the next step's continuity rate uses it at those same positions.

Stability by construction. The corrected gradient [S14] and the corrected divergence [S15] are
each exact for linear fields on any layout, but together they are not a discrete adjoint pair,
so no energy is conserved. Measured here: applied everywhere, the pair grows by ~9 %/step at
free-edge particles; applied only to particles with full kernel support (standard operators
near the edges), it is stable on the regular lattice but not on perturbed ones, where
``L_i`` varies from particle to particle: on the Gaussian pulse at dx 0.06, 10 %, the energy
doubled by 0.03 s and grew 1700-fold by 0.045 s. So each form below keeps one corrected
operator exactly and takes the other as its negative adjoint in the volume-weighted inner
product. The semi-discrete system is then skew-adjoint: the acoustic energy
``E = sum V_i (p_i^2/(2 rho0 c0^2) + rho0 |u_i|^2/2)`` is conserved for any layout and any run
length (the leap-frog adds only its bounded O(dt^2) oscillation), and the scheme is stable
below a Courant limit.

``gradient`` (default): momentum with the corrected gradient [S14],
    ``a_i = -(1/rho_i) L_i sum_j V_j (p'_j - p'_i) grad_i W_ij``; continuity its adjoint,
    ``d rho'_i/dt = -rho_i sum_j V_j (L_i u_i + L_j u_j) . grad_i W_ij`` (exact for linear
    fields where ``sum_j V_j grad_i W_ij = 0`` and L is uniform: the regular interior). At a
    truncated edge its sum form sees no velocity outside, so the edge acts as a rigid wall
    (the pressure gradient there is exact); momentum is not conserved (reported).
``divergence``: continuity with the corrected divergence [S15] (exact for linear fields
    everywhere); momentum its adjoint, the symmetric form with corrected kernel gradients,
    ``a_i = -sum_j m_j (p_i/rho_i^2 L_i + p_j/rho_j^2 L_j) grad_i W_ij`` (Bonet & Lok 1999):
    momentum is conserved, truncated edges stay free surfaces as in standard SPH, but the
    gradient keeps standard SPH's zeroth-order error on perturbed layouts.

Particles whose ``M_i`` is near-singular fall back to ``L_i = I`` (counted in the record).
"""
from __future__ import annotations

import numpy as np

from problems import Problem

from . import csph_ops, sph_ops
from .base import Discretisation
from .sph import SPH

CORRECTIONS = ("gradient", "divergence")


class CSPH(SPH):
    """Corrective SPH: one corrected operator [S14] or [S15] and its adjoint (stable)."""

    name = "csph"
    #: relative determinant ``det M / (tr M / 2)^2`` below which M_i counts as singular
    min_rel_det = 1e-3

    @classmethod
    def check(cls, problem: Problem, disc: Discretisation) -> None:
        super().check(problem, disc)
        if disc.correction not in CORRECTIONS:
            raise ValueError(f"unknown csph correction {disc.correction!r}; valid choices: "
                             f"{', '.join(CORRECTIONS)}")

    @classmethod
    def symbol(cls, kx, ky, disc: Discretisation) -> np.ndarray:
        """On the regular lattice ``L = M^{-1} = I/(1+e)`` everywhere, so both forms are the
        standard symbol divided by ``1+e = M_xx`` (``K -> k`` as ``k -> 0``)."""
        small = 1e-6 / disc.dx
        m_xx = cls.lattice_gradient_symbol(np.array(small), np.array(0.0), disc)[0] / small
        return cls.lattice_gradient_symbol(kx, ky, disc) / m_xx

    def _on_rebuild(self) -> None:
        if not hasattr(self, "L"):
            self.L = np.zeros((self.x.size, 3))
            self.use = np.zeros(self.x.size, bool)

    def _acceleration(self) -> None:
        d, med = self.disc, self.problem.medium
        kid, nl, c2 = self.kernel.kid, self.nl, med.c0**2
        sph_ops.particle_terms(self.rho, self.mass, med.rho0, c2, self.vol, self.pterm)
        if d.correction == "gradient":  # L_i only: matrices in the same pass
            csph_ops.acceleration_corrected(self.x, self.y, self.rho, self.vol, nl.offsets,
                                            nl.nbrs, kid, d.h, med.rho0, c2, self.min_rel_det,
                                            self.L, self.use, self.ax, self.ay)
        else:  # needs every neighbour's L_j first
            csph_ops.correction_matrices(self.x, self.y, self.vol, nl.offsets, nl.nbrs, kid,
                                         d.h, self.min_rel_det, self.L, self.use)
            csph_ops.acceleration_adjoint(self.x, self.y, self.pterm, self.mass, nl.offsets,
                                          nl.nbrs, kid, d.h, self.L, self._active, self.ax,
                                          self.ay)

    def _continuity(self) -> None:
        d, med = self.disc, self.problem.medium
        rate = (csph_ops.continuity_adjoint if d.correction == "gradient"
                else csph_ops.continuity_rate)
        rate(self.x, self.y, self.u, self.v, self.rho, self.vol, self.nl.offsets, self.nl.nbrs,
             self.kernel.kid, d.h, med.rho0, d.continuity == "rho", self.L, self._active,
             self.drho)

    def advance_to(self, t: float):
        if self.step == 0:
            self._momentum0 = self.momentum()
        f = super().advance_to(t)
        drift = np.hypot(*(self.momentum() - self._momentum0))
        scale = float(np.sum(self.mass * np.hypot(self.u, self.v)))
        self.info.update(corrected_fraction=float(np.mean(self.use)),
                         n_fallback=int(np.sum(~self.use)),
                         momentum_drift=float(drift),
                         momentum_drift_rel=float(drift / scale) if scale > 0 else 0.0)
        return f

"""Corrective SPH [S13]-[S16]: the kernel-gradient correction on top of :class:`SPH`.

Everything but the two rates is inherited: kernels, neighbour list, layouts, boundaries and
the leap-frog [S10]. ``L_i = M_i^{-1}`` [S13] is recomputed from the current positions in the
momentum pass of every step (fused with it: no extra pass over the pairs), and the next
step's continuity rate uses it at those same positions.

The corrected gradient [S14] and divergence [S15] are each exact for linear fields on any
layout, but together they are not a discrete adjoint pair, so no energy is conserved. Measured
on the Gaussian pulse (C 0.1, h/dx 1.44): applied everywhere, the pair grows by ~9 %/step at
free-edge particles (truncated support); applied only to particles with full support, with the
standard sum-form [S8] and difference-form [S6] (an adjoint pair, also at edges) elsewhere, it
is stable on the regular lattice (where L is uniform in the interior) but not on perturbed
ones, where L varies from particle to particle: at dx 0.06, 10 %, the energy grew 1.46-fold by
0.03 s and 1860-fold by 0.045 s. Three forms, by ``correction``:

``consistent`` (default): both corrected operators [S14]/[S15] at the particles with full
    kernel support (farther than the support radius from the edge of the particle cloud;
    measured by the run record's ``corrected_fraction``), standard [S8]/[S6] at the truncated
    edges, and delta-SPH density diffusion (Antuono et al. 2010, Marrone et al. 2011)
    ``D_i = 2 delta h c0 sum_j V_j |F_ij| (rho'_j - rho'_i - (g_i + g_j).(x_j - x_i)/2)`` with
    the corrected gradients ``g``. D vanishes for linear fields and is O(h^3) (a fourth-order
    hyperdiffusion) on smooth ones, so it keeps the consistency, but it damps the grid-scale
    particle noise that the non-adjoint pair feeds at a rate ~c0/h, which is what makes the
    scheme stable; delta = 0.1 is the literature's standard value (not tuned here). Measured
    at dx 0.06, 10 %: energy falls monotonically by 1.2 % over 0.045 s, eps_pre at 0.04 s is
    0.0071 against 0.0148 for sph (delta 0.02 is marginal: the energy turns up by 0.045 s).
    The diffusion is explicit (forward Euler in the continuity half of [S10]). Its largest
    rate, on a checkerboard, is at most ``4 delta h c0 sum_j V_j |F_ij| = 80 delta c0 / (7 h)``
    for the cubic kernel, so it needs ``C <= 0.175 (h/dx) / delta``: 2.5 at h/dx 1.44, near
    the lattice limit 2.68 and far above the studied range (C <= 0.925; runs at C 0.9 stable).
``gradient``: momentum with the corrected gradient [S14],
    ``a_i = -(1/rho_i) L_i sum_j V_j (p'_j - p'_i) grad_i W_ij``; continuity its adjoint,
    ``d rho'_i/dt = -rho_i sum_j V_j (L_i u_i + L_j u_j) . grad_i W_ij``. The semi-discrete
    system is skew-adjoint: the acoustic energy
    ``E = sum V_i (p_i^2/(2 rho0 c0^2) + rho0 |u_i|^2/2)`` is conserved on any layout (the
    leap-frog adds only its bounded O(dt^2) oscillation), stable by construction. But the
    divergence keeps a zeroth-order error where ``sum_j V_j grad_i W_ij != 0`` or L varies (any
    perturbed layout), so on perturbed layouts it is little better than sph.
``divergence``: continuity with the corrected divergence [S15]; momentum its adjoint, the
    symmetric form with corrected kernel gradients,
    ``a_i = -sum_j m_j (p_i/rho_i^2 L_i + p_j/rho_j^2 L_j) grad_i W_ij`` (Bonet & Lok 1999):
    energy and momentum conserved, the gradient has standard SPH's zeroth-order error.

Particles whose ``M_i`` is near-singular fall back to ``L_i = I`` (counted in the record as
``n_fallback``).
"""
from __future__ import annotations

import numpy as np

from problems import Problem

from . import csph_ops
from . import ops as sph_ops
from ..base import Discretisation
from .solver import SPH

CORRECTIONS = ("consistent", "gradient", "divergence")
#: delta of the consistent form's density diffusion when the discretisation gives none
DEFAULT_DIFFUSION = 0.1


class CSPH(SPH):
    """Corrective SPH: one corrected operator [S14] or [S15] and its adjoint (stable)."""

    name = "csph"
    options = SPH.options + ("correction", "diffusion")
    #: relative determinant ``det M / (tr M / 2)^2`` below which M_i counts as singular
    min_rel_det = 1e-3

    @classmethod
    def check(cls, problem: Problem, disc: Discretisation) -> None:
        super().check(problem, disc)
        if disc.correction not in CORRECTIONS:
            raise ValueError(f"unknown csph correction {disc.correction!r}; valid choices: "
                             f"{', '.join(CORRECTIONS)}")
        nu = disc.diffusion
        if nu is not None and disc.correction != "consistent" and nu != 0:
            raise ValueError(f"density diffusion (delta = {nu}) belongs to the consistent csph "
                             f"form; the {disc.correction!r} form is an adjoint pair, stable "
                             "without it")
        if nu is not None and not (0 <= nu < 10):
            raise ValueError(f"csph diffusion delta must lie in [0, 10), got {nu!r}")

    @classmethod
    def diffusion_delta(cls, disc: Discretisation) -> float:
        """The delta the run uses (0 for the adjoint forms)."""
        if disc.correction != "consistent":
            return 0.0
        return DEFAULT_DIFFUSION if disc.diffusion is None else float(disc.diffusion)

    @classmethod
    def symbol(cls, kx, ky, disc: Discretisation) -> np.ndarray:
        """On the regular lattice ``L = M^{-1} = I/(1+e)`` everywhere, so both forms are the
        standard symbol divided by ``1+e = M_xx`` (``K -> k`` as ``k -> 0``)."""
        small = 1e-6 / disc.dx
        m_xx = cls.lattice_gradient_symbol(np.array(small), np.array(0.0), disc)[0] / small
        return cls.lattice_gradient_symbol(kx, ky, disc) / m_xx

    def _on_rebuild(self) -> None:
        if not hasattr(self, "L"):
            n = self.x.size
            self.L = np.zeros((n, 3))
            self.use = np.zeros(n, bool)
            self.g = np.zeros((n, 2))  # corrected gradient of rho' (consistent form)
            self.interior = self.full_support(self.x, self.y, self.kernel.support * self.disc.h)
            if self.disc.correction != "consistent":  # the adjoint forms correct everywhere
                self.interior[:] = True

    @staticmethod
    def full_support(x: np.ndarray, y: np.ndarray, radius: float) -> np.ndarray:
        """Particles whose kernel support (a disk of ``radius``) lies inside the bounding box
        of the particle cloud: no truncated neighbourhood. Fixed at set-up (acoustic
        displacements are a tiny fraction of dx)."""
        return ((x >= x.min() + radius) & (x <= x.max() - radius)
                & (y >= y.min() + radius) & (y <= y.max() - radius))

    def _acceleration(self) -> None:
        d, med = self.disc, self.problem.medium
        kid, nl, c2 = self.kernel.kid, self.nl, med.c0**2
        sph_ops.particle_terms(self.rho, self.mass, med.rho0, c2, self.vol, self.pterm)
        if d.correction == "consistent":
            csph_ops.acceleration_consistent(self.x, self.y, self.rho, self.pterm, self.vol,
                                             self.mass, nl.offsets, nl.nbrs, kid, d.h, med.rho0,
                                             c2, self.min_rel_det, self.interior, self.L,
                                             self.use, self.g, self.ax, self.ay)
        elif d.correction == "gradient":  # L_i only: matrices in the same pass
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
        args = (self.x, self.y, self.u, self.v, self.rho, self.vol, self.nl.offsets, self.nl.nbrs,
                self.kernel.kid, d.h, med.rho0, d.continuity == "rho", self.L)
        if d.correction == "gradient":
            csph_ops.continuity_adjoint(*args, self._active, self.drho)
        else:  # g is zero (and unused) in the divergence form
            csph_ops.continuity_rate(*args, self.g, self._nu, self._active, self.drho)

    def _setup(self) -> None:
        self._nu = self.diffusion_delta(self.disc) * self.disc.h * self.problem.medium.c0
        super()._setup()

    def advance_to(self, t: float):
        if self.step == 0:
            self._momentum0 = self.momentum()
        f = super().advance_to(t)
        drift = np.hypot(*(self.momentum() - self._momentum0))
        scale = float(np.sum(self.mass * np.hypot(self.u, self.v)))
        self.info.update(corrected_fraction=float(np.mean(self.use)),
                         n_fallback=int(np.sum(self.interior & ~self.use)),
                         diffusion_delta=self.diffusion_delta(self.disc),
                         momentum_drift=float(drift),
                         momentum_drift_rel=float(drift / scale) if scale > 0 else 0.0)
        return f

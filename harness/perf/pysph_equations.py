"""The linear-acoustic SPH rates [E6], [E8] written as PySPH ``Equation`` s (peer timing only).

Imported by :func:`harness.perf.peers.pysph_rhs` when PySPH is installed. Particle arrays carry
the total density ``rho = rho0 + rho'``; ``p`` holds ``p' = c0^2 rho'``.
"""
from __future__ import annotations

from pysph.sph.equation import Equation


class LinearPressure(Equation):
    """``p' = c0^2 (rho - rho0)`` per particle (our ``particle_terms``)."""

    def __init__(self, dest, sources, rho0, c2):
        self.rho0 = rho0
        self.c2 = c2
        super().__init__(dest, sources)

    def initialize(self, d_idx, d_p, d_rho):
        d_p[d_idx] = self.c2 * (d_rho[d_idx] - self.rho0)


class LinearContinuity(Equation):
    """[E6]: ``d rho'_i/dt = rho_i sum_j (m_j/rho_j) (u_i - u_j) . grad_i W_ij``."""

    def initialize(self, d_idx, d_arho):
        d_arho[d_idx] = 0.0

    def loop(self, d_idx, d_arho, d_rho, s_idx, s_m, s_rho, DWIJ, VIJ):
        d_arho[d_idx] += d_rho[d_idx] * s_m[s_idx] / s_rho[s_idx] * (DWIJ[0] * VIJ[0]
                                                                    + DWIJ[1] * VIJ[1])


class LinearMomentum(Equation):
    """[E8]: ``a_i = -sum_j m_j (p'_i/rho_i^2 + p'_j/rho_j^2) grad_i W_ij``."""

    def initialize(self, d_idx, d_au, d_av):
        d_au[d_idx] = 0.0
        d_av[d_idx] = 0.0

    def loop(self, d_idx, d_au, d_av, d_p, d_rho, s_idx, s_m, s_p, s_rho, DWIJ):
        tmp = -s_m[s_idx] * (d_p[d_idx] / (d_rho[d_idx] * d_rho[d_idx])
                             + s_p[s_idx] / (s_rho[s_idx] * s_rho[s_idx]))
        d_au[d_idx] += tmp * DWIJ[0]
        d_av[d_idx] += tmp * DWIJ[1]

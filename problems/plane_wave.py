"""Driven plane wave, [E20]."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Boundary, Defaults, Domain, ExactFields, Medium, Problem


@dataclass(frozen=True)
class PlaneWave(Problem):
    """``p' = A sin(omega t - k x)`` for ``x <= c0 t``, else 0 [E20]; driven from ``x <= 0``.

    Side rows beyond y = 0 and y = 1 copy their interior partner, so the wave stays planar.
    Errors are taken in ``5 < x < 10, 0.1 < y < 0.4`` at 45 ms ([E20]).
    """

    A: float = 50.0
    omega: float = 800.0
    c0: float = 340.0
    rho0: float = 1.0
    x_max: float = 18.5

    name = "plane-wave"
    t_end = 0.045
    output_times = (0.045,)
    defaults = Defaults(dx=0.05, h=0.10, dt=5e-7)

    @property
    def k(self) -> float:
        return self.omega / self.c0

    @property
    def medium(self) -> Medium:
        return Medium(self.c0, self.rho0)

    @property
    def domain(self) -> Domain:
        return Domain(-0.5, self.x_max, -0.5, 1.5)

    @property
    def boundary(self) -> Boundary:
        return Boundary(driven_x_max=0.0, copy_rows=(0.0, 1.0), edges="truncated")

    @property
    def amplitude(self) -> float:
        return self.A

    def exact(self, x: np.ndarray, y: np.ndarray, t: float) -> ExactFields:
        x = np.asarray(x, dtype=float)
        phase = self.omega * t - self.k * x
        p = np.where(x <= self.c0 * t, self.A * np.sin(phase), 0.0)
        return ExactFields(p=p, u=p / (self.rho0 * self.c0), v=np.zeros_like(p),
                           rho=p / self.c0**2)

    def error_region(self, x: np.ndarray, y: np.ndarray,
                     t: float | None = None) -> np.ndarray:
        # the region does not depend on time
        return (x > 5.0) & (x < 10.0) & (y > 0.1) & (y < 0.4)

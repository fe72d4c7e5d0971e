"""The workshop pulse of the `cylinder` problem scattered by a penetrable cylinder of a second
fluid, exact by the two-fluid eigenfunction expansion [E54]-[E57]
(docs/fluid-cylinder-problem.md)."""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from numbers import Real

import numpy as np

from .base import ExactFields, Medium
from .cylinder import CylinderPulse
from .fluid_cylinder_exact import FluidCylinderPulse
from .geometry import Disc, Geometry, MaterialRegion


@dataclass(frozen=True)
class FluidCylinderCase(CylinderPulse):
    """The `cylinder` problem (same units, domain, probes A, B, C, outputs c0 t = 6, 8, 10 and
    error region [E43]) with the rigid disc replaced by fluid of ``rho2``, ``c2``: declared as
    ``MaterialRegion(Disc(...), Medium(c2, rho2))``, the outer medium (``rho0``, ``c0``) is the
    background. Default contrast rho2 = 2, c2 = 510: the `interface` problem's "moderate"
    (rho x2, c x1.5, Z2/Z1 = 3), a clearly penetrable disc (R = 0.5 at normal incidence) whose
    inner resonances are broad (half-widths >= 0.97 in workshop units, [E57]).

    Exact solution [E54]-[E56] (:class:`FluidCylinderPulse`, nondimensional with the outer
    medium) scaled as the rigid one: ``p' = A P(x, c0 t)``, ``u = A U(x, c0 t)/(rho0 c0)``
    (U already carries the inner 1/rho2), ``rho' = p'/c^2`` of the local medium.

    The error region is the rigid one's [E43]: edge signals start outside the disc and, while
    they have not reached the disc (the domain check, as for `cylinder`), travel at c0; the
    scattered field is generated in the disc and leaves it at c0, so the faster inner medium
    does not change either bound (docs/fluid-cylinder-problem.md, [E58])."""

    rho2: float = 2.0
    c2: float = 510.0

    name = "fluid-cylinder"

    def __post_init__(self) -> None:
        for f in ("rho2", "c2"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, Real) or not math.isfinite(v) or v <= 0:
                raise ValueError(f"fluid-cylinder: {f} must be a positive finite number, "
                                 f"got {v!r}")
        super().__post_init__()
        # the supported contrasts [E57] (ValueError otherwise, with the reason)
        _ = self.solution
        # [E58]: the scattered field's edge signals must not reach the disc either
        tau_hit = self.source_x - self.radius - 3 * self.b
        if not tau_hit + 2 * (self.half_width - self.radius) > self.taus[-1]:
            raise ValueError("fluid-cylinder: a scattered edge signal reaches the disc before "
                             "the last output time: enlarge half_width")

    @property
    def medium2(self) -> Medium:
        return Medium(self.c2, self.rho2)

    @property
    def geometry(self) -> Geometry:
        return Geometry(regions=(MaterialRegion(Disc(centre=(0.0, 0.0), radius=self.radius),
                                                self.medium2),))

    @property
    def solution(self) -> FluidCylinderPulse:
        return _solution(self.radius, self.source_x, self.b, self.rho2 / self.rho0,
                         self.c2 / self.c0)

    def exact(self, x: np.ndarray, y: np.ndarray, t: float) -> ExactFields:
        """[E54]-[E56] at points (x, y), time t, inside the disc too; t < 0 by the time
        symmetry of a start from rest (p' even, u odd)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        p, u, v = np.zeros(x.shape), np.zeros(x.shape), np.zeros(x.shape)
        tau = self.c0 * abs(float(t))
        sign = 1.0 if t >= 0 else -1.0
        if tau == 0.0:  # the initial data in closed form (below exp(-212) in the disc)
            p = self.A * np.exp(-self.solution.alpha * ((x - self.source_x) ** 2 + y**2))
        elif tau <= self.free_until:  # nothing has reached the disc: the free pulse [E22]
            e = self._free.exact(x - self.source_x, y, abs(float(t)))
            p, u, v = e.p, sign * e.u, sign * e.v
        elif x.size:
            P, U, V = self.solution.fields(x, y, tau)
            z = self.rho0 * self.c0 * sign
            p, u, v = self.A * P, self.A * U / z, self.A * V / z
        _, c = self.geometry.medium_at(x, y, self.medium)
        return ExactFields(p=p, u=u, v=v, rho=p / c**2)


@functools.lru_cache(maxsize=8)
def _solution(radius: float, source_x: float, b: float, rho: float, c: float
              ) -> FluidCylinderPulse:
    """One solution object per geometry and contrast, so its memoised tables serve every case."""
    return FluidCylinderPulse(radius=radius, source_x=source_x, b=b, rho=rho, c=c)

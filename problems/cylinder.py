"""The second CAA workshop's cylinder (Category 1, Problem 2): a Gaussian pulse scattered by a
rigid circular cylinder, exact by the eigenfunction expansion of [E38]-[E40]
(docs/cylinder-problem.md)."""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from numbers import Real

import numpy as np

from .base import Boundary, Defaults, Domain, ExactFields, Medium, Problem
from .cylinder_exact import RigidCylinderPulse
from .gaussian import GaussianPulse
from .geometry import Disc, Geometry, Obstacle

#: the workshop's probes: r = 5 at 90, 135 and 180 degrees
PROBE_ANGLES = {"A": 90.0, "B": 135.0, "C": 180.0}
#: the workshop's answer window and our output times, in c0 t (workshop time units)
WINDOW = (6.0, 10.0)
OUTPUT_TAUS = (6.0, 8.0, 10.0)


@dataclass(frozen=True)
class CylinderPulse(Problem):
    """The workshop problem in the suite's units: lengths in metres as the workshop gives them
    (cylinder diameter 1 m), times the workshop's divided by ``c0`` (c0 t = 10 is
    t = 29.4 ms at 340 m/s). Rigid cylinder of ``radius`` at the origin; initial
    ``p' = A exp(-ln 2 ((x - source_x)^2 + y^2)/b^2)``, at rest. The answer is p'(t) at the
    probes A, B, C (r = 5 m at 90, 135, 180 degrees) for ``6 <= c0 t <= 10``.

    Exact solution [E38]-[E40] (:class:`RigidCylinderPulse`, nondimensional) scaled:
    ``p' = A P(x, c0 t)``, ``u = A U(x, c0 t)/(rho0 c0)``, ``rho' = p'/c0^2``; points in the
    cylinder get 0 (callers mask them).

    Errors are taken over the fluid points no signal from a truncated outer edge can have
    reached [E43]: farther than ``c0 t + 3 b`` from every first-order edge image of the source
    (the incident pulse's edge signals), and, for the scattered field, whose support at time t
    lies within ``c0 t - tau_hit + a`` of the centre (``tau_hit = source_x - a - 3 b``, when the
    pulse's support first touches the cylinder), farther than ``c0 t - tau_hit + a`` from every
    edge image of the centre. The domain must keep edge signals off the cylinder until the last
    output time (else they would scatter again, which the region does not follow): checked.
    """

    A: float = 1.0
    c0: float = 340.0
    rho0: float = 1.0
    radius: float = 0.5
    source_x: float = 4.0
    b: float = 0.2
    half_width: float = 8.5
    probe_radius: float = 5.0

    name = "cylinder"
    defaults = Defaults(dx=0.05, h_ratio=1.44, cfl=0.1)

    def __post_init__(self) -> None:
        for f in ("A", "c0", "rho0", "radius", "source_x", "b", "half_width", "probe_radius"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, Real) or not math.isfinite(v):
                raise ValueError(f"cylinder: {f} must be a finite number, got {v!r}")
        for f in ("c0", "rho0", "radius", "b", "half_width", "probe_radius"):
            if getattr(self, f) <= 0:
                raise ValueError(f"cylinder: {f} must be positive, got {getattr(self, f)!r}")
        if not self.source_x - self.radius > 3 * self.b:
            raise ValueError("cylinder: the pulse's support (radius 3 b) must start clear of the "
                             f"cylinder: source_x - radius = {self.source_x - self.radius:g} m "
                             f"<= 3 b = {3 * self.b:g} m")
        w = self.half_width
        if not (self.source_x + 3 * self.b < w and self.radius < w and self.probe_radius < w):
            raise ValueError(f"cylinder: the source, the cylinder and the probes must lie inside "
                             f"the domain [-{w:g}, {w:g}]^2")
        if not self.probe_radius > self.radius:
            raise ValueError("cylinder: the probes must lie outside the cylinder")
        reach = self.taus[-1] + 3 * self.b
        far = float(np.min(np.hypot(*self.edge_images(self.source_x, 0.0).T))) - self.radius
        if not far > reach:
            raise ValueError(f"cylinder: an outer edge's signal reaches the cylinder at c0 t = "
                             f"{far - 3 * self.b:.4g}, before the last output time c0 t = "
                             f"{self.taus[-1]:g}: enlarge half_width")

    # -- what the problem is ----------------------------------------------------------------
    @property
    def taus(self) -> tuple[float, ...]:
        """The output times in c0 t (workshop units)."""
        return OUTPUT_TAUS

    @property
    def output_times(self) -> tuple[float, ...]:
        return tuple(tau / self.c0 for tau in OUTPUT_TAUS)

    @property
    def t_end(self) -> float:
        return self.output_times[-1]

    @property
    def medium(self) -> Medium:
        return Medium(self.c0, self.rho0)

    @property
    def domain(self) -> Domain:
        w = self.half_width
        return Domain(-w, w, -w, w)

    @property
    def boundary(self) -> Boundary:
        return Boundary(edges="truncated")

    @property
    def amplitude(self) -> float:
        return self.A

    @property
    def geometry(self) -> Geometry:
        return Geometry(obstacles=(Obstacle(Disc(centre=(0.0, 0.0), radius=self.radius)),))

    @property
    def probes(self) -> dict[str, tuple[float, float]]:
        r = self.probe_radius
        return {k: (r * math.cos(math.radians(a)), r * math.sin(math.radians(a)))
                for k, a in PROBE_ANGLES.items()}

    @property
    def probe_window(self) -> tuple[float, float]:
        return WINDOW[0] / self.c0, WINDOW[1] / self.c0

    @property
    def probe_interval(self) -> float:
        """0.01 in c0 t: ten samples or more per period of the pulse's shortest significant
        wave (its spectrum is below 1e-3 of its peak above c0 k = 20)."""
        return 0.01 / self.c0

    # -- exact solution -----------------------------------------------------------------------
    @property
    def solution(self) -> RigidCylinderPulse:
        return _solution(self.radius, self.source_x, self.b)

    def exact(self, x: np.ndarray, y: np.ndarray, t: float) -> ExactFields:
        """[E38]-[E40] at points (x, y), time t; t < 0 by the time symmetry of a start from
        rest (p' even, u odd in t), which a staggered scheme's u at -dt/2 needs."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        fluid = np.hypot(x, y) > self.radius
        p, u, v = np.zeros(x.shape), np.zeros(x.shape), np.zeros(x.shape)
        tau = self.c0 * abs(float(t))
        if tau == 0.0:  # the initial data in closed form
            p[fluid] = self.A * np.exp(-self.solution.alpha * ((x[fluid] - self.source_x) ** 2
                                                              + y[fluid] ** 2))
        elif tau <= self.free_until:
            e = self._free.exact(x[fluid] - self.source_x, y[fluid], abs(float(t)))
            sign = 1.0 if t >= 0 else -1.0
            p[fluid], u[fluid], v[fluid] = e.p, sign * e.u, sign * e.v
        elif fluid.any():
            P, U, V = self.solution.fields(x[fluid], y[fluid], tau)
            z = self.rho0 * self.c0 * (1.0 if t >= 0 else -1.0)
            p[fluid], u[fluid], v[fluid] = self.A * P, self.A * U / z, self.A * V / z
        return ExactFields(p=p, u=u, v=v, rho=p / self.c0**2)

    @property
    def free_until(self) -> float:
        """c0 t before which the pulse's support (where it is above exp(-40), radius
        ``sqrt(40/alpha)``) has not reached the cylinder: there the scattered field is below
        exp(-40) and the free pulse [E22] is the solution (agreeing with [E40] to its
        quadrature error, docs/cylinder-problem.md); set-up evaluations (t = 0, -dt/2) take
        this cheap route."""
        return self.source_x - self.radius - self.solution.support

    @property
    def _free(self) -> GaussianPulse:
        w = self.half_width
        return GaussianPulse(A=self.A, b=self.b, c0=self.c0, rho0=self.rho0,
                             half_width=math.hypot(w + abs(self.source_x), w))

    def exact_history(self, x: np.ndarray, y: np.ndarray, times: np.ndarray) -> np.ndarray:
        """p' at a few points for many times by the per-point route of [E40]."""
        x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
        taus = self.c0 * np.atleast_1d(np.asarray(times, float))
        return self.A * self.solution.history(x, y, taus)

    # -- where errors are taken ---------------------------------------------------------------
    def edge_images(self, px: float, py: float) -> np.ndarray:
        """(4, 2): the point's mirror images across the four outer edge lines."""
        w = self.half_width
        return np.array([(2 * w - px, py), (-2 * w - px, py), (px, 2 * w - py), (px, -2 * w - py)])

    def error_region(self, x: np.ndarray, y: np.ndarray, t: float | None = None) -> np.ndarray:
        """[E43]: fluid points no edge signal can have reached by t (None: the last output
        time)."""
        tau = self.taus[-1] if t is None else self.c0 * float(t)
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        ok = self.geometry.fluid_mask(x, y)
        for ex, ey in self.edge_images(self.source_x, 0.0):
            ok &= np.hypot(x - ex, y - ey) > tau + 3 * self.b
        scattered = tau - (self.source_x - self.radius - 3 * self.b) + self.radius
        if scattered > 0:
            for ex, ey in self.edge_images(0.0, 0.0):
                ok &= np.hypot(x - ex, y - ey) > scattered
        return ok


@functools.lru_cache(maxsize=8)
def _solution(radius: float, source_x: float, b: float) -> RigidCylinderPulse:
    """One solution object per geometry, so its memoised tables serve every case."""
    return RigidCylinderPulse(radius=radius, source_x=source_x, b=b)

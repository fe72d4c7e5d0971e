"""Gaussian pulse next to a rigid planar wall, exact by the image method [E30]-[E31]
(docs/wall-problem.md)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real

import numpy as np

from .base import Defaults, ExactFields
from .gaussian import GaussianPulse
from .geometry import Geometry, HalfPlane, Obstacle


@dataclass(frozen=True)
class WallPulse(GaussianPulse):
    """The Gaussian pulse [E21] at the origin beside a rigid wall through ``d n``.

    ``n = (cos theta, sin theta)`` with ``theta`` in degrees; the solid is the half-plane
    ``(x - d n) . n >= 0``, the fluid the pulse's side. The exact solution [E30] is the free-field
    pulse [E22] plus its mirror image centred at ``2 d n`` (the sum has zero normal velocity on
    the wall line by symmetry), evaluated with :class:`GaussianPulse`'s tabulated radial
    solution; points in the solid get the same formula (callers mask them).

    Errors are taken over the fluid points that no signal reflected by an outer edge can have
    reached [E31]: distance to every first-order edge image of the source and of its wall image
    greater than ``c0 t + 3 b`` (3 b: the pulse's support radius, amplitude 2^-9 there).

    The pulse has met the wall and reflected by ``(d + 3 b)/c0`` (13.2 ms at the defaults);
    ``t_end = 0.02 s`` shows the reflected pulse well clear of the wall while the error region
    still holds it in the default 20 m square, which keeps the domain and a convergence study
    affordable.

    The image solution is exact for the initial pressure ``G(x) + G(x - 2 d n)`` (G the Gaussian),
    which is what :meth:`initial` returns; in the fluid the image's term is at most
    ``A 2^-(d/b)^2`` (at the wall).
    """

    d: float = 3.0
    theta: float = 30.0
    half_width: float = 10.0  # the Gaussian's fields (A, b, c0, rho0, r_step) as they are

    name = "wall"
    t_end = 0.02
    output_times = (0.015, 0.02)
    defaults = Defaults(dx=0.12, h_ratio=1.44, cfl=0.1)

    def __post_init__(self) -> None:
        for f in ("A", "b", "d", "theta", "half_width", "c0", "rho0", "r_step"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, Real) or not math.isfinite(v):
                raise ValueError(f"wall: {f} must be a finite number, got {v!r}")
        for f in ("b", "half_width", "c0", "rho0", "r_step"):
            if getattr(self, f) <= 0:
                raise ValueError(f"wall: {f} must be positive, got {getattr(self, f)!r}")
        if not self.d > 3 * self.b:
            # the pulse's support (radius 3b) must start clear of the wall
            raise ValueError(f"wall: the wall distance d must exceed 3 b = {3 * self.b:g} m "
                             f"(the pulse's support radius), got d = {self.d!r}")
        wx, wy = self.wall_point
        if max(abs(wx), abs(wy)) >= self.half_width:
            raise ValueError(f"wall: the wall point d n = ({wx:.4g}, {wy:.4g}) must lie inside "
                             f"the domain [-{self.half_width:g}, {self.half_width:g}]^2")

    @property
    def normal(self) -> tuple[float, float]:
        """Unit normal n of the wall, pointing from the fluid into the solid."""
        th = math.radians(self.theta)
        return math.cos(th), math.sin(th)

    @property
    def wall_point(self) -> tuple[float, float]:
        nx, ny = self.normal
        return self.d * nx, self.d * ny

    @property
    def image_centre(self) -> tuple[float, float]:
        """The source's mirror image across the wall line, ``2 d n``."""
        nx, ny = self.normal
        return 2 * self.d * nx, 2 * self.d * ny

    @property
    def geometry(self) -> Geometry:
        nx, ny = self.normal
        # HalfPlane's normal points out of the solid, into the fluid: -n
        return Geometry(obstacles=(Obstacle(HalfPlane(point=self.wall_point, normal=(-nx, -ny))),))

    def exact(self, x: np.ndarray, y: np.ndarray, t: float) -> ExactFields:
        """[E30]: free-field pulse [E22] at the origin plus its image at ``2 d n``."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        sx, sy = self.image_centre
        r0 = np.hypot(x, y)
        r1 = np.hypot(x - sx, y - sy)
        # one radial table serves both terms (same time, r up to the farther point)
        r_need = max(float(r0.max(initial=0.0)), float(r1.max(initial=0.0)),
                     math.hypot(self.half_width, self.half_width))
        p_of_r, u_of_r = self._table(float(t), float(math.ceil(r_need + 1.0)))
        p = p_of_r(r0) + p_of_r(r1)
        u = np.zeros_like(p)
        v = np.zeros_like(p)
        for r, ox, oy in ((r0, 0.0, 0.0), (r1, sx, sy)):
            ur = u_of_r(r)
            safe = np.where(r > 0, r, 1.0)  # u_r(0) = 0: any direction
            u += ur * (x - ox) / safe
            v += ur * (y - oy) / safe
        return ExactFields(p=p, u=u, v=v, rho=p / self.c0**2)

    def edge_images(self) -> np.ndarray:
        """(8, 2): the first-order images of the source and of its wall image across the four
        outer edge lines x = +-w, y = +-w."""
        w = self.half_width
        out = []
        for sx, sy in ((0.0, 0.0), self.image_centre):
            out += [(2 * w - sx, sy), (-2 * w - sx, sy), (sx, 2 * w - sy), (sx, -2 * w - sy)]
        return np.array(out)

    def error_region(self, x: np.ndarray, y: np.ndarray, t: float | None = None) -> np.ndarray:
        """[E31]: fluid points farther than ``c0 t + 3 b`` from every edge image (t = None: the
        last output time)."""
        t = self.output_times[-1] if t is None else float(t)
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        reach = self.c0 * t + 3 * self.b
        ok = self.geometry.fluid_mask(x, y)
        for ex, ey in self.edge_images():
            ok &= np.hypot(x - ex, y - ey) > reach
        return ok

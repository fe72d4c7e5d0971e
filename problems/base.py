"""Problem interface (docs/problems-and-methods.md): medium, domain, exact solution, boundary description.

A problem knows nothing about discretisations. It states *what* happens at its boundaries
(declaratively, :class:`Boundary`) and what lies inside its domain (obstacles and material
regions, :class:`~problems.geometry.Geometry`); each method decides *how* to realise them.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, fields, is_dataclass

import numpy as np

from .geometry import Geometry
from .medium import Medium


#: density ratio beyond which two media make a problem of the family ``media-stiff``
STIFF_DENSITY_RATIO = 10.0


@dataclass(frozen=True)
class Domain:
    """Axis-aligned rectangle ``xmin <= x <= xmax``, ``ymin <= y <= ymax`` (m)."""

    xmin: float
    xmax: float
    ymin: float
    ymax: float

    def lattice(self, dx: float) -> tuple[np.ndarray, np.ndarray]:
        """1D coordinates ``i*dx`` of the integers i whose points fit in the domain (§6.1)."""
        eps = 1e-9 * dx
        ix = np.arange(np.ceil((self.xmin - eps) / dx), np.floor((self.xmax + eps) / dx) + 1)
        iy = np.arange(np.ceil((self.ymin - eps) / dx), np.floor((self.ymax + eps) / dx) + 1)
        return ix * dx, iy * dx


@dataclass(frozen=True)
class Boundary:
    """Declarative boundary treatment (docs/problems-and-methods.md).

    driven_x_max: points with ``x <= driven_x_max`` take the exact fields every step.
    copy_rows: ``(y_lo, y_hi)``; points below ``y_lo`` copy the row at ``y_lo``, points above
        ``y_hi`` copy the top interior row (largest lattice ``y <= y_hi``), same column.
    edges: what the remaining domain edges are: ``"truncated"`` means the medium simply ends
        there; SPH realises that as a free edge, FDTD as a rigid wall (normal velocity 0).
    """

    driven_x_max: float | None = None
    copy_rows: tuple[float, float] | None = None
    edges: str = "truncated"


@dataclass(frozen=True)
class ExactFields:
    """Exact p', u, v, rho' at a set of points and one time."""

    p: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray


@dataclass(frozen=True)
class Defaults:
    """Default discretisation of a problem: dx, and h (or h/dx), dt (or Courant number)."""

    dx: float
    h_ratio: float | None = None
    h: float | None = None
    cfl: float | None = None
    dt: float | None = None


class Problem(ABC):
    """A 2D linear-acoustics problem with an exact solution."""

    name: str = ""
    medium: Medium
    domain: Domain
    boundary: Boundary
    amplitude: float  # p_ref of the error norms [E24]
    t_end: float
    output_times: tuple[float, ...]
    defaults: Defaults

    @abstractmethod
    def exact(self, x: np.ndarray, y: np.ndarray, t: float) -> ExactFields:
        """Exact (p', u, v, rho') at points (x, y) and time t, vectorised over the points."""

    @property
    def geometry(self) -> Geometry:
        """Obstacles and material regions in the domain; none by default (all fluid, ``medium``)."""
        return Geometry()

    @property
    def family(self) -> str:
        """The problem family whose best-practice Courant numbers a method applies (the
        ``courant`` study measures them): ``free`` (one fluid, no obstacle), ``rigid`` (rigid
        obstacles), ``media`` (material regions), ``media-stiff`` (densities more than
        :data:`STIFF_DENSITY_RATIO` apart: light particles beside heavy ones are far stiffer
        than either medium, which limits a particle method's time step [E52])."""
        g = self.geometry
        if g.regions:
            rho = [self.medium.rho0] + [r.medium.rho0 for r in g.regions]
            return "media-stiff" if max(rho) / min(rho) > STIFF_DENSITY_RATIO else "media"
        return "rigid" if g.obstacles else "free"

    @property
    def max_sound_speed(self) -> float:
        """The largest c0 of the background and of the material regions (Courant numbers)."""
        return max([self.medium.c0] + [r.medium.c0 for r in self.geometry.regions])

    #: named points whose p' histories a run records, {name: (x, y)}; none by default
    probes: dict[str, tuple[float, float]] = {}
    #: (t0, t1): the time window of those histories; interval: their sampling interval (s)
    probe_window: tuple[float, float] | None = None
    probe_interval: float | None = None

    def exact_history(self, x: np.ndarray, y: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Exact p' at a few points (n,) for many times (m,), shape (n, m); problems with a
        faster route than one :meth:`exact` call a time override it."""
        x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
        return np.stack([self.exact(x, y, float(t)).p for t in np.atleast_1d(times)], axis=1)

    def initial(self, x: np.ndarray, y: np.ndarray) -> ExactFields:
        """Initial fields: the exact solution at t = 0."""
        return self.exact(x, y, 0.0)

    @abstractmethod
    def error_region(self, x: np.ndarray, y: np.ndarray, t: float | None = None) -> np.ndarray:
        """Boolean mask of the points over which errors [E24] are taken at time ``t``.

        ``t`` is the samples' time (None: the last output time); problems whose region does
        not depend on time ignore it."""

    def describe(self) -> dict:
        """Parameters of this problem instance, for run records."""
        own = {f.name: getattr(self, f.name) for f in fields(self) if f.repr} if is_dataclass(self) else {}
        return {"problem": self.name, "c0": self.medium.c0, "rho0": self.medium.rho0,
                "amplitude": self.amplitude, "t_end": self.t_end,
                "output_times": list(self.output_times), **own}

"""Declarative geometry of a problem: rigid obstacles and material regions (no physics).

A :class:`Shape` is a closed region of the plane. Its signed distance is negative inside,
positive outside and exact (Euclidean) everywhere; its outward normal is the unit normal of the
nearest boundary point, pointing out of the shape. Methods decide how to realise a shape
(ghost particles, staircased cells, ...); this module only describes it.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from numbers import Real
from typing import NamedTuple

import numpy as np

from .medium import Medium


def _pair(value, what: str) -> tuple[float, float]:
    """A finite 2-vector as a tuple of floats, or ValueError."""
    a = np.asarray(value, dtype=float)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be two finite numbers, got {value!r}")
    return float(a[0]), float(a[1])


def _points(x, y) -> tuple[np.ndarray, np.ndarray]:
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    return x, y


class Projection(NamedTuple):
    """Signed distance, closest boundary point and outward unit normal at a set of points."""

    sd: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    nx: np.ndarray
    ny: np.ndarray


class Shape(ABC):
    """A closed region of the plane, described by its exact signed distance."""

    @abstractmethod
    def project(self, x: np.ndarray, y: np.ndarray) -> Projection:
        """Signed distance, closest boundary point and outward normal, vectorised."""

    def signed_distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Euclidean distance to the boundary, negative inside the shape."""
        return self.project(x, y).sd

    def outward_normal(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Unit outward normal at the closest boundary point (any valid one on the medial axis)."""
        p = self.project(x, y)
        return p.nx, p.ny

    def closest_point(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest point of the boundary."""
        p = self.project(x, y)
        return p.cx, p.cy

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Boolean mask of the points in the closed shape (signed distance <= 0)."""
        return self.signed_distance(x, y) <= 0.0

    def mirror(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reflection across the tangent at the closest point, ``x - 2 sd n``."""
        # x = c + sd n, so x - 2 sd n = 2c - x; this form needs no normal and is exact for a line
        x, y = _points(x, y)
        p = self.project(x, y)
        return 2.0 * p.cx - x, 2.0 * p.cy - y


@dataclass(frozen=True)
class HalfPlane(Shape):
    """The half-plane ``(x - point) . normal <= 0``; ``normal`` (normalised) points out of it."""

    point: tuple[float, float]
    normal: tuple[float, float]

    def __post_init__(self) -> None:
        px, py = _pair(self.point, "HalfPlane point")
        nx, ny = _pair(self.normal, "HalfPlane normal")
        length = float(np.hypot(nx, ny))
        if length == 0.0:
            raise ValueError("HalfPlane normal must be non-zero")
        object.__setattr__(self, "point", (px, py))
        object.__setattr__(self, "normal", (nx / length, ny / length))

    def project(self, x: np.ndarray, y: np.ndarray) -> Projection:
        x, y = _points(x, y)
        (px, py), (nx, ny) = self.point, self.normal
        sd = (x - px) * nx + (y - py) * ny
        return Projection(sd, x - sd * nx, y - sd * ny, np.full_like(sd, nx), np.full_like(sd, ny))


@dataclass(frozen=True)
class Disc(Shape):
    """The closed disc ``|x - centre| <= radius``."""

    centre: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _pair(self.centre, "Disc centre"))
        r = float(self.radius)
        if not (np.isfinite(r) and r > 0.0):
            raise ValueError(f"Disc radius must be positive and finite, got {self.radius!r}")
        object.__setattr__(self, "radius", r)

    def project(self, x: np.ndarray, y: np.ndarray) -> Projection:
        x, y = _points(x, y)
        ox, oy = self.centre
        dx, dy = x - ox, y - oy
        rho = np.hypot(dx, dy)
        at_centre = rho == 0.0  # every direction is a valid normal there; take +x
        safe = np.where(at_centre, 1.0, rho)
        nx = np.where(at_centre, 1.0, dx / safe)
        ny = np.where(at_centre, 0.0, dy / safe)
        return Projection(rho - self.radius, ox + self.radius * nx, oy + self.radius * ny, nx, ny)


def _orient(ax, ay, bx, by, cx, cy):
    """Twice the signed area of triangle abc (> 0 counter-clockwise)."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def _on_box(ax, ay, bx, by, cx, cy):
    """c within the bounding box of segment ab (for collinear c: c on the segment)."""
    return ((np.minimum(ax, bx) <= cx) & (cx <= np.maximum(ax, bx))
            & (np.minimum(ay, by) <= cy) & (cy <= np.maximum(ay, by)))


def _segments_meet(ax, ay, bx, by, cx, cy, dx, dy) -> np.ndarray:
    """Whether closed segment ab meets closed segments cd (vectorised over c, d)."""
    d1 = _orient(cx, cy, dx, dy, ax, ay)
    d2 = _orient(cx, cy, dx, dy, bx, by)
    d3 = _orient(ax, ay, bx, by, cx, cy)
    d4 = _orient(ax, ay, bx, by, dx, dy)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    touch = (((d1 == 0) & _on_box(cx, cy, dx, dy, ax, ay))
             | ((d2 == 0) & _on_box(cx, cy, dx, dy, bx, by))
             | ((d3 == 0) & _on_box(ax, ay, bx, by, cx, cy))
             | ((d4 == 0) & _on_box(ax, ay, bx, by, dx, dy)))
    return proper | touch


@dataclass(frozen=True)
class Polygon(Shape):
    """A simple polygon (either orientation, convex or not) with its interior, closed.

    ``vertices`` are listed once each; the last connects back to the first.
    """

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        v = np.array(self.vertices, dtype=float)  # a copy: it is frozen below
        if v.ndim != 2 or v.shape[1] != 2:
            raise ValueError("Polygon vertices must be a sequence of (x, y) pairs, "
                             f"got shape {v.shape}")
        if v.shape[0] < 3:
            raise ValueError(f"Polygon needs at least 3 vertices, got {v.shape[0]}")
        if not np.all(np.isfinite(v)):
            raise ValueError("Polygon vertices must be finite")
        a, b = v, np.roll(v, -1, axis=0)
        e = b - a
        length = np.hypot(e[:, 0], e[:, 1])
        if np.any(length == 0.0):
            raise ValueError("Polygon has repeated consecutive vertices (do not close it by "
                             "repeating the first vertex)")
        self._check_simple(a, b, e)
        area2 = float(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]))
        scale = float(np.ptp(v[:, 0]) + np.ptp(v[:, 1]))
        if abs(area2) <= 1e-14 * scale**2:  # relative: rounding leaves collinear points ~eps off
            raise ValueError("Polygon is degenerate (zero area)")
        sign = 1.0 if area2 > 0 else -1.0  # outward normal is the edge turned clockwise for CCW
        n = sign * np.stack([e[:, 1], -e[:, 0]], axis=1) / length[:, None]
        vn = n + np.roll(n, 1, axis=0)  # bisector of the two edge normals at each vertex
        vn /= np.hypot(vn[:, 0], vn[:, 1])[:, None]
        object.__setattr__(self, "vertices", tuple((float(p), float(q)) for p, q in v))
        # derived arrays, not fields: equality and hashing stay those of the vertex tuple
        for name, arr in (("_a", a), ("_b", b), ("_e", e), ("_len2", length**2), ("_n", n),
                          ("_vn", vn)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @staticmethod
    def _check_simple(a: np.ndarray, b: np.ndarray, e: np.ndarray) -> None:
        """ValueError unless edges meet only at shared vertices, without folding back."""
        m = a.shape[0]
        e_next = np.roll(e, -1, axis=0)
        cross = e[:, 0] * e_next[:, 1] - e[:, 1] * e_next[:, 0]
        dot = np.sum(e * e_next, axis=1)
        if np.any((cross == 0) & (dot < 0)):
            raise ValueError("Polygon is degenerate (an edge folds back onto the next)")
        for i in range(m - 2):  # against the non-adjacent edges j > i + 1
            j = np.arange(i + 2, m if i > 0 else m - 1)
            if j.size and np.any(_segments_meet(a[i, 0], a[i, 1], b[i, 0], b[i, 1],
                                                a[j, 0], a[j, 1], b[j, 0], b[j, 1])):
                raise ValueError("Polygon is not simple (non-adjacent edges meet)")

    def project(self, x: np.ndarray, y: np.ndarray) -> Projection:
        x, y = _points(x, y)
        best = np.full(x.shape, np.inf)
        cx, cy = np.zeros_like(x), np.zeros_like(x)
        edge = np.zeros(x.shape, dtype=np.intp)
        t_best = np.zeros_like(x)
        inside = np.zeros(x.shape, dtype=bool)
        m = self._a.shape[0]
        for i in range(m):
            ax, ay = self._a[i]
            bx, by = self._b[i]
            ex, ey = self._e[i]
            t = np.clip(((x - ax) * ex + (y - ay) * ey) / self._len2[i], 0.0, 1.0)
            # t = 1 gives the end vertex exactly (ax + ex may differ from bx by rounding)
            px = np.where(t == 1.0, bx, ax + t * ex)
            py = np.where(t == 1.0, by, ay + t * ey)
            d2 = (x - px) ** 2 + (y - py) ** 2
            closer = d2 < best
            best = np.where(closer, d2, best)
            cx, cy = np.where(closer, px, cx), np.where(closer, py, cy)
            edge = np.where(closer, i, edge)
            t_best = np.where(closer, t, t_best)
            # crossing number of a ray towards +x; half-open in y so a vertex counts once
            straddles = (ay > y) != (by > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                x_cross = ax + (y - ay) * ex / ey
            inside ^= straddles & (x < x_cross)
        dist = np.hypot(x - cx, y - cy)
        sd = np.where(inside, -dist, dist)
        # nearest point inside an edge: that edge's normal; at a vertex: along x - v (the
        # gradient of sd), or the bisector of the edge normals for a point on the vertex
        nx, ny = self._n[edge, 0], self._n[edge, 1]
        at_vertex = (t_best == 0.0) | (t_best == 1.0)
        vertex = np.where(t_best == 1.0, (edge + 1) % m, edge)
        on_it = dist == 0.0
        safe_sd = np.where(on_it, 1.0, sd)
        vx = np.where(on_it, self._vn[vertex, 0], (x - cx) / safe_sd)
        vy = np.where(on_it, self._vn[vertex, 1], (y - cy) / safe_sd)
        return Projection(sd, cx, cy, np.where(at_vertex, vx, nx), np.where(at_vertex, vy, ny))


def _check_medium(medium, what: str) -> None:
    for name in ("rho0", "c0"):
        value = getattr(medium, name, None)
        if isinstance(value, bool) or not (isinstance(value, Real) and np.isfinite(value)
                                           and value > 0):
            raise ValueError(f"{what} medium needs a positive finite {name}, got {value!r}")


@dataclass(frozen=True)
class Obstacle:
    """A rigid, sound-hard body occupying ``shape``."""

    shape: Shape

    def __post_init__(self) -> None:
        if not isinstance(self.shape, Shape):
            raise TypeError(f"Obstacle shape must be a Shape, got {type(self.shape).__name__}")


@dataclass(frozen=True)
class MaterialRegion:
    """Fluid of its own ``medium`` (rho0, c0) filling ``shape``."""

    shape: Shape
    medium: Medium

    def __post_init__(self) -> None:
        if not isinstance(self.shape, Shape):
            raise TypeError("MaterialRegion shape must be a Shape, "
                            f"got {type(self.shape).__name__}")
        _check_medium(self.medium, "MaterialRegion")


@dataclass(frozen=True)
class Geometry:
    """Rigid obstacles and material regions of a problem; later regions win where they overlap."""

    obstacles: tuple[Obstacle, ...] = ()
    regions: tuple[MaterialRegion, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        object.__setattr__(self, "regions", tuple(self.regions))
        for o in self.obstacles:
            if not isinstance(o, Obstacle):
                raise TypeError(f"obstacles must be Obstacle instances, got {type(o).__name__}")
        for r in self.regions:
            if not isinstance(r, MaterialRegion):
                raise TypeError(f"regions must be MaterialRegion instances, got {type(r).__name__}")

    @property
    def is_empty(self) -> bool:
        """True when there are neither obstacles nor material regions."""
        return not (self.obstacles or self.regions)

    def in_solid(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Boolean mask of the points inside (or on) any obstacle."""
        x, y = _points(x, y)
        mask = np.zeros(x.shape, dtype=bool)
        for o in self.obstacles:
            mask |= o.shape.contains(x, y)
        return mask

    def fluid_mask(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Boolean mask of the points outside every obstacle."""
        return ~self.in_solid(x, y)

    def distance_to_solid(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Minimum signed distance to the obstacles (negative inside one), +inf if none."""
        x, y = _points(x, y)
        d = np.full(x.shape, np.inf)
        for o in self.obstacles:
            d = np.minimum(d, o.shape.signed_distance(x, y))
        return d

    def medium_at(self, x: np.ndarray, y: np.ndarray,
                  background: Medium) -> tuple[np.ndarray, np.ndarray]:
        """(rho0, c0) at the points: ``background`` outside all regions, else the last one's."""
        _check_medium(background, "background")
        x, y = _points(x, y)
        rho0 = np.full(x.shape, float(background.rho0))
        c0 = np.full(x.shape, float(background.c0))
        for r in self.regions:
            inside = r.shape.contains(x, y)
            rho0[inside] = r.medium.rho0
            c0[inside] = r.medium.c0
        return rho0, c0

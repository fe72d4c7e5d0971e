"""Rigid walls of SPH and CSPH: wall particles that complete the kernel support of the fluid
particles beside an obstacle [E35]-[E36] (docs/walls.md).

Two treatments (option ``sph_wall``), both appended after the fluid particles, never moved by
the rates, their fields set from the fluid before each rate that reads them:

``mirror`` [E35]: a ghost at the mirror image, across the tangent at the closest wall point, of
    every fluid particle within the kernel support (plus the list's skin) of the wall, with
    its rho', p' and mass, the normal velocity reversed and the tangential kept; ghosts follow
    their fluid particles. Exact for a planar wall: the ghosts are what the symmetric free
    problem (the pulse and its image) has there.
``dummy`` [E36]: fixed particles filling the solid to the support depth (Adami, Hu & Adams 2012,
    J. Comput. Phys. 231, 7057-7075), p' the Shepard-weighted mean of the fluid neighbours'
    (their eq. 27 without the gravity and wall-acceleration terms, zero here), velocity the
    same mean with its normal component reversed (free slip: the flow is inviscid). Works for
    any shape.
"""
from __future__ import annotations

import math

import numpy as np

from problems.geometry import Disc, Geometry, HalfPlane

from . import wall_ops
from .wall_layouts import Cloud

WALLS = ("dummy", "mirror")


def shape_rows(geometry: Geometry) -> np.ndarray:
    """The obstacles as the kernels' ``(kind, a, b, c, d)`` rows (see :mod:`.wall_ops`)."""
    rows = []
    for ob in geometry.obstacles:
        s = ob.shape
        if isinstance(s, HalfPlane):
            rows.append([wall_ops.HALF_PLANE, *s.point, *s.normal])
        elif isinstance(s, Disc):
            rows.append([wall_ops.DISC, *s.centre, s.radius, 0.0])
        else:
            raise ValueError(f"SPH walls support half-plane and disc obstacles, got "
                             f"{type(s).__name__}")
    return np.array(rows, dtype=float).reshape(-1, 5)


def mirror_sources(geometry: Geometry, x: np.ndarray, y: np.ndarray,
                   reach: float) -> tuple[np.ndarray, np.ndarray]:
    """(fluid index, obstacle index) of every ghost: one per fluid particle and obstacle whose
    wall is nearer than ``reach``."""
    src, of = [], []
    for i, ob in enumerate(geometry.obstacles):
        near = np.flatnonzero(ob.shape.signed_distance(x, y) < reach)
        src.append(near)
        of.append(np.full(near.size, i))
    if not src:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(src).astype(np.int64), np.concatenate(of).astype(np.int64)


class Walls:
    """The wall particles of one run: indices ``n_fluid ...`` of the particle arrays.

    ``mirror``: ``src`` (a fluid particle per ghost) and ``shape_of`` (its obstacle).
    ``dummy``: fixed positions ``x0, y0`` and the wall normals at their closest points.
    """

    def __init__(self, kind: str, geometry: Geometry, n_fluid: int, cloud: Cloud,
                 src: np.ndarray | None = None):
        if kind not in WALLS:
            raise ValueError(f"unknown --sph-wall {kind!r}; valid choices: {', '.join(WALLS)}")
        self.kind, self.n_fluid = kind, n_fluid
        self.shapes = shape_rows(geometry)
        self.shape_of = np.ascontiguousarray(cloud.shape_of, dtype=np.int64)
        self.idx = np.arange(n_fluid, n_fluid + cloud.x.size, dtype=np.int64)
        self.src = np.ascontiguousarray(src if src is not None else np.zeros(0), dtype=np.int64)
        self.x0, self.y0 = cloud.x.copy(), cloud.y.copy()
        nx, ny = np.zeros(cloud.x.size), np.zeros(cloud.x.size)
        for i, ob in enumerate(geometry.obstacles):
            sel = self.shape_of == i
            nx[sel], ny[sel] = ob.shape.outward_normal(cloud.x[sel], cloud.y[sel])
        self.normals = np.ascontiguousarray(np.column_stack([nx, ny]))

    @property
    def size(self) -> int:
        return int(self.idx.size)

    def place(self, x: np.ndarray, y: np.ndarray) -> None:
        """Wall positions after a drift: ghosts mirror their fluid particles, dummies return to
        their fixed places (the drift moved every particle)."""
        if self.kind == "mirror":
            wall_ops.mirror_positions(x, y, self.src, self.idx, self.shapes, self.shape_of)
        else:
            x[self.n_fluid:] = self.x0
            y[self.n_fluid:] = self.y0

    def mirror_matrices(self, x, y, L, use) -> None:
        """Ghost rows of the symmetric 2x2 correction matrices: ``R L_s R``, ``R = I - 2 n n``."""
        wall_ops.mirror_sym(x, y, L, use, self.src, self.idx, self.shapes, self.shape_of)

    def mirror_vectors(self, x, y, g) -> None:
        """Ghost rows of an (n, 2) vector field: their fluid particles' mirrored."""
        wall_ops.mirror_rows(x, y, g, self.src, self.idx, self.shapes, self.shape_of)

    def density(self, x, y, rho, nl, kid: int, h: float) -> None:
        """rho' (so p') of the wall particles from the fluid's, before a momentum rate."""
        if self.kind == "mirror":
            wall_ops.mirror_density(rho, self.src, self.idx)
        else:
            wall_ops.dummy_fields(x, y, rho, rho, rho, nl.offsets, nl.nbrs, self.n_fluid,
                                  self.idx, self.normals, kid, h, True)

    def velocity(self, x, y, u, v, nl, kid: int, h: float) -> None:
        """Velocities of the wall particles from the fluid's, before a continuity rate."""
        if self.kind == "mirror":
            wall_ops.mirror_velocity(x, y, u, v, self.src, self.idx, self.shapes, self.shape_of)
        else:
            wall_ops.dummy_fields(x, y, u, u, v, nl.offsets, nl.nbrs, self.n_fluid, self.idx,
                                  self.normals, kid, h, False)


def lattice_kernel_sum(kernel, h: float, dx: float) -> float:
    """``sum_s W(|s|)`` over the regular lattice vectors (self included): what
    :func:`wall_ops.kernel_sums` gives on the regular lattice."""
    n = int(math.ceil(kernel.support * h / dx)) + 1
    i = np.arange(-n, n + 1) * dx
    sx, sy = np.meshgrid(i, i, indexing="ij")
    return float(np.sum(kernel.w(np.hypot(sx, sy).ravel(), h)))

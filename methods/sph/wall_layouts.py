"""Particle layouts beside rigid obstacles [E37]: the lattice with the solid cut out (regular or
perturbed, never into the solid) and the body-fitted layout (layers parallel to the wall,
blended into the lattice), with the wall layers a dummy-particle wall uses."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from problems.base import Domain
from problems.geometry import Disc, Geometry, HalfPlane, Shape

from ..layouts import perturb, regular_lattice

#: fluid layers of the body-fitted layout, parallel to the wall, before the lattice takes over
FITTED_LAYERS = 4


@dataclass(frozen=True)
class Cloud:
    """Particle positions with their volumes and, for wall particles, their obstacle index."""

    x: np.ndarray
    y: np.ndarray
    vol: np.ndarray
    shape_of: np.ndarray  # obstacle of each particle (-1 for none)

    @staticmethod
    def join(*clouds: Cloud) -> Cloud:
        return Cloud(*(np.concatenate([getattr(c, f) for c in clouds])
                       for f in ("x", "y", "vol", "shape_of")))

    def take(self, keep: np.ndarray) -> Cloud:
        return Cloud(self.x[keep], self.y[keep], self.vol[keep], self.shape_of[keep])


def _in_domain(domain: Domain, x: np.ndarray, y: np.ndarray, dx: float) -> np.ndarray:
    eps = 1e-9 * dx
    return ((x >= domain.xmin - eps) & (x <= domain.xmax + eps)
            & (y >= domain.ymin - eps) & (y <= domain.ymax + eps))


def cut_lattice(domain: Domain, geometry: Geometry, dx: float,
                keep_boundary: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The problem's lattice without the points in a solid, and the mask of the kept points
    that lie on a wall (within 1e-9 dx). Points on a wall are solid unless ``keep_boundary``:
    a mirror wall keeps them, with half their volume, because their ghost coincides with them
    and the two together are the symmetric problem's particle on the symmetry line (cutting
    them would leave a gap of two spacings between the last row and its ghosts)."""
    x, y = regular_lattice(domain, dx)
    sd = geometry.distance_to_solid(x, y)
    on = (np.abs(sd) <= 1e-9 * dx) & keep_boundary
    keep = (sd > 0) | on
    return x[keep], y[keep], on[keep]


def perturb_in_fluid(x: np.ndarray, y: np.ndarray, movable: np.ndarray, delta: float, dx: float,
                     seed: int, geometry: Geometry,
                     pinned: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """[E23]'s perturbation; a point it would push into a solid is reflected back across the
    wall (the tangent at its closest point), and one still in a solid after that (a corner of
    two obstacles) keeps its lattice position."""
    px, py = perturb(x, y, movable, delta, dx, seed)
    if pinned is not None:  # points on a mirror wall stay there (:func:`cut_lattice`)
        px[pinned], py[pinned] = x[pinned], y[pinned]
    for ob in geometry.obstacles:
        inside = ob.shape.contains(px, py)
        if inside.any():
            mx, my = ob.shape.mirror(px[inside], py[inside])
            px[inside], py[inside] = mx, my
    bad = geometry.in_solid(px, py)
    px[bad], py[bad] = x[bad], y[bad]
    return px, py


def _layers(shape: Shape, domain: Domain, dx: float, depths: np.ndarray,
            index: int) -> Cloud:
    """Particles on curves parallel to the boundary of ``shape`` at the signed distances
    ``depths`` (positive: in the fluid), spacing closest to dx along each curve, each with the
    exact area it stands for (dx times its arc spacing)."""
    xs, ys, vs = [], [], []
    if isinstance(shape, HalfPlane):
        (px, py), (nx, ny) = shape.point, shape.normal
        tx, ty = -ny, nx
        corners = np.array([[domain.xmin, domain.ymin], [domain.xmin, domain.ymax],
                            [domain.xmax, domain.ymin], [domain.xmax, domain.ymax]])
        s = (corners[:, 0] - px) * tx + (corners[:, 1] - py) * ty
        j = np.arange(math.floor(s.min() / dx) - 1, math.ceil(s.max() / dx) + 2) * dx
        for dep in depths:
            xs.append(px + j * tx + dep * nx)
            ys.append(py + j * ty + dep * ny)
            vs.append(np.full(j.size, dx * dx))
    elif isinstance(shape, Disc):
        (cx, cy), a = shape.centre, shape.radius
        for k, dep in enumerate(depths):
            r = a + dep
            if r <= 0.5 * dx:
                continue
            m = max(int(round(2 * math.pi * r / dx)), 1)
            th = 2 * math.pi * (np.arange(m) + 0.5 * (k % 2)) / m  # alternate rings staggered
            xs.append(cx + r * np.cos(th))
            ys.append(cy + r * np.sin(th))
            vs.append(np.full(m, 2 * math.pi * r * dx / m))
    else:
        raise ValueError(f"the body-fitted layout needs half-plane or disc obstacles, got "
                         f"{type(shape).__name__}")
    if not xs:
        return Cloud(np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0, np.int64))
    x, y, v = np.concatenate(xs), np.concatenate(ys), np.concatenate(vs)
    keep = _in_domain(domain, x, y, dx)
    return Cloud(x[keep], y[keep], v[keep], np.full(int(keep.sum()), index, np.int64))


def fitted(domain: Domain, geometry: Geometry, dx: float, n_layers: int = FITTED_LAYERS,
           on_wall: bool = False) -> tuple[Cloud, np.ndarray]:
    """Body-fitted fluid: ``n_layers`` layers parallel to each wall, then the lattice points
    beyond them. The layers lie at distances ``(k + 1/2) dx`` (k = 0 ... n_layers - 1) and the
    lattice starts at ``n_layers dx``; with ``on_wall`` (a method whose nodes carry the wall) the
    first layer is on the wall, the layers lie at ``k dx`` and the lattice starts at
    ``(n_layers - 1/2) dx``. Either way each layer stands for a strip of width dx and the
    lattice for what lies beyond, so that the volumes tile the fluid on average, and where the
    lattice is parallel to a wall on a lattice line the layers continue it. Returns the cloud
    (layer volumes exact, half of it on the wall; lattice volumes dx^2) and the mask of its
    blend band (the particles within one layer spacing of the junction), whose volumes
    :func:`blend_volumes` replaces."""
    first = 0.0 if on_wall else 0.5
    junction = (n_layers - 0.5 + first) * dx
    x, y = regular_lattice(domain, dx)
    far = geometry.distance_to_solid(x, y) >= junction
    clouds = [Cloud(x[far], y[far], np.full(int(far.sum()), dx * dx), np.full(int(far.sum()), -1))]
    depths = (np.arange(n_layers) + first) * dx
    for i, ob in enumerate(geometry.obstacles):
        layer = _layers(ob.shape, domain, dx, depths, i)
        # a layer of one obstacle inside another, or too near another's wall, is dropped
        others = [o for j, o in enumerate(geometry.obstacles) if j != i]
        d = (np.min([o.shape.signed_distance(layer.x, layer.y) for o in others], axis=0)
             if others else np.full(layer.x.size, np.inf))
        keep = d >= 0.5 * dx - 1e-9 * dx
        if on_wall:  # the wall's own layer stands for the half strip on the fluid side
            wall = np.abs(ob.shape.signed_distance(layer.x, layer.y)) <= 1e-9 * dx
            layer = Cloud(layer.x, layer.y, np.where(wall, 0.5, 1.0) * layer.vol, layer.shape_of)
        clouds.append(layer.take(keep))
    cloud = Cloud.join(*clouds)
    d = geometry.distance_to_solid(cloud.x, cloud.y)
    band = np.abs(d - junction) <= 1.0 * dx + 1e-9 * dx
    return cloud, band


def wall_layers(domain: Domain, geometry: Geometry, dx: float, depth: float,
                fitted_layout: bool) -> Cloud:
    """Fixed wall particles filling each solid to ``depth`` below its boundary: the lattice
    points there (cut layouts) or layers at ``-(k + 1/2) dx`` (the body-fitted layout, the
    mirror images of its fluid layers)."""
    if fitted_layout:
        depths = -(np.arange(int(math.ceil(depth / dx - 0.5)) + 1) + 0.5) * dx
        depths = depths[-depths < depth + 0.5 * dx]
        return Cloud.join(*[_layers(ob.shape, domain, dx, depths, i)
                            for i, ob in enumerate(geometry.obstacles)]) \
            if geometry.obstacles else Cloud(*(np.zeros(0),) * 3, np.zeros(0, np.int64))
    x, y = regular_lattice(domain, dx)
    parts = []
    for i, ob in enumerate(geometry.obstacles):
        sd = ob.shape.signed_distance(x, y)
        keep = (sd <= 0) & (sd > -depth)
        parts.append(Cloud(x[keep], y[keep], np.full(int(keep.sum()), dx * dx),
                           np.full(int(keep.sum()), i, np.int64)))
    cloud = Cloud.join(*parts) if parts else Cloud(*(np.zeros(0),) * 3, np.zeros(0, np.int64))
    # a lattice point in two solids' bands is kept once
    _, first = np.unique(np.round(np.column_stack([cloud.x, cloud.y]) / dx).astype(np.int64),
                         axis=0, return_index=True)
    return cloud.take(np.sort(first))

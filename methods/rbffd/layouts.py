"""Node layouts of ``rbffd`` beside walls of any shape [E72]: the particle methods' cut and
perturbed lattices (:mod:`methods.sph.wall_layouts`) with nodes added on the walls."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from problems.base import Domain
from problems.geometry import Geometry

from ..sph.wall_layouts import Cloud, _layers

#: a lattice with nodes added on its walls drops its points nearer to a wall than this many
#: dx: a point a few hundredths of dx off the wall, between two wall nodes, made the small
#: cloud's step grow by 4e-3 (docs/rbffd.md, [E72])
WALL_GAP = 0.5


def add_wall_nodes(domain: Domain, geometry: Geometry, dx: float, x: np.ndarray,
                   y: np.ndarray, vol: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The points (x, y) of a cut or perturbed lattice with nodes added on each wall (the
    body-fitted layout's wall layer: arc spacing closest to dx, the half strip on the fluid
    side as volume), and its points within ``WALL_GAP`` dx of a wall or dx/2 of a wall node
    dropped. Returns x, y, vol and the mask of the wall nodes."""
    walls = [_layers(ob.shape, domain, dx, np.zeros(1), i)
             for i, ob in enumerate(geometry.obstacles)]
    on = np.zeros(x.size, bool)
    if not walls:
        return x, y, vol, on
    w = Cloud.join(*walls)
    # a wall node inside another obstacle, or within dx/2 of its wall, is dropped
    inner = geometry.distance_to_solid(w.x, w.y) < -1e-9 * dx
    for i, ob in enumerate(geometry.obstacles):
        mine = w.shape_of == i
        others = [o for j, o in enumerate(geometry.obstacles) if j != i]
        if others and mine.any():
            d = np.min([o.shape.signed_distance(w.x[mine], w.y[mine]) for o in others], axis=0)
            inner[mine] |= d < 0.5 * dx - 1e-9 * dx
    w = w.take(~inner)
    gap = cKDTree(np.column_stack([w.x, w.y])).query(np.column_stack([x, y]),
                                                     distance_upper_bound=0.5 * dx)[0]
    near_wall = geometry.distance_to_solid(x, y) < WALL_GAP * dx
    far = (gap >= 0.5 * dx) & ~near_wall  # the wall's nodes are its own ring's only
    return (np.concatenate([x[far], w.x]), np.concatenate([y[far], w.y]),
            np.concatenate([vol[far], 0.5 * w.vol]),
            np.concatenate([on[far], np.ones(w.x.size, bool)]))

"""Field captures: arrays a study keeps beyond the error norms, stored beside the record."""
from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from methods import Discretisation


def capture_snapshot(problem, disc: Discretisation, fields: dict) -> dict[str, np.ndarray]:
    """rho' on the lattice (every ``stride``-th point, float32) and full-resolution profiles
    of rho', p', u along the row of points nearest y = 0, at each output time."""
    out: dict[str, np.ndarray] = {}
    for i, t in enumerate(sorted(fields)):
        f = fields[t]
        out[f"t_{i}"] = np.array([f.t, f.step])
        s = f.rho
        spacing = disc.dx  # points sit near a lattice of this spacing (regular layouts)
        ix = np.round((s.x - s.x.min()) / spacing).astype(np.int64)
        iy = np.round((s.y - s.y.min()) / spacing).astype(np.int64)
        grid = np.full((iy.max() + 1, ix.max() + 1), np.nan)
        grid[iy, ix] = s.values
        stride = max(1, int(math.ceil(max(grid.shape) / 300)))
        out[f"map_{i}"] = grid[::stride, ::stride].astype(np.float32)
        out[f"map_axes_{i}"] = np.array([s.x.min(), s.y.min(), spacing * stride])
        for name in ("rho", "p", "u"):
            smp = getattr(f, name)
            row = np.abs(smp.y) <= np.min(np.abs(smp.y)) + 1e-9
            order = np.argsort(smp.x[row])
            out[f"{name}_x_{i}"] = smp.x[row][order]
            out[f"{name}_y_{i}"] = smp.y[row][order]
            out[f"{name}_{i}"] = smp.values[row][order]
    return out


def capture_wall_error(problem, disc: Discretisation, fields: dict) -> dict[str, np.ndarray]:
    """p' and its error at the last output time at the fluid points within 4 m of an obstacle
    and 5 m of the point of the wall nearest the origin (where the pulse reflects), float32."""
    f = fields[max(fields)]
    s = f.p
    geo = problem.geometry
    sd = geo.distance_to_solid(s.x, s.y)
    near = (sd > 0) & (sd < 4.0)  # fluid points only (FDTD returns the solid's cells too)
    ob = geo.obstacles[0].shape
    cx, cy = ob.closest_point(np.zeros(1), np.zeros(1))
    near &= np.hypot(s.x - cx[0], s.y - cy[0]) < 5.0
    exact = problem.exact(s.x[near], s.y[near], s.t).p
    return {"t": np.array([f.t, f.step]), "x": s.x[near].astype(np.float32),
            "y": s.y[near].astype(np.float32), "p": s.values[near].astype(np.float32),
            "err": (s.values[near] - exact).astype(np.float32)}


def capture_pressure_grid(problem, disc: Discretisation, fields: dict) -> dict[str, np.ndarray]:
    """p' at each output time averaged over the squares of side dx of the lattice ``i*dx``
    (any layout; NaN where no fluid point falls, e.g. in an obstacle), float32: maps that
    compare layouts and methods cell by cell."""
    out: dict[str, np.ndarray] = {}
    d = problem.domain
    xs, ys = d.lattice(disc.dx)
    for i, t in enumerate(sorted(fields)):
        f = fields[t]
        s = f.p
        keep = problem.geometry.fluid_mask(s.x, s.y)  # FDTD returns the solid's cells too
        ix = np.clip(np.round((s.x[keep] - xs[0]) / disc.dx).astype(np.int64), 0, xs.size - 1)
        iy = np.clip(np.round((s.y[keep] - ys[0]) / disc.dx).astype(np.int64), 0, ys.size - 1)
        flat = iy * xs.size + ix
        total = np.bincount(flat, weights=s.values[keep], minlength=xs.size * ys.size)
        count = np.bincount(flat, minlength=xs.size * ys.size)
        with np.errstate(invalid="ignore"):
            grid = (total / count).reshape(ys.size, xs.size)
        out[f"t_{i}"] = np.array([f.t, f.step])
        out[f"map_{i}"] = grid.astype(np.float32)
        out[f"map_axes_{i}"] = np.array([xs[0], ys[0], disc.dx])
    return out


def capture_interface(problem, disc: Discretisation, fields: dict) -> dict[str, np.ndarray]:
    """At each output time over the error region, on the medium-1 (xi < 0) and medium-2
    (xi >= 0) sides of a planar interface (``problem.xi``, ``problem.in_medium2``): the signed
    extremum of p' and its p'^2-weighted mean position xi (computed and exact at the same
    points), and the largest |p' - p'_exact| within two smoothing lengths of the interface
    where every exact copy is below 2^-9 A (the spurious interface pressure: none of the
    pulses is there; NaN while one is);
    and p' along xi near the line through the origin (|sigma| < dx), computed and exact.
    The medium-1 side keeps only the points the incident copy has left (below 2^-9 A, its
    support's edge): the reflected pulse alone, also at oblique incidence, where the incident
    pulse is still in medium 1 along the interface when the reflected one is clear of it."""
    out: dict[str, np.ndarray] = {}
    band = 2.0 * max(disc.h, disc.dx)
    for i, t in enumerate(sorted(fields)):
        s = fields[t].p
        keep = problem.error_region(s.x, s.y, s.t)
        x, y, p = s.x[keep], s.y[keep], s.values[keep]
        e = problem.exact(x, y, s.t).p
        xi = problem.xi(x, y)
        two = problem.in_medium2(x, y)
        quiet = 2.0**-9 * abs(problem.amplitude)
        cp = problem.copies(x, y, s.t)
        left = np.abs(cp["incident"]) < quiet
        rows = []
        for side in (~two & left, two):
            for f in (p, e):
                if side.any():
                    k = np.argmax(np.abs(f[side]))
                    w = f[side] ** 2
                    rows.append([f[side][k], float(np.sum(w * xi[side]) / np.sum(w))])
                else:
                    rows.append([np.nan, np.nan])
        near = (np.abs(xi) < band) & (np.max(np.abs(np.stack(list(cp.values()))), axis=0) < quiet)
        spurious = float(np.max(np.abs(p[near] - e[near]))) if near.any() else np.nan
        out[f"t_{i}"] = np.array([fields[t].t, fields[t].step])
        # rows: medium 1 computed, medium 1 exact, medium 2 computed, medium 2 exact
        out[f"peaks_{i}"] = np.array(rows)
        out[f"interface_error_{i}"] = np.array([spurious])
        nx, ny = problem.normal
        sigma = -s.x * ny + s.y * nx
        line = np.abs(sigma) < 0.5 * disc.dx + 1e-9
        order = np.argsort(problem.xi(s.x[line], s.y[line]))
        lx, ly = s.x[line][order], s.y[line][order]
        out[f"line_xi_{i}"] = problem.xi(lx, ly)
        out[f"line_p_{i}"] = s.values[line][order]
        out[f"line_exact_{i}"] = problem.exact(lx, ly, s.t).p
    return out


CAPTURES: dict[str, Callable] = {"snapshot": capture_snapshot, "wall_error": capture_wall_error,
                                 "pressure_grid": capture_pressure_grid,
                                 "interface": capture_interface}

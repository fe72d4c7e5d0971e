"""Figures of single runs (``harness run``), drawn with the suite's style (:mod:`.style`)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from methods import Fields
from problems import Problem

from .style import DIVERGING, field_extent, pyplot, save


def profile_along_y(problem: Problem, fields: dict[str, Fields], y0: float, path: Path,
                    formats=("png",)) -> list[Path]:
    """p' along the line y = y0 for each method (points within half a spacing), and the exact."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    t = None
    for name, f in fields.items():
        s = f.p
        spacing = np.sqrt((np.ptp(s.x) * np.ptp(s.y)) / s.x.size)
        m = np.abs(s.y - y0) < 0.5 * spacing
        order = np.argsort(s.x[m])
        ax.plot(s.x[m][order], s.values[m][order], ".-", ms=3, lw=0.8, label=name)
        t = s.t
    d = problem.domain
    xs = np.linspace(d.xmin, d.xmax, 4001)
    ax.plot(xs, problem.exact(xs, np.full_like(xs, y0), t).p, "k-", lw=1.0, label="exact")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("p' (Pa)")
    ax.set_title(f"{problem.name}: p' along y = {y0:g} at t = {t:.4g} s")
    ax.legend()
    return save(fig, path, formats)


def probe_histories(problem: Problem, histories: dict[str, dict], path: Path,
                    formats=("png",)) -> list[Path]:
    """p' against c0 t at each probe: every method's recorded history and the exact one
    (``histories[method]``: the arrays of :func:`harness.analysis.norms.probe_errors`)."""
    plt = pyplot()
    names = list(problem.probes)
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.6 * len(names)), squeeze=False,
                             sharex=True)
    c0 = problem.medium.c0
    for k, (ax, name) in enumerate(zip(axes[:, 0], names)):
        exact_drawn = False
        for method, h in histories.items():
            tau = c0 * h["probe_t"]
            if not exact_drawn:
                ax.plot(tau, h["probe_exact"][k], "k-", lw=1.2, label="exact")
                exact_drawn = True
            ax.plot(tau, h["probe_p"][k], "--", lw=1.0, label=method)
        px, py = problem.probes[name]
        ax.set_ylabel(f"p' at {name}")
        ax.set_title(f"{name} = ({px:.3g}, {py:.3g}) m", fontsize=9)
    axes[-1, 0].set_xlabel("c0 t (m)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{problem.name}: pressure histories at the probes")
    return save(fig, path, formats)


def pressure_maps(problem: Problem, fields: dict[str, Fields], path: Path,
                  formats=("png",)) -> list[Path]:
    """One row per method: its p', the exact p' at the same points and time (one colour scale
    for both), and the error p' - p'_exact (its own symmetric scale); every map cropped to where
    the field is."""
    plt = pyplot()
    rows = list(fields.items())
    exact = {name: problem.exact(f.p.x, f.p.y, f.p.t).p for name, f in rows}
    vmax = max(max(float(np.max(np.abs(f.p.values))), float(np.max(np.abs(exact[n]))))
               for n, f in rows) or 1.0
    fig, axes = plt.subplots(len(rows), 3, figsize=(12.5, 3.9 * len(rows)), squeeze=False,
                             constrained_layout=True)
    for r, (name, f) in enumerate(rows):
        s, e = f.p, exact[name]
        fluid = ~problem.geometry.in_solid(s.x, s.y)  # a grid's cells inside a wall hold no p'
        x, y, e = s.x[fluid], s.y[fluid], e[fluid]
        box = field_extent(x, y, e if np.any(e) else s.values[fluid])
        err = s.values[fluid] - e
        emax = float(np.max(np.abs(err))) if err.size else 1.0
        size = _marker_size(x, y, box)
        for c, (vals, title, lim, label) in enumerate((
                (s.values[fluid], f"{name}: p'", vmax, "p' (Pa)"),
                (e, "exact p'", vmax, "p' (Pa)"),
                (err, f"{name}: p' - p'_exact", emax or 1.0, "error (Pa)"))):
            ax = axes[r, c]
            im = ax.scatter(x, y, c=vals, s=size, marker="s", cmap=DIVERGING, vmin=-lim,
                            vmax=lim, rasterized=True, linewidths=0)
            draw_geometry(ax, problem, box)
            ax.set_xlim(box[0], box[1])
            ax.set_ylim(box[2], box[3])
            ax.set_aspect("equal")
            ax.set_title(f"{title}, t = {s.t:.4g} s")
            ax.set_xlabel("x (m)")
            if c == 0:
                ax.set_ylabel("y (m)")
            fig.colorbar(im, ax=ax, label=label, shrink=0.85)
    return save(fig, path, formats)


def draw_geometry(ax, problem: Problem, box: tuple[float, float, float, float],
                  n: int = 400) -> None:
    """Solids filled grey and material interfaces drawn as black lines over a map's box (from
    the shapes' signed distances on an n x n grid, so any shape draws the same way)."""
    g = problem.geometry
    if g.is_empty:
        return
    X, Y = np.meshgrid(np.linspace(box[0], box[1], n), np.linspace(box[2], box[3], n))
    if g.obstacles:
        solid = g.in_solid(X.ravel(), Y.ravel()).reshape(X.shape)
        if solid.any():
            ax.contourf(X, Y, solid.astype(float), levels=[0.5, 1.5], colors=["0.6"], zorder=3)
    for reg in g.regions:
        d = reg.shape.signed_distance(X.ravel(), Y.ravel()).reshape(X.shape)
        if d.min() < 0 < d.max():
            ax.contour(X, Y, d, levels=[0.0], colors="k", linewidths=0.8, zorder=3)


def _marker_size(x: np.ndarray, y: np.ndarray, box: tuple[float, float, float, float]) -> float:
    """Marker area (pt^2) that about tiles the cropped box with the points inside it."""
    inside = (x >= box[0]) & (x <= box[1]) & (y >= box[2]) & (y <= box[3])
    n = max(int(np.sum(inside)), 1)
    return float(np.clip(5e4 / n, 0.05, 40.0))

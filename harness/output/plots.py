"""Figures of single runs (matplotlib imported lazily, Agg backend)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from methods import Fields
from problems import Problem


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "sph-acoustics-bench"  # stable SVG ids
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: Path, formats=("png",)) -> list[Path]:
    out = []
    for ext in formats:
        p = Path(path).with_suffix("." + ext)
        p.parent.mkdir(parents=True, exist_ok=True)
        # no creation date in the file: the same data give the same bytes
        meta = {"Date": None} if ext in ("svg", "pdf") else {}
        fig.savefig(p, dpi=130, bbox_inches="tight", metadata=meta)
        out.append(p)
    _pyplot().close(fig)
    return out


def profile_along_y(problem: Problem, fields: dict[str, Fields], y0: float, path: Path,
                    formats=("png",)) -> list[Path]:
    """p' along the line y = y0 for each method (points within half a spacing), and the exact."""
    plt = _pyplot()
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


def pressure_maps(problem: Problem, fields: dict[str, Fields], path: Path,
                  formats=("png",)) -> list[Path]:
    """2D maps of p' for each method, on a common colour scale."""
    plt = _pyplot()
    n = len(fields)
    fig, axes = plt.subplots(1, n, figsize=(5 * n, 4.4), squeeze=False)
    vmax = max(float(np.max(np.abs(f.p.values))) for f in fields.values()) or 1.0
    d = problem.domain
    aspect = (d.ymax - d.ymin) / (d.xmax - d.xmin)
    for ax, (name, f) in zip(axes[0], fields.items()):
        s = f.p
        size = max(0.05, 2e5 / s.x.size * aspect)
        im = ax.scatter(s.x, s.y, c=s.values, s=size, marker="s", cmap="RdBu_r", vmin=-vmax,
                        vmax=vmax, rasterized=True, linewidths=0)
        ax.set_aspect("equal")
        ax.set_title(f"{name}, t = {s.t:.4g} s")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    fig.colorbar(im, ax=axes[0].tolist(), label="p' (Pa)")
    return save(fig, path, formats)

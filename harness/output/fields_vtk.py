"""Fields of a run as files ParaView opens (``harness run --save-fields DIR``; extra ``vtk``).

Per method, one ``.vtu`` per output time and a ``.pvd`` collection over time:
- particle methods: a point cloud (one VTK vertex per particle) with point data p', rho', u, v,
  the exact fields at the particles and the errors (value - exact);
- grid methods: the cells as quads with cell data; p' and rho' are at the cell centres at t_n,
  u and v (staggered on the faces at t_n - dt/2) are averaged to the centres and compared with
  the exact velocity there at t_n - dt/2.
The files are written with meshio (the optional extra ``vtk``).
"""
from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from methods import Fields, Samples
from problems import Problem
from problems.exceptions import UsageError

EXTRA = "vtk"


def require_meshio():
    """meshio, or a UsageError naming the extra that installs it."""
    try:
        import meshio
    except ImportError:
        raise UsageError(f"--save-fields needs the optional extra '{EXTRA}' (meshio): "
                         f"pip install 'sph-acoustics-bench[{EXTRA}]'") from None
    return meshio


def save_fields(out: Path, problem: Problem, method: str, family: str,
                fields: dict[float, Fields]) -> list[Path]:
    """Write ``<method>_<k>.vtu`` for each output time and ``<method>.pvd``; return the paths."""
    meshio = require_meshio()
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for k, t in enumerate(sorted(fields)):
        f = fields[t]
        mesh = _points(meshio, problem, f) if family == "particle" else _cells(meshio, problem, f)
        path = out / f"{method}_{k:04d}.vtu"
        meshio.write(path, mesh)
        files.append((f.t, path))
    pvd = out / f"{method}.pvd"
    rows = "\n".join(f'    <DataSet timestep={quoteattr(repr(t))} part="0" '
                     f'file={quoteattr(p.name)}/>' for t, p in files)
    pvd.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                   f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")
    return [p for _, p in files] + [pvd]


def _with_exact(data: dict[str, np.ndarray], exact: dict[str, np.ndarray]) -> dict:
    out = dict(data)
    for k, v in exact.items():
        out[f"{k}_exact"] = v
        out[f"{k}_error"] = data[k] - v
    return out


def _points(meshio, problem: Problem, f: Fields):
    x, y = f.p.x, f.p.y
    e = problem.exact(x, y, f.t)
    data = {"p": f.p.values, "rho": f.rho.values, "u": f.u.values, "v": f.v.values}
    exact = {"p": e.p, "rho": e.rho, "u": e.u, "v": e.v}
    pts = np.column_stack([x, y, np.zeros_like(x)])
    return meshio.Mesh(pts, [("vertex", np.arange(x.size).reshape(-1, 1))],
                       point_data=_with_exact(data, exact))


def _grid(s: Samples) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A staggered field's values as an (nx, ny) array over its sorted unique coordinates."""
    xs, ys = np.unique(s.x), np.unique(s.y)
    order = np.lexsort((s.y, s.x))
    return xs, ys, s.values[order].reshape(xs.size, ys.size)


def _cells(meshio, problem: Problem, f: Fields):
    xc, yc, p = _grid(f.p)
    _, _, rho = _grid(f.rho)
    _, _, u = _grid(f.u)
    _, _, v = _grid(f.v)
    uc, vc = 0.5 * (u[:-1, :] + u[1:, :]), 0.5 * (v[:, :-1] + v[:, 1:])
    dx = xc[1] - xc[0] if xc.size > 1 else 1.0
    dy = yc[1] - yc[0] if yc.size > 1 else dx
    nx, ny = xc.size, yc.size
    gx, gy = np.meshgrid(np.r_[xc - 0.5 * dx, xc[-1] + 0.5 * dx],
                         np.r_[yc - 0.5 * dy, yc[-1] + 0.5 * dy], indexing="ij")
    nodes = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    n0 = (i * (ny + 1) + j).ravel()
    quads = np.column_stack([n0, n0 + ny + 1, n0 + ny + 2, n0 + 1])
    cx, cy = np.meshgrid(xc, yc, indexing="ij")
    cx, cy = cx.ravel(), cy.ravel()
    e, eu = problem.exact(cx, cy, f.p.t), problem.exact(cx, cy, f.u.t)
    data = {"p": p.ravel(), "rho": rho.ravel(), "u": uc.ravel(), "v": vc.ravel()}
    exact = {"p": e.p, "rho": e.rho, "u": eu.u, "v": eu.v}
    return meshio.Mesh(nodes, [("quad", quads)],
                       cell_data={k: [a] for k, a in _with_exact(data, exact).items()})

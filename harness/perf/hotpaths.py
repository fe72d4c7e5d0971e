"""The hot paths, each as a ready-to-call workload with its unit of work.

One definition serves the pytest-benchmark suite (``tests/perf/test_bench.py``), the CI regression
guard (:mod:`harness.perf.guard`) and ``harness bench`` (:mod:`harness.perf.bench`), so the three
always time the same code. Builders allocate and warm the JIT; the returned callable does only
the timed work and allocates nothing of its own.
"""
from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from methods import get_method, resolve_discretisation
from methods.sph import ops as sph_ops
from methods.fdtd import ops4
from methods.fdtd.ops import yee_steps
from methods.rbffd import ops as rbffd_ops
from methods.layouts import perturb, regular_lattice
from methods.sph.neighbours import build_csr, cell_order
from problems import Domain, GaussianPulse

from .bench_ops import ref_cell_scan, ref_gather, ref_stencil, stream_copy
from .bench_ops import sph_rhs_roofline as sph_rhs_roofline_op


def medians(runs: dict[str, Callable[[], object]], rounds: int) -> dict[str, float]:
    """Median seconds of each callable, the callables alternating round by round."""
    ts: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(rounds):
        for k, f in runs.items():
            t = time.perf_counter()
            f()
            ts[k].append(time.perf_counter() - t)
    return {k: statistics.median(v) for k, v in ts.items()}


@dataclass
class Workload:
    """``run()`` does ``work`` units of ``unit`` (cell-updates, pair-visits, points, ...)."""

    name: str
    run: Callable[[], object]
    work: float
    unit: str


def _grid_fields(n: int) -> tuple:
    """A random p' on an n x n float64 grid, zero faces, and the update coefficients at
    Courant number 0.5 (c0 340, rho0 1.2, dx 0.01)."""
    p = np.random.default_rng(0).standard_normal((n, n))
    u, v = np.zeros((n + 1, n)), np.zeros((n, n + 1))
    c0, rho0, dx = 340.0, 1.2, 0.01
    dt = 0.5 * dx / c0
    return p, u, v, dt / (rho0 * dx), rho0 * c0**2 * dt / dx, np.zeros(0, np.int64)


def copy_stream(mib: int = 512) -> Workload:
    """A STREAM copy of ``mib`` MiB of float64 (16 bytes moved an element: one read, one
    write), the bandwidth every roofline fraction divides by. Work: bytes."""
    a = np.random.default_rng(0).random(mib * 2**20 // 8)
    b = np.empty_like(a)
    stream_copy(a, b)
    return Workload("copy", lambda: stream_copy(a, b), 16.0 * a.size, "bytes")


def fdtd_grid(n: int = 2000, steps: int = 10) -> Workload:
    """``steps`` Yee steps [E17]-[E18] on an n x n float64 grid at Courant number 0.5."""
    p, u, v, cu, cp, none = _grid_fields(n)
    yee_steps(p, u, v, cu, cp, 1, none, none)
    return Workload("fdtd_step", lambda: yee_steps(p, u, v, cu, cp, steps, none, none),
                    float(n * n * steps), "cell-updates")


def fdtd4_grid(n: int = 2000, steps: int = 10) -> Workload:
    """``steps`` leap-frog steps of the staggered (2,4) scheme [E64]-[E65] on the same grid
    (the solver's own kernel and masks: (2,2) at the two outer cells)."""
    p, u, v, cu, cp, none = _grid_fields(n)
    i = np.arange(n)
    m = ((i >= 2) & (i <= n - 3)) * 1.0
    f, c = ops4.face_taps(m), ops4.cell_taps(m)
    work = (np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)))  # leap-frog: unused
    ops4.steps4(p, u, v, cu, cp, f, f, c, c, 1, none, none, False, *work)
    return Workload("fdtd4_step", lambda: ops4.steps4(p, u, v, cu, cp, f, f, c, c, steps, none,
                                                      none, False, *work),
                    float(n * n * steps), "cell-updates")


@dataclass
class Particles:
    """A cell-ordered regular lattice with its CSR list and small random fields."""

    x: np.ndarray
    y: np.ndarray
    offsets: np.ndarray
    nbrs: np.ndarray
    h: float
    radius: float


def particles(side: int = 500, h_ratio: float = 1.44, skin: float = 0.05,
              delta: float = 0.0, seed: int = 0) -> Particles:
    """``side**2`` particles at dx = 1 (250k for the default), h = h_ratio; ``delta > 0``
    perturbs every particle by up to ``delta`` dx (the solvers' perturbed layout)."""
    h = h_ratio
    x, y = regular_lattice(Domain(0, side - 1, 0, side - 1), 1.0)
    if delta:
        x, y = perturb(x, y, np.ones(x.size, bool), delta, 1.0, seed)
    o = cell_order(x, y, 2 * h)
    x, y = np.ascontiguousarray(x[o]), np.ascontiguousarray(y[o])
    radius = 2 * h + skin
    off, nb = build_csr(x, y, radius)
    return Particles(x, y, off, nb, h, radius)


def rhs_fields(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Small random acoustic fields (rho', u, v) for ``n`` particles, seeded."""
    rng = np.random.default_rng(1)
    return (rng.uniform(-1e-6, 1e-6, n), rng.uniform(-1e-3, 1e-3, n),
            rng.uniform(-1e-3, 1e-3, n))


def sph_rhs(pt: Particles, kid: int = 0, fields: tuple | None = None) -> Workload:
    """One step's right-hand side of [E6]-[E9]: per-particle terms, momentum and continuity
    sums over the CSR list. Work: directed pair-visits (each (i, j) entry feeds both sums).
    ``run.rates`` are the rates of the last call (drho, ax, ay); ``fields`` (rho', u, v)
    default to :func:`rhs_fields`."""
    n = pt.x.size
    rho, u, v = rhs_fields(n) if fields is None else fields
    mass = np.ones(n)
    vol, pterm, ax, ay, d = (np.empty(n) for _ in range(5))
    fpair = np.empty(pt.offsets[-1])
    every = np.arange(n)

    def rhs():
        sph_ops.particle_terms(rho, mass, 1.0, 340.0**2, vol, pterm)
        sph_ops.acceleration(pt.x, pt.y, pterm, mass, pt.offsets, pt.nbrs, kid, pt.h, every,
                             fpair, ax, ay)
        sph_ops.continuity_rate(pt.x, pt.y, u, v, rho, vol, pt.offsets, pt.nbrs, fpair, 1.0,
                                True, every, d)
    rhs()
    rhs.rates = {"drho": d, "ax": ax, "ay": ay}
    return Workload("sph_rhs", rhs, float(pt.offsets[-1]), "pair-visits")


def sph_rhs_roofline(pt: Particles, kid: int = 0) -> Workload:
    """:func:`sph_rhs`'s arithmetic on the same CSR ranges without the neighbour gathers
    (:func:`~harness.perf.bench_ops.sph_rhs_roofline`): the compute limit of this machine
    for our per-pair work. The stencil is that of an interior particle of ``pt``."""
    n = pt.x.size
    rho, u, v = rhs_fields(n)
    mass = np.ones(n)
    vol, pterm = np.empty(n), np.empty(n)
    sph_ops.particle_terms(rho, mass, 1.0, 340.0**2, vol, pterm)
    widths = np.diff(pt.offsets)
    i = int(np.argmax(widths))
    nb = pt.nbrs[pt.offsets[i]:pt.offsets[i + 1]]
    sx, sy = pt.x[nb] - pt.x[i], pt.y[nb] - pt.y[i]  # dx = 0 - sx = x_i - x_j
    sp, sm, su, sv, svol = (np.ascontiguousarray(a[nb]) for a in (pterm, mass, u, v, vol))
    zeros = np.zeros(n)
    f = np.empty(pt.offsets[-1])
    out = np.empty((3, n))

    def run():
        sph_ops.particle_terms(rho, mass, 1.0, 340.0**2, vol, pterm)
        sph_rhs_roofline_op(pt.offsets, zeros, zeros, sx, sy, sp, sm, su, sv, svol, pterm, u, v,
                            rho, 1.0, kid, pt.h, f, out)
    run()
    return Workload("sph_rhs_roofline", run, float(pt.offsets[-1]), "pair-visits")


def neighbour_build(pt: Particles) -> Workload:
    """Cell-linked list -> CSR list [E11] for the particles. Work: particles."""
    build_csr(pt.x, pt.y, pt.radius)
    return Workload("neighbour_build", lambda: build_csr(pt.x, pt.y, pt.radius),
                    float(pt.x.size), "particles")


def neighbour_binning(pt: Particles) -> Workload:
    """The cell-binning stage of :func:`neighbour_build` alone (what a linked list does)."""
    from methods.sph.neighbours import _bin, _grid

    ncx, ncy, xmin, ymin, cell = _grid(pt.x, pt.y, pt.radius)
    run = lambda: _bin(pt.x, pt.y, cell, xmin, ymin, ncx, ncy)  # noqa: E731
    run()
    return Workload("neighbour_binning", run, float(pt.x.size), "particles")


def gaussian_exact(n: int = 1_000_000) -> Workload:
    """The Gaussian pulse's exact pressure and velocity [E21] at n scattered points."""
    g = GaussianPulse()
    rng = np.random.default_rng(2)
    x = rng.uniform(g.domain.xmin, g.domain.xmax, n)
    y = rng.uniform(g.domain.ymin, g.domain.ymax, n)
    g.exact(x, y, 0.02)
    return Workload("gaussian_exact", lambda: g.exact(x, y, 0.02), float(n), "points")


#: bytes an rbffd stage streams per stencil entry (uint32 index, float64 d/dx and d/dy
#: weights) and per node (its ghost flag, p, u, v gathered once, the rate scales, y0, the
#: accumulator read and written, the next stage written); a node whose stencil holds a ghost
#: also reads an int8 mirror-map index per entry, but such nodes are a layout's edge only
RBFFD_BYTES_PER_ENTRY = 4 + 8 + 8
RBFFD_BYTES_PER_NODE = 1 + 3 * 8 + 3 * 8 + 3 * 8 + 6 * 8 + 3 * 8


def rbffd_stage(n_points: float = 2.5e5, n: int = 37,
                hyperviscosity: bool = False) -> Workload:
    """One RK4 stage of rbffd [E71] (:func:`methods.rbffd.ops.rk4_stage`) on a regular lattice
    of about ``n_points`` nodes with its ``n``-nearest stencils (weights random: the stage's
    cost does not depend on their values), or with ``hyperviscosity`` the once-a-step
    hyperviscosity pass [E70] on the same stencils. Work: node-stages (node-passes)."""
    from scipy.spatial import cKDTree

    side = int(round(np.sqrt(n_points)))
    g = np.arange(side, dtype=float)
    X, Y = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    _, st = cKDTree(np.column_stack([X, Y])).query(np.column_stack([X, Y]), k=n)
    rng = np.random.default_rng(7)
    idx = st.astype(np.uint32)
    wx, wy = rng.standard_normal(idx.shape), rng.standard_normal(idx.shape)
    mirror = np.zeros(idx.shape, np.int8)
    R = np.eye(2).reshape(1, 4)
    N = X.size
    flags = np.zeros(N, np.uint8)  # the bulk of a layout: no image, no wall in the stencil
    ptr, col, cwx = np.zeros(N + 1, np.int64), np.zeros(0, np.uint32), np.zeros(0)
    q = rng.standard_normal((N, 3)) * 1e-3
    c = np.ones((N, 3))
    q0, acc, out = (np.zeros((N, 3)) for _ in range(3))

    def run():
        rbffd_ops.rk4_stage(q, idx, wx, wy, mirror, flags, ptr, col, cwx, cwx, R, c, q0, acc, out,
                            0.1, 0.1, False)

    def run_hv():
        rbffd_ops.hyperviscosity(q, idx, wx, mirror, flags, R, 1e-3, c, out)
    f = run_hv if hyperviscosity else run
    f()
    return Workload("rbffd_hyperviscosity" if hyperviscosity else "rbffd_stage", f, float(N),
                    "node-passes" if hyperviscosity else "node-stages")


def method_steps(method: str, n_points: float, steps: int = 5, **disc) -> tuple[Workload, object]:
    """``steps`` time steps of a full solver on a Gaussian pulse of about ``n_points`` points
    (dx 0.12, h/dx 1.44, C 0.1; the domain is sized to give the count). Work: point-steps."""
    dx = 0.12
    half = 0.5 * dx * (np.sqrt(n_points) - 1)
    g = GaussianPulse(half_width=half)
    m = get_method(method)(g, resolve_discretisation(g, dx=dx, **disc))
    m.advance_to(m.disc.dt)  # JIT warm

    def run():
        m.advance_to((m.step + steps) * m.disc.dt)
    return Workload(f"{method}_step", run, float(m.info["n_points"] * steps), "point-steps"), m


def small_run() -> Workload:
    """A whole small case end to end: set-up, 50 sph steps, errors against the exact solution."""
    from ..study.case import run_case

    g = GaussianPulse()
    disc = resolve_discretisation(g, dx=0.4, cfl=0.1)
    t = 50 * disc.dt
    run_case(g, "sph", disc, [t], keep_fields=False)
    return Workload("small_run", lambda: run_case(g, "sph", disc, [t], keep_fields=False), 1.0,
                    "runs")


def reference_stencil(n: int, steps: int) -> Workload:
    """The guard's reference for :func:`fdtd_grid`: a plain 5-point stencil on n x n."""
    p = np.random.default_rng(6).random((n, n))
    q = np.empty_like(p)
    ref_stencil(p, q, 1)
    return Workload("reference_stencil", lambda: ref_stencil(p, q, steps), float(n * n * steps),
                    "cell-updates")


def reference_gather(pt: Particles) -> Workload:
    """The guard's reference for :func:`sph_rhs`: a plain gather loop over the same list."""
    a, out = np.random.default_rng(7).random(pt.x.size), np.empty(pt.x.size)
    run = lambda: ref_gather(pt.offsets, pt.nbrs, pt.x, pt.y, a, out)  # noqa: E731
    run()
    return Workload("reference_gather", run, float(pt.offsets[-1]), "pair-visits")


def reference_cell_scan(pt: Particles) -> Workload:
    """The guard's reference for :func:`neighbour_build`: a 3 x 3 cell scan of the same
    particles, cells from a numpy counting sort."""
    x, y = pt.x - pt.x.min(), pt.y - pt.y.min()
    cell = pt.radius
    ncx, ncy = int(x.max() / cell) + 1, int(y.max() / cell) + 1
    cid = np.minimum((x / cell).astype(np.int64), ncx - 1) * ncy + np.minimum(
        (y / cell).astype(np.int64), ncy - 1)
    members = np.argsort(cid, kind="stable")
    start = np.searchsorted(cid[members], np.arange(ncx * ncy + 1))
    out = np.empty(x.size, np.int64)
    run = lambda: ref_cell_scan(x, y, cell, ncx, ncy, start, members, pt.radius**2, out)  # noqa: E731
    run()
    return Workload("reference_cell_scan", run, float(x.size), "particles")


def reference_numpy(n: int) -> Workload:
    """The guard's reference for :func:`gaussian_exact`: numpy radii, a table lookup and a
    quintic Horner evaluation on n points (the exact solution's kind of work: piecewise
    polynomial interpolation in r; none of its code)."""
    rng = np.random.default_rng(8)
    x, y = rng.uniform(-20, 20, n), rng.uniform(-20, 20, n)
    grid = np.linspace(0.0, 30.0, 3001)
    coef = rng.random((6, grid.size))

    def run():
        r = np.hypot(x, y)
        k = np.searchsorted(grid, r) - 1
        t = r - grid[k]
        v = coef[0, k]
        for c in coef[1:]:
            v = v * t + c[k]
        return v
    run()
    return Workload("reference_numpy", run, float(n), "points")


def reference_mixed() -> Workload:
    """The guard's reference for :func:`small_run`, a whole case (numpy and scipy set-up and
    errors, 50 parallel numba steps): the numpy :func:`calibration` and 50 gather loops over a
    lattice of the case's size (81 x 81)."""
    cal, gather = calibration(), reference_gather(particles(81))

    def run():
        cal.run()
        for _ in range(50):
            gather.run()
    return Workload("reference_mixed", run, 1.0, "runs")


def calibration(n: int = 1 << 20) -> Workload:
    """Machine speed reference for the CI guard: a numpy sort (compute) and copy (memory),
    none of our code, so a change of ours cannot move it."""
    a = np.random.default_rng(3).random(n)
    b = np.empty(8 * n)
    big = np.random.default_rng(4).random(8 * n)

    def run():
        np.sort(a)
        np.copyto(b, big)
    run()
    return Workload("calibration", run, 1.0, "rounds")

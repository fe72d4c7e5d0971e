"""Peer implementations timed beside ours (``harness bench --peers``; extra ``peers``).

- Devito: its staggered velocity-pressure acoustic operator (the scheme of [E17]-[E18]:
  ``v.forward = v - dt/rho grad p``, ``p.forward = p - dt rho c^2 div v.forward``, space order 2,
  float64), OpenMP on the same threads as numba.
- PySPH: ``LinkedListNNPS`` binning the same particles as our neighbour build.

Each builder returns a :class:`~harness.perf.hotpaths.Workload` doing the same work as ours, or raises
ImportError when the peer is not installed.
"""
from __future__ import annotations

import os

import numpy as np

from .hotpaths import Particles, Workload


def devito_yee(n: int, steps: int, threads: int) -> Workload:
    """``steps`` steps of Devito's staggered acoustic operator on an n x n float64 grid."""
    os.environ.setdefault("DEVITO_LANGUAGE", "openmp")
    os.environ["OMP_NUM_THREADS"] = str(threads)
    os.environ.setdefault("DEVITO_LOGGING", "WARNING")
    from devito import Eq, Grid, Operator, TimeFunction, VectorTimeFunction, div, grad

    c0, rho0, dx = 340.0, 1.2, 0.01
    dt = 0.5 * dx / c0
    grid = Grid(shape=(n, n), extent=((n - 1) * dx, (n - 1) * dx), dtype=np.float64)
    p = TimeFunction(name="p", grid=grid, space_order=2, time_order=1, staggered=None)
    v = VectorTimeFunction(name="v", grid=grid, space_order=2, time_order=1)
    p.data[:] = np.random.default_rng(0).standard_normal(p.data.shape)
    op = Operator([Eq(v.forward, v - dt / rho0 * grad(p)),
                   Eq(p.forward, p - dt * rho0 * c0**2 * div(v.forward))], name="yee")
    op.apply(time_M=1)  # JIT compile

    def run():
        op.apply(time_M=steps - 1)
    return Workload("devito_yee", run, float(n * n * steps), "cell-updates")


def pysph_linked_list(pt: Particles) -> tuple[Workload, Workload]:
    """PySPH's ``LinkedListNNPS`` on the same particles and radius as our build: ``update()``
    alone (cell binning; PySPH finds each particle's neighbours lazily, on query), and
    ``update()`` followed by the neighbours of every particle (``get_nearest_particles``), the
    work our CSR build does."""
    from cyarray.api import UIntArray
    from pysph.base.nnps import LinkedListNNPS
    from pysph.base.utils import get_particle_array

    pa = get_particle_array(name="fluid", x=pt.x, y=pt.y, h=np.full(pt.x.size, pt.h))
    nnps = LinkedListNNPS(dim=2, particles=[pa], radius_scale=pt.radius / pt.h)
    nnps.update()
    nbrs = UIntArray()
    n = pt.x.size

    def all_lists() -> int:
        nnps.update()
        total = 0
        for i in range(n):
            nnps.get_nearest_particles(0, 0, i, nbrs)
            total += nbrs.length
        return total - n  # PySPH lists i itself
    if all_lists() != pt.offsets[-1]:
        raise RuntimeError("PySPH found other neighbours than our CSR build")
    return (Workload("pysph_update", nnps.update, float(n), "particles"),
            Workload("pysph_all_lists", all_lists, float(n), "particles"))


def pysph_rhs(pt: Particles, threads: int, rho: np.ndarray, u: np.ndarray, v: np.ndarray,
              rho0: float, c2: float) -> tuple[Workload, dict[str, np.ndarray]]:
    """One evaluation of [E6], [E8] by PySPH (its compiled group, OpenMP on ``threads``) on
    the same particles, fields and cubic spline as our right-hand side (mass 1, density
    ``rho0 + rho``). The timed call is ``AccelerationEval.compute``, which finds each
    particle's neighbours from the cells of the last ``nnps.update()`` as it goes (PySPH's
    way; our list is built beforehand and reused). Returns the workload (work: our directed
    pair-visits, the same pairs) and its rates after one call, for the round-off check."""
    os.environ["OMP_NUM_THREADS"] = str(threads)
    from compyle.config import get_config
    from pysph.base.kernels import CubicSpline
    from pysph.base.nnps import LinkedListNNPS
    from pysph.base.utils import get_particle_array
    from pysph.sph.acceleration_eval import AccelerationEval
    from pysph.sph.equation import Group
    from pysph.sph.sph_compiler import SPHCompiler

    from .pysph_equations import LinearContinuity, LinearMomentum, LinearPressure

    get_config().use_openmp = True
    n = pt.x.size
    pa = get_particle_array(name="fluid", x=pt.x, y=pt.y, h=np.full(n, pt.h), m=np.ones(n),
                            rho=rho0 + rho, u=u, v=v)
    pa.add_property("arho")
    eqs = [Group(equations=[LinearPressure("fluid", None, rho0=rho0, c2=c2)]),
           Group(equations=[LinearContinuity("fluid", ["fluid"]),
                            LinearMomentum("fluid", ["fluid"])])]
    a_eval = AccelerationEval([pa], eqs, CubicSpline(dim=2))
    SPHCompiler(a_eval, integrator=None).compile()
    nnps = LinkedListNNPS(dim=2, particles=[pa], radius_scale=2.0)
    a_eval.set_nnps(nnps)
    nnps.update()

    def run():
        a_eval.compute(0.0, 1.0)
    run()
    rates = {"drho": pa.arho.copy(), "ax": pa.au.copy(), "ay": pa.av.copy()}
    return Workload("pysph_rhs", run, float(pt.offsets[-1]), "pair-visits"), rates

"""Same parameters and seed give the same fields: bitwise on 1 thread, and also bitwise across
thread counts, because every pair sum is a gather in fixed neighbour order (no reductions
across threads)."""
import numpy as np
import pytest

from harness.study.threads import numba_threads
from methods import get_method, resolve_discretisation
from problems import GaussianPulse, PlaneWave


def fields(method, problem, threads, **kw):
    with numba_threads(threads):
        m = get_method(method)(problem, resolve_discretisation(problem, **kw))
        f = m.advance_to(60 * m.disc.dt)
    return np.concatenate([f.p.values, f.u.values, f.v.values, f.p.x, f.p.y])


@pytest.mark.parametrize("method, layout", [("sph", "regular"), ("sph", "perturbed"),
                                            ("csph", "perturbed"), ("fdtd", "regular")])
def test_bitwise_identical_runs_and_threads(method, layout):
    g = GaussianPulse()
    kw = dict(dx=0.24, layout=layout, delta=0.1 if layout == "perturbed" else 0.0, seed=5)
    a = fields(method, g, 1, **kw)
    b = fields(method, g, 1, **kw)
    c = fields(method, g, 2, **kw)
    assert np.array_equal(a, b)
    assert np.array_equal(a, c)


def test_driven_problem_reproducible():
    pw = PlaneWave(x_max=4.0)
    kw = dict(dx=0.1, h=0.15, cfl=0.3)
    assert np.array_equal(fields("sph", pw, 1, **kw), fields("sph", pw, 2, **kw))


@pytest.mark.parametrize("method", ["sph", "csph"])
def test_rates_skipped_where_boundaries_overwrite_them_change_nothing(method):
    """sph/csph compute rates only for movable particles (driven and copied ones take theirs
    from the boundary): bitwise the same fields as computing every particle's rates."""
    pw = PlaneWave(x_max=4.0)
    disc = resolve_discretisation(pw, dx=0.1, h=0.15, cfl=0.3)
    runs = []
    for every in (False, True):
        m = get_method(method)(pw, disc)
        assert m._active.size < m.x.size
        if every:
            m._active = np.arange(m.x.size)
        f = m.advance_to(60 * disc.dt)
        runs.append(np.concatenate([f.p.values, f.u.values, f.v.values, f.p.x, f.p.y]))
    assert np.array_equal(*runs)

"""The `cylinder` problem in the suite's units: scaling of the exact solution, its error
region [E43] against a brute-force bound, the probes' clean window, and the methods on it
(symmetry, stability)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from harness.analysis.norms import error_norms
from methods import get_method, resolve_discretisation
from problems import get_problem
from problems.cylinder import CylinderPulse
from problems.gaussian import GaussianPulse


def test_exact_is_the_nondimensional_solution_scaled():
    pb = CylinderPulse(A=2.0, c0=100.0, rho0=1.5)
    x, y = np.array([0.0, -3.0, 2.0, 0.1]), np.array([5.0, 1.0, -2.5, 0.2])
    t = 7.3 / pb.c0
    e = pb.exact(x, y, t)
    P, U, V = pb.solution.fields(x[:3], y[:3], 7.3)
    assert np.allclose(e.p[:3], 2.0 * P, rtol=1e-14, atol=0)
    assert np.allclose(e.u[:3], 2.0 * U / 150.0, rtol=1e-14, atol=0)
    assert np.allclose(e.v[:3], 2.0 * V / 150.0, rtol=1e-14, atol=0)
    assert np.allclose(e.rho, e.p / pb.c0**2, rtol=1e-15, atol=0)
    assert e.p[3] == 0.0 and e.u[3] == 0.0  # inside the cylinder
    # start from rest: p' even, u odd in t
    m = pb.exact(x, y, -t)
    assert np.array_equal(m.p, e.p) and np.array_equal(m.u, -e.u)
    hist = pb.exact_history(x[:3], y[:3], np.array([t]))[:, 0]
    assert np.allclose(hist, e.p[:3], rtol=0, atol=1e-12)


def test_early_times_are_the_free_pulse_and_t0_the_initial_data():
    """Before the pulse's support reaches the cylinder the cheap free-pulse route is taken; it
    agrees with the eigenfunction expansion to the latter's quadrature error (1e-10)."""
    pb = CylinderPulse()
    rng = np.random.default_rng(5)
    x, y = rng.uniform(-8.5, 8.5, (2, 400))
    fl = np.hypot(x, y) > pb.radius
    e0 = pb.exact(x, y, 0.0)
    assert np.allclose(e0.p[fl], np.exp(-math.log(2) * ((x[fl] - 4) ** 2 + y[fl] ** 2) / 0.04),
                       rtol=1e-12, atol=1e-200)
    assert not e0.u.any() and not e0.v.any()
    tau = 0.95 * pb.free_until
    e = pb.exact(x, y, tau / pb.c0)
    P, U, V = pb.solution.fields(x[fl], y[fl], tau)
    assert np.max(np.abs(e.p[fl] - P)) < 1e-10
    assert np.max(np.abs(e.u[fl] * pb.c0 - U)) < 1e-10


def test_exact_is_symmetric_about_the_x_axis():
    pb = CylinderPulse()
    x, y = np.array([-3.0, 1.0, 6.0]), np.array([2.0, 4.5, 0.7])
    a, b = pb.exact(x, y, 9.0 / pb.c0), pb.exact(x, -y, 9.0 / pb.c0)
    assert np.allclose(a.p, b.p, rtol=0, atol=1e-12) and np.allclose(a.v, -b.v, rtol=0, atol=1e-12)


def _brute_force_reach(pb: CylinderPulse, x, y, tau):
    """Earliest c0 t at which a signal from an outer edge can be at (x, y): over edge points e
    sampled every 1 cm, the pulse's support (3 b) reaches e at |e - s| - 3 b, and the signal
    needs |x - e| more (straight lines; a path around the cylinder is only longer); for the
    scattered field, leaving the cylinder (radius a) at tau_hit = d - a - 3 b, the route is
    cylinder -> e -> x: |e| - a + |x - e|."""
    w = pb.half_width
    s = np.linspace(-w, w, int(2 * w / 0.01) + 1)
    ex = np.concatenate([np.full_like(s, w), np.full_like(s, -w), s, s])
    ey = np.concatenate([s, s, np.full_like(s, w), np.full_like(s, -w)])
    direct = np.hypot(ex - pb.source_x, ey) - 3 * pb.b
    hit = pb.source_x - pb.radius - 3 * pb.b
    scattered = hit + np.hypot(ex, ey) - pb.radius
    start = np.minimum(direct, scattered)
    return np.min(start[None, :] + np.hypot(x[:, None] - ex, y[:, None] - ey), axis=1)


@pytest.mark.parametrize("tau", [6.0, 8.0, 10.0])
def test_error_region_holds_no_point_an_edge_signal_reaches(tau):
    pb = CylinderPulse()
    g = np.arange(-8.5, 8.51, 0.17)
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    ok = pb.error_region(x, y, tau / pb.c0)
    reach = _brute_force_reach(pb, x[ok], y[ok], tau)
    # images give the exact straight-line reach, so the region is what the bound allows,
    # up to the 1 cm sampling of the edges
    assert np.all(reach > tau - 1e-2)
    assert ok.sum() > 0.3 * x.size  # and it is not empty: most of the domain at c0 t = 10
    out = ~ok & (np.hypot(x, y) > pb.radius)
    assert np.all(_brute_force_reach(pb, x[out], y[out], tau) <= tau + 1e-2)


def test_no_edge_signal_reaches_the_probes_in_the_window():
    """A, B and C stay in the error region until c0 t = 10 (and a bit beyond)."""
    pb = CylinderPulse()
    xy = np.array(list(pb.probes.values()))
    for tau in np.linspace(0.0, 10.0, 41):
        assert pb.error_region(xy[:, 0], xy[:, 1], tau / pb.c0).all()
    assert np.all(_brute_force_reach(pb, xy[:, 0], xy[:, 1], 10.0) > 10.0)
    assert np.allclose(np.hypot(xy[:, 0], xy[:, 1]), 5.0, rtol=1e-15)
    angles = np.degrees(np.arctan2(xy[:, 1], xy[:, 0]))
    assert np.allclose(angles, [90.0, 135.0, 180.0])


def test_bad_parameters_are_refused_before_work():
    with pytest.raises(ValueError, match="enlarge half_width"):
        CylinderPulse(half_width=6.0)
    with pytest.raises(ValueError, match="clear of the cylinder"):
        CylinderPulse(source_x=1.0)
    with pytest.raises(ValueError, match="must be positive"):
        CylinderPulse(b=-0.1)


@pytest.mark.parametrize("method, opts, rel", [("fdtd", {"fdtd_wall": "conformal"}, 1e-7),
                                               ("fdtd", {"fdtd_wall": "staircase"}, 1e-12),
                                               ("sph", {"sph_wall": "dummy"}, 1e-12),
                                               ("sph", {"sph_wall": "mirror"}, 1e-12),
                                               ("csph", {"sph_wall": "dummy"}, 1e-12)])
def test_methods_keep_the_problem_symmetric(method, opts, rel):
    """The problem is symmetric about y = 0 and so are the lattice, the cut and the walls:
    p'(x, y) = p'(x, -y) to round-off after 60 steps (regular layouts). Conformal cut cells:
    the face lines y = +-(j - 1/2) dx are mirror images only to an ulp, and a face that
    nearly touches the circle has an open length ~ sqrt(ulp * radius) sensitive to it, so its
    fractions (and the fields) are symmetric to about sqrt(eps) ~ 1e-8, not to round-off."""
    pb = get_problem("cylinder")
    m = get_method(method)(pb, resolve_discretisation(pb, dx=0.2, cfl=0.3, **opts))
    f = m.advance_to(60 * m.disc.dt)
    x, y, p = f.p.x, f.p.y, f.p.values
    key = np.round(x / 0.2).astype(np.int64) * 1000 + np.round(y / 0.2).astype(np.int64)
    mirror = np.round(x / 0.2).astype(np.int64) * 1000 - np.round(y / 0.2).astype(np.int64)
    order, morder = np.argsort(key), np.argsort(mirror)
    assert np.array_equal(key[order], mirror[morder])
    assert np.max(np.abs(p[order] - p[morder])) <= rel * np.max(np.abs(p))


@dataclass(frozen=True)
class _SmallCylinder(CylinderPulse):
    """The workshop geometry in a 7 m box with the pulse 2.2 m off: cheap, its edge signals
    unscored (no domain check), for stability only."""

    def __post_init__(self) -> None:
        pass


@pytest.mark.parametrize("layout, delta", [("regular", 0.0), ("perturbed", 0.1)])
def test_csph_beside_a_curved_mirror_wall_is_stable_at_d40(layout, delta):
    """csph's corrected operators coupled to the ghosts of a curved mirror wall grew unstable
    at D/40 (E/E0 ~ 1e3 by c0 t = 8); with the standard pair within a support of the curve
    the energy only decays (the consistent form's diffusion) to c0 t = 10."""
    pb = _SmallCylinder(half_width=3.5, source_x=2.2)
    m = get_method("csph")(pb, resolve_discretisation(pb, dx=0.025, cfl=0.3, sph_wall="mirror",
                                                      layout=layout, delta=delta))
    m.advance_to(10.0 / pb.c0)
    assert m.info["energy_rel"] < 1.0

"""Fourth-order staggered FDTD (2,4) [E64]-[E67] against exact solutions and its symbol."""
from __future__ import annotations

import math

import numpy as np
import pytest

from harness.analysis.dispersion import cfl_limit, predicted_pulse_error
from harness.analysis.norms import error_norms
from methods import get_method, resolve_discretisation
from problems import GaussianPulse
from problems.cylinder import CylinderPulse
from problems.interface import InterfacePulse
from problems.wall import WallPulse

from ..stepping import stepping_peak

COMBOS = [(2, "leapfrog"), (4, "leapfrog"), (4, "dablain"), (2, "dablain")]
#: [E67]: stable_w / max|K| dx
LIMITS = {(2, "leapfrog"): 1 / math.sqrt(2), (4, "leapfrog"): 6 / (7 * math.sqrt(2)),
          (2, "dablain"): math.sqrt(6) / 2, (4, "dablain"): 3 * math.sqrt(6) / 7}


def _run(pb, t, dx, cfl, order, time, **kw):
    m = get_method("fdtd")(pb, resolve_discretisation(pb, dx=dx, cfl=cfl, fdtd_order=order,
                                                      fdtd_time=time, **kw))
    return m, m.advance_to(t)


def _eps(pb, t, dx, cfl, order, time, **kw) -> float:
    return error_norms(pb, _run(pb, t, dx, cfl, order, time, **kw)[1])["eps_pre"]


def test_fourth_order_with_the_time_correction(order):
    """(2,4) with [E66] at C 0.5: the least-squares order over dx 0.12, 0.08, 0.06 (4.2 to 8.3
    points per pulse half-width) is at least 3.5; the error falls at every level."""
    g = GaussianPulse()
    dxs = [0.12, 0.08, 0.06]
    eps = [_eps(g, 0.02, dx, 0.5, 4, "dablain") for dx in dxs]
    p = order(dxs, eps)
    print(f"(2,4) dablain C 0.5: eps_pre {eps}, order {p:.3f}")
    assert eps[0] > eps[1] > eps[2] and p >= 3.5, (p, eps)


@pytest.mark.parametrize("cfl, lo, hi", [(0.5, 1.8, 2.3), (0.2, 1.1, 1.9)])
def test_leapfrog_orders_are_the_symbols(order, cfl, lo, hi):
    """(2,4) leap-frog: the phase speed's relative error is ``(k dx)^2 C^2/24`` from the time
    stepping (second order, a lead) and ``-3/640 (k dx)^4`` from space (fourth order, a lag)
    [E67]. At C 0.5 the time term dominates: order 2. At C 0.2 the two cancel near
    ``k dx = 0.6``, inside the pulse's spectrum at the coarse levels, so the coarse errors are
    the smaller and the observed order falls below 2 (measured 1.42). The measured errors are
    the symbol's prediction (:func:`predicted_pulse_error`): the mode recurrence is the scheme
    itself away from the edges, so they agree to 1e-4 (measured 1e-6)."""
    g = GaussianPulse()
    dxs = [0.12, 0.08, 0.06]
    eps, pred = [], []
    for dx in dxs:
        m, f = _run(g, 0.02, dx, cfl, 4, "leapfrog")
        eps.append(error_norms(g, f)["eps_pre"])
        pred.append(predicted_pulse_error("fdtd", m.disc, g, 0.02))
    p = order(dxs, eps)
    print(f"(2,4) leapfrog C {cfl}: eps_pre {eps}, order {p:.3f}")
    np.testing.assert_allclose(eps, pred, rtol=1e-4)
    assert lo <= p <= hi, (p, eps)


@pytest.mark.parametrize("fdtd_order, time", COMBOS)
def test_symbol_predicts_the_gaussian_error(fdtd_order, time):
    """Every (order, time) combination: eps_pre of the Gaussian pulse at 0.02 s, dx 0.12,
    C 0.4, is the symbol's prediction to 1e-4."""
    g = GaussianPulse()
    m, f = _run(g, 0.02, 0.12, 0.4, fdtd_order, time)
    assert error_norms(g, f)["eps_pre"] == pytest.approx(
        predicted_pulse_error("fdtd", m.disc, g, 0.02), rel=1e-4)


@pytest.mark.parametrize("fdtd_order, time", COMBOS)
def test_documented_limits_are_the_symbols_and_refused_beyond(fdtd_order, time):
    """[E67] against the symbol's maximum over the Brillouin zone (dispersion.cfl_limit);
    a Courant number 0.1 % beyond the limit is refused before any work, naming it."""
    g = GaussianPulse()
    lim = LIMITS[(fdtd_order, time)]
    disc = resolve_discretisation(g, dx=0.24, cfl=0.5, fdtd_order=fdtd_order, fdtd_time=time)
    assert get_method("fdtd").cfl_limit(disc) == pytest.approx(lim, rel=1e-14)
    assert cfl_limit("fdtd", disc) == pytest.approx(lim, rel=1e-12)
    with pytest.raises(ValueError, match=f"C <= {lim:.6g}"):
        get_method("fdtd")(g, resolve_discretisation(g, dx=0.24, cfl=1.001 * lim,
                                                     fdtd_order=fdtd_order, fdtd_time=time))


PROBLEMS = {
    "gaussian": (GaussianPulse(), {}),
    "wall-conformal": (WallPulse(theta=30.0), {"fdtd_wall": "conformal"}),
    "wall-staircase": (WallPulse(theta=30.0), {"fdtd_wall": "staircase"}),
    "cylinder": (CylinderPulse(), {"fdtd_wall": "conformal"}),
    "media": (InterfacePulse(contrast="air-water", phi=30.0), {}),
}


@pytest.mark.parametrize("name", PROBLEMS)
@pytest.mark.parametrize("time", ["leapfrog", "dablain"])
def test_energy_kept_and_stable_at_095_of_the_limit(name, time):
    """(2,4): the (weighted) discrete energy [E65] ([E66]: with ``p p_hat``) is kept to
    round-off at 0.95 of the documented limit over 400 steps, without and with walls (cut and
    staircased cells, the cylinder) and with per-cell media; the fields stay bounded. The
    fall-back cells ([E65]) are counted in the record."""
    pb, kw = PROBLEMS[name]
    lim = LIMITS[(4, time)] * (pb.medium.c0 / pb.max_sound_speed)
    m = get_method("fdtd")(pb, resolve_discretisation(pb, dx=0.24 if name != "cylinder" else 0.2,
                                                      cfl=0.95 * lim, fdtd_order=4,
                                                      fdtd_time=time, **kw))
    e0 = m.energy()
    f = m.advance_to(400 * m.disc.dt)
    assert np.all(np.isfinite(f.p.values))
    assert abs(m.energy() / e0 - 1) <= 1e-12
    assert 0 < m.info["n_fallback_cells"] < f.p.values.size


def test_fallback_cells_of_the_open_grid():
    """Without walls the wide stencil falls back within two cells of the domain's edges only."""
    g = GaussianPulse()
    m, f = _run(g, 0.0, 0.24, 0.5, 4, "leapfrog")
    nx, ny = m.info["nx"], m.info["ny"]
    assert m.info["n_fallback_cells"] == nx * ny - (nx - 4) * (ny - 4)


def test_operators_are_an_adjoint_pair_beside_a_cylinder():
    """The energy rests on ``D4 = -G4^T`` in the weights of [E33] for any mask [E65]: built
    column by column from the kernels on the cylinder's cut grid at dx 0.4, the gradient and
    the divergence are minus each other's transpose to round-off."""
    from methods.fdtd import ops4
    pb = CylinderPulse()
    m = get_method("fdtd")(pb, resolve_discretisation(pb, dx=0.4, cfl=0.3, fdtd_order=4))
    nx, ny = m.p.shape
    rng = np.random.default_rng(1)
    p = rng.standard_normal((nx, ny)) * (m.cpv > 0)
    u, v = rng.standard_normal(m.u.shape) * (m.Au > 0), rng.standard_normal(m.v.shape) * (m.Av > 0)
    gu_, gv_ = np.zeros_like(u), np.zeros_like(v)
    # G p with unit face coefficients on open faces; D u with unit cell coefficients
    ops4.velocity4_walls(p, gu_, gv_, (m.Au > 0) * 1.0, (m.Av > 0) * 1.0, m.sx, m.sy, 0.0)
    dp = np.zeros_like(p)
    ops4.pressure4_walls(dp, np.zeros_like(p), u, v, m.Au, m.Av, (m.cpv > 0) * 1.0, m.sx, m.sy,
                         -1.0)
    lhs = np.sum(p * dp)                                # <p, D(A u)>
    rhs = np.sum(m.Au * u * gu_) + np.sum(m.Av * v * gv_)  # <A u, -G p> ... as -<A u, G p>
    assert lhs == pytest.approx(rhs, rel=1e-12, abs=1e-12 * np.sum(np.abs(p * dp)))
    assert np.any(m.sx > 0) and np.any((m.cpv > 0) & (m.sx == 0))


def test_stepping_allocates_nothing():
    """(2,4) with [E66] steps inside numba on preallocated work arrays."""
    pb = WallPulse(theta=30.0)
    for kw in ({}, {"fdtd_wall": "conformal"}):
        g = GaussianPulse() if not kw else pb
        m = get_method("fdtd")(g, resolve_discretisation(g, dx=0.24, cfl=0.5, fdtd_order=4,
                                                         fdtd_time="dablain", **kw))
        assert stepping_peak(m) < 64 * 1024


def test_order_2_is_the_default_and_bitwise_yee():
    """``fdtd_order`` 2 with leap-frog is the scheme of [E17]-[E18] itself, bit for bit."""
    g = WallPulse(theta=30.0)
    a = _run(g, 0.005, 0.24, 0.5, 2, "leapfrog", fdtd_wall="conformal")[1]
    m = get_method("fdtd")(g, resolve_discretisation(g, dx=0.24, cfl=0.5))
    b = m.advance_to(0.005)
    assert np.array_equal(a.p.values, b.p.values) and not m.four

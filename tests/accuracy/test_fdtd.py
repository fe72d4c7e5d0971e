"""Yee FDTD [S17]-[S19] against exact solutions."""
import math

import numpy as np
import pytest

from harness.analysis.norms import error_norms
from methods import get_method, resolve_discretisation
from problems import GaussianPulse, PlaneWave


def run(problem, t, **kw):
    disc = resolve_discretisation(problem, **kw)
    m = get_method("fdtd")(problem, disc)
    f = m.advance_to(t)
    return m, f, error_norms(problem, f)


def test_second_order_on_gaussian(order):
    g = GaussianPulse()
    dxs = [0.24, 0.12, 0.06]
    eps = [run(g, 0.02, dx=dx, cfl=0.5)[2]["eps_pre"] for dx in dxs]
    assert eps[0] > eps[1] > eps[2]
    p = order(dxs, eps)
    assert 1.8 <= p <= 2.2, (p, eps)


def test_discrete_energy_conserved():
    """Yee's leap-frog energy is exactly conserved with rigid walls: round-off only."""
    g = GaussianPulse()
    disc = resolve_discretisation(g, dx=0.12, cfl=0.5)
    m = get_method("fdtd")(g, disc)
    e0 = m.energy()
    drift = []
    for t in (0.005, 0.01, 0.02, 0.03):
        m.advance_to(t)
        drift.append(abs(m.energy() / e0 - 1))
    # ~n_steps * N * machine-eps growth at most; measured ~1e-15
    assert max(drift) <= 1e-12, drift


def test_refuses_unstable_courant():
    g = GaussianPulse()
    disc = resolve_discretisation(g, dx=0.12, cfl=0.71)
    with pytest.raises(ValueError, match=r"C <= 0\.707107"):
        get_method("fdtd")(g, disc)
    # the limit itself is allowed
    get_method("fdtd")(g, resolve_discretisation(g, dx=0.24, cfl=1 / math.sqrt(2)))


def test_refuses_perturbed_layout():
    g = GaussianPulse()
    disc = resolve_discretisation(g, layout="perturbed", delta=0.05)
    with pytest.raises(ValueError, match="supports: regular"):
        get_method("fdtd")(g, disc)


def test_symmetric_pulse_stays_symmetric():
    g = GaussianPulse()
    m, f, _ = run(g, 0.02, dx=0.24, cfl=0.5)
    p = f.p.values.reshape(m.p.shape)
    assert np.max(np.abs(p - p[::-1, :])) <= 1e-14
    assert np.max(np.abs(p - p.T)) <= 1e-14


def yee_phase_error_prediction(pw: PlaneWave, dx: float, dt: float, x: np.ndarray, t: float) -> float:
    """RMS of sin(wt - kx) - sin(wt - k_num x) over the points: the pressure error a pure
    phase lag gives. Along the x-axis the Yee relation [S17]-[S18] reduces to the 1D one,
    ``sin(w dt/2) / (c0 dt) = sin(k_num dx/2) / dx``, and the driven region fixes the phase at x = 0."""
    C = pw.c0 * dt / dx
    k_num = 2 / dx * np.arcsin(np.sin(pw.omega * dt / 2) / C)
    return float(np.sqrt(np.mean((np.sin(pw.omega * t - pw.k * x) - np.sin(pw.omega * t - k_num * x))**2)))


def test_plane_wave_error_is_yee_dispersion():
    pw = PlaneWave()
    m, f, eps = run(pw, 0.045, dx=0.05, cfl=0.35)
    region = pw.error_region(f.p.x, f.p.y)
    pred = yee_phase_error_prediction(pw, 0.05, m.disc.dt, f.p.x[region], f.t)
    print(f"plane wave fdtd dx=0.05 C=0.35: eps_pre={eps['eps_pre']:.5f} predicted={pred:.5f}")
    # dispersion is the whole error: the measured error lies within 5 % of the prediction
    assert 0.95 * pred <= eps["eps_pre"] <= 1.05 * pred
    # and the wave stays planar (copied side rows): p' independent of y in the error region
    p = f.p.values.reshape(m.p.shape)
    rows = (m.yc >= 0) & (m.yc <= 1.0)
    assert np.max(np.ptp(p[:, rows], axis=1)) <= 1e-12 * pw.A

"""Dispersion analysis: Yee's closed form, SPH phase speeds and stability limits vs runs."""
import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

from harness.cli import main
from harness.analysis.dispersion import (cfl_limit, omega_numerical, plane_wave_wavenumber,
                                predicted_plane_wave_error)
from harness.analysis.norms import error_norms
from methods import DivergenceError, Discretisation, get_method, resolve_discretisation
from problems import GaussianPulse, PlaneWave


def test_fdtd_is_yees_relation_and_limit():
    dx, c0 = 0.05, 340.0
    rng = np.random.default_rng(0)
    kx, ky = rng.uniform(0, np.pi / dx, (2, 500))
    for cfl in (0.1, 0.35, 0.7):
        d = Discretisation(dx=dx, h=dx, dt=cfl * dx / c0)
        omega, amp = omega_numerical("fdtd", d, kx, ky, c0)
        lhs = np.sin(omega * d.dt / 2) ** 2
        rhs = cfl**2 * (np.sin(kx * dx / 2) ** 2 + np.sin(ky * dx / 2) ** 2)
        assert np.max(np.abs(lhs - rhs)) <= 1e-14 and np.all(amp == 1.0)
    assert abs(cfl_limit("fdtd", Discretisation(dx=dx, h=dx, dt=1e-6)) - 1 / math.sqrt(2)) <= 1e-12


def test_sph_symbol_tends_to_the_lattice_moment():
    """K(k) -> M k for long waves: the same lattice-sum error e as the operator tests."""
    d = Discretisation(dx=1.0, h=1.44, dt=1e-3)
    k = 1e-5
    K = get_method("sph").symbol(np.array(k), np.array(0.0), d)
    assert abs(K[0] / k - 1.014084) <= 1e-5  # e = 1.4084e-2 (tests/test_sph.py)
    Kc = get_method("csph").symbol(np.array(k), np.array(0.0), d)
    assert abs(Kc[0] / k - 1) <= 1e-9


@pytest.mark.parametrize("h_ratio", [1.5, 2.0, 2.5])
def test_measured_phase_speed_matches_prediction(h_ratio):
    """Plane wave, dx 0.05, C 0.35: fit A sin(omega t - k x + phi) to p' in the error region
    and compare omega/k with the predicted phase speed. The fit resolves c to ~1e-4; the
    predicted phase-speed errors are 2e-3 to 1.2e-2, the tolerance 1.5e-3."""
    pw = PlaneWave()
    disc = resolve_discretisation(pw, dx=0.05, h_ratio=h_ratio, cfl=0.35)
    f = get_method("sph")(pw, disc).advance_to(0.045)
    reg = pw.error_region(f.p.x, f.p.y)
    model = lambda x, a, k, ph: a * np.sin(pw.omega * f.t - k * x + ph)
    (_, k_fit, _), _ = curve_fit(model, f.p.x[reg], f.p.values[reg], p0=[pw.A, pw.k, 0.0])
    c_meas = pw.omega / (k_fit * pw.c0)
    c_pred = pw.omega / (plane_wave_wavenumber("sph", disc, pw) * pw.c0)
    eps, eps_pred = error_norms(pw, f)["eps_pre"], predicted_plane_wave_error("sph", disc, pw)
    print(f"h/dx={h_ratio}: c_meas={c_meas:.5f} c_pred={c_pred:.5f} eps={eps:.4f} pred={eps_pred:.4f}")
    assert abs(c_meas - c_pred) <= 1.5e-3
    # the predicted eps_pre (phase lag alone) follows the measured one
    assert abs(eps_pred - eps) <= 0.05 * eps


@pytest.mark.parametrize("kernel", ["cubic", "wendland"])
def test_predicted_stability_limit_brackets_runs(kernel):
    """sph at h/dx 2 on the Gaussian pulse: stable 400 steps at 0.95 C_max, blown up (and
    detected) within 40 steps at 1.05 C_max, where the growth is ~2.4x per step."""
    g = GaussianPulse()
    base = resolve_discretisation(g, dx=0.24, h_ratio=2.0, kernel=kernel)
    c_max = cfl_limit("sph", base)
    below = get_method("sph")(g, resolve_discretisation(g, dx=0.24, h_ratio=2.0, kernel=kernel,
                                                        cfl=0.95 * c_max))
    below.advance_to(400 * below.disc.dt)
    assert np.max(np.abs(below.rho)) * g.c0**2 < g.A
    above = get_method("sph")(g, resolve_discretisation(g, dx=0.24, h_ratio=2.0, kernel=kernel,
                                                        cfl=1.05 * c_max))
    with pytest.raises(DivergenceError) as err:
        above.advance_to(400 * above.disc.dt)
    assert err.value.step <= 40


def test_command_writes_tables_and_figures(tmp_path):
    assert main(["dispersion", "--quick", "--out", str(tmp_path)]) == 0
    for name in ("phase_speed.csv", "stability.csv", "plane_wave_prediction.csv", "meta.json",
                 "phase_speed.png", "plane_wave_h_ratio.png", "plane_wave_dx.png"):
        assert (tmp_path / name).stat().st_size > 0

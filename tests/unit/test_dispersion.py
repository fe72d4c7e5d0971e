"""Dispersion analysis: Yee's closed form, SPH phase speeds and stability limits vs runs."""
import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq, curve_fit

from harness.cli import main
from harness.analysis.dispersion import (cfl_limit, omega_numerical, plane_wave_wavenumber,
                                predicted_plane_wave_error)
from harness.analysis.norms import error_norms
from methods import DivergenceError, Discretisation, get_method, resolve_discretisation
from problems import GaussianPulse, PlaneWave

from ..perf.reference import cubic_f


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


def _lattice_K(kx, ky, dx, h):
    """Symbol of the SPH difference operators [E6]/[E8] on the regular lattice, derived here
    from a plane wave ``exp(i k.x)``: ``K = -sum_s dx^2 sin(k.s) F(|s|) s`` over the lattice
    vectors s inside the support, F = W'/r of the cubic spline [E5] (tests.perf.reference)."""
    n = int(np.ceil(2 * h / dx))
    i = np.arange(-n, n + 1) * dx
    sx, sy = (a.ravel() for a in np.meshgrid(i, i, indexing="ij"))
    r = np.hypot(sx, sy)
    keep = (r > 0) & (r < 2 * h)
    sx, sy, r = sx[keep], sy[keep], r[keep]
    w = dx**2 * cubic_f(r, h)
    ph = np.sin(np.multiply.outer(np.asarray(kx, float), sx)
                + np.multiply.outer(np.asarray(ky, float), sy)) * w
    return -np.stack([ph @ sx, ph @ sy]), -np.sum(w * sx * sx)  # K, and M_xx = dK_x/dk_x at 0


def _leapfrog_c_ratio(K_abs, k, dt, c0):
    """Staggered leap-frog: ``sin(omega dt / 2) = c0 |K| dt / 2``; c_num/c0 (NaN if unstable)."""
    s = c0 * K_abs * dt / 2
    with np.errstate(invalid="ignore"):
        return np.where(s <= 1, 2 / dt * np.arcsin(np.minimum(s, 1)), np.nan) / (c0 * k)


def test_command_writes_tables_and_figures(tmp_path):
    """`harness dispersion --quick`: its tables hold the dispersion relations, recomputed here
    from closed forms (Yee) and from the lattice sum of [E5] (sph, csph cubic), to 1e-9, so a
    1 % error in a symbol, the time-stepping factor or a stability limit fails; and it writes
    the figures (PNG), meta.json and README.md."""
    assert main(["dispersion", "--quick", "--out", str(tmp_path)]) == 0
    c0 = 340.0
    ph = pd.read_csv(tmp_path / "phase_speed.csv")
    fd = ph[ph.method == "fdtd"]
    assert len(fd) == 2 * 2 * 80
    a = np.radians(fd.angle_deg)
    k = 2 * np.pi / fd.ppw  # dx = 1
    s2 = np.sin(k * np.cos(a) / 2) ** 2 + np.sin(k * np.sin(a) / 2) ** 2
    yee = 2 * np.arcsin(fd.cfl * np.sqrt(s2)) / (fd.cfl * k)  # sin(w dt/2)^2 = C^2 sum sin^2
    np.testing.assert_allclose(fd.c_ratio, yee, rtol=1e-10)
    assert (fd.amplification == 1).all()
    # (2,4) [E64] with leap-frog and with the time correction [E66]: 4 sin^2(w dt/2) = W
    s4 = lambda q: 9 / 8 * np.sin(q / 2) - 1 / 24 * np.sin(3 * q / 2)  # noqa: E731
    for scheme, corrected in (("fdtd4", False), ("fdtd4-dablain", True)):
        f4 = ph[ph.method == scheme]
        assert len(f4) == 2 * 2 * 80
        a, k = np.radians(f4.angle_deg), 2 * np.pi / f4.ppw
        w2 = (2 * f4.cfl) ** 2 * (s4(k * np.cos(a)) ** 2 + s4(k * np.sin(a)) ** 2)
        W = w2 * (1 - w2 / 12) if corrected else w2
        np.testing.assert_allclose(f4.c_ratio, 2 * np.arcsin(np.sqrt(W) / 2) / (f4.cfl * k),
                                   rtol=1e-10, err_msg=scheme)
    for (method, hr, cfl, ang), g in ph[(ph.kernel == "cubic")].groupby(
            ["method", "h_ratio", "cfl", "angle_deg"]):
        if hr not in (1.44, 2.0):
            continue
        k = 2 * np.pi / g.ppw.to_numpy()
        K, m_xx = _lattice_K(k * np.cos(np.radians(ang)), k * np.sin(np.radians(ang)), 1.0, hr)
        K = np.hypot(*K) / (m_xx if method == "csph" else 1.0)
        want = _leapfrog_c_ratio(K, k, cfl / c0, c0)
        np.testing.assert_allclose(g.c_ratio, want, rtol=1e-9, equal_nan=True,
                                   err_msg=f"{method} h/dx={hr} C={cfl} angle={ang}")
    st = pd.read_csv(tmp_path / "stability.csv")
    assert st[st.method == "fdtd"].cfl_max.iloc[0] == pytest.approx(1 / math.sqrt(2), rel=1e-12)
    for scheme, limit in (("fdtd4", 6 / (7 * math.sqrt(2))), ("fdtd4-dablain", 3 * math.sqrt(6) / 7)):
        assert st[st.method == scheme].cfl_max.iloc[0] == pytest.approx(limit, rel=1e-12)
    q = np.linspace(0, np.pi, 121)
    KX, KY = np.meshgrid(q, q, indexing="ij")
    for method in ("sph", "csph"):
        row = st[(st.method == method) & (st.kernel == "cubic") & np.isclose(st.h_ratio, 2.0)]
        K, m_xx = _lattice_K(KX.ravel(), KY.ravel(), 1.0, 2.0)
        K = np.hypot(*K) / (m_xx if method == "csph" else 1.0)
        assert row.cfl_max.item() == pytest.approx(2 / K.max(), rel=1e-9), method
    pwt = pd.read_csv(tmp_path / "plane_wave_prediction.csv").fillna({"kernel": ""})
    pw = PlaneWave()
    checked = 0
    for r in pwt[pwt.method.isin(["fdtd", "sph"]) & pwt.kernel.isin(["", "cubic"])].itertuples():
        if r.method == "sph" and not (np.isclose(r.h_ratio, 2.0) or np.isclose(r.dx, 0.03)):
            continue
        dt = 0.35 * r.dx / c0
        if r.method == "fdtd":  # Yee along x: sin(omega dt/2) = C sin(k dx/2)
            k_num = 2 / r.dx * math.asin(math.sin(pw.omega * dt / 2) / 0.35)
        else:
            def f(kk):
                K = abs(_lattice_K(kk, 0.0, r.dx, r.h_ratio * r.dx)[0][0])
                return 2 / dt * math.asin(min(c0 * K * dt / 2, 1.0)) - pw.omega
            k_num = brentq(f, 0.5 * pw.k, 2 * pw.k, xtol=1e-14)
        assert r.c_ratio == pytest.approx(pw.omega / (k_num * c0), rel=1e-9), r
        t = round(pw.t_end / dt) * dt
        x = np.arange(0, round(pw.x_max / r.dx) + 1) * r.dx
        x = x[(x > 5.0) & (x < 10.0)]
        eps = np.sqrt(np.mean((np.sin(pw.omega * t - pw.k * x) - np.sin(pw.omega * t - k_num * x)) ** 2))
        assert r.eps_pre_predicted == pytest.approx(eps, rel=1e-7), r
        checked += 1
    assert checked == 101 + 11 + 2  # every fdtd row, and sph cubic at h/dx 2 and at dx 0.03
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert meta["command"] == "harness dispersion" and meta["quick"] is True
    assert "| sph cubic | 2 |" in (tmp_path / "README.md").read_text()
    for name in ("phase_speed.png", "plane_wave_h_ratio.png", "plane_wave_dx.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name
    assert not (tmp_path / "plane_wave_measured.csv").exists()  # --quick skips the runs

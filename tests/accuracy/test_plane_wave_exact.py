"""Exact plane wave [E20] satisfies [E1]-[E3] away from its front."""
import numpy as np

from problems import PlaneWave


def test_pde_residuals_behind_front():
    pw = PlaneWave()
    t = 0.03
    x = np.linspace(-0.4, pw.c0 * t - 0.5, 500)
    y = np.zeros_like(x)
    ht, hx = 1e-7, 1e-5
    e = lambda xx, tt: pw.exact(xx, y, tt)
    dp_dt = (e(x, t + ht).p - e(x, t - ht).p) / (2 * ht)
    du_dt = (e(x, t + ht).u - e(x, t - ht).u) / (2 * ht)
    dp_dx = (e(x + hx, t).p - e(x - hx, t).p) / (2 * hx)
    du_dx = (e(x + hx, t).u - e(x - hx, t).u) / (2 * hx)
    drho_dt = (e(x, t + ht).rho - e(x, t - ht).rho) / (2 * ht)
    scale = pw.A * pw.omega
    assert np.max(np.abs(drho_dt + pw.rho0 * du_dx)) <= 1e-6 * scale / pw.c0**2
    assert np.max(np.abs(du_dt + dp_dx / pw.rho0)) <= 1e-6 * scale / (pw.rho0 * pw.c0)
    np.testing.assert_allclose(e(x, t).p, pw.c0**2 * e(x, t).rho, rtol=1e-14)


def test_quiet_ahead_of_front_and_at_rest_initially():
    pw = PlaneWave()
    x = np.linspace(0.01, 18.5, 300)
    e = pw.exact(x, np.zeros_like(x), 0.0)
    assert not e.p.any() and not e.u.any()
    e = pw.exact(x, np.zeros_like(x), 0.02)
    assert not e.p[x > pw.c0 * 0.02].any()

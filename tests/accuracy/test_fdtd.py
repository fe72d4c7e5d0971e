"""Yee FDTD [E17]-[E19] against exact solutions."""
import math

import numpy as np
import pytest

from harness.analysis.dispersion import omega_numerical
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
    phase lag gives. Along the x-axis the Yee relation [E17]-[E18] reduces to the 1D one,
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


def yee_lattice_prediction(g: GaussianPulse, dx: float, dt: float, n: int) -> np.ndarray:
    """p' of the Yee scheme [E17]-[E18] after n steps from the solver's initial data (exact p'
    at t = 0 on the cell centres, exact u, v at -dt/2 on the faces), on the unbounded lattice,
    mode by mode: the field (zero-padded to N >= 2 nx cells, a periodic box twice the domain)
    goes to discrete Fourier space, where one step is
    ``u^{n+1/2} = u^{n-1/2} - cu (1 - e^{-i phi}) p^n``,
    ``p^{n+1} = p^n - cp (e^{i phi} - 1) . u^{n+1/2}``
    with ``cu = dt/(rho0 dx)``, ``cp = rho0 c0^2 dt/dx`` ([E17]-[E18]); eliminating u,
    ``p^{n+1} - 2 cos(theta) p^n + p^{n-1} = 0`` with theta = omega dt from Yee's dispersion
    relation ``sin(omega dt/2) = c0 |K| dt / 2`` (:func:`omega_numerical`), so
    ``p^n = p^0 cos(n theta) + (p^1 - p^0 cos theta) sin(n theta)/sin(theta)`` and
    ``p^1 = p^0 (1 - (c0 |K| dt)^2)
    - cp ((e^{i phi_x} - 1) u^{-1/2} + (e^{i phi_y} - 1) v^{-1/2})``.
    The domain's rigid walls do not enter: the two solutions agree until the pulse's tail ahead
    of the front (at c0 t) reaches the walls."""
    c0, rho0 = g.medium.c0, g.medium.rho0
    xc, yc = g.domain.lattice(dx)
    nx, ny = xc.size, yc.size
    N = 1 << int(math.ceil(math.log2(2 * max(nx, ny))))
    pad = lambda a: np.pad(a, ((0, N - nx), (0, N - ny)))
    mesh = lambda xs, ys: np.meshgrid(xs, ys, indexing="ij")
    p0 = pad(g.exact(*mesh(xc, yc), 0.0).p)
    u0 = pad(g.exact(*mesh(xc - 0.5 * dx, yc), -0.5 * dt).u)  # the face left of each cell
    v0 = pad(g.exact(*mesh(xc, yc - 0.5 * dx), -0.5 * dt).v)  # the face below each cell
    u0[0, :], v0[:, 0] = 0.0, 0.0  # the walls' faces, as the solver sets them
    phi = 2 * np.pi * np.fft.fftfreq(N)
    PX, PY = mesh(phi, phi)
    disc = resolve_discretisation(g, dx=dx, dt=dt)
    theta = omega_numerical("fdtd", disc, PX / dx, PY / dx, c0)[0] * dt
    cp = rho0 * c0**2 * dt / dx
    w2 = (c0 * dt / dx)**2 * 4 * (np.sin(PX / 2)**2 + np.sin(PY / 2)**2)
    P0, U0, V0 = np.fft.fft2(p0), np.fft.fft2(u0), np.fft.fft2(v0)
    P1 = P0 * (1 - w2) - cp * ((np.exp(1j * PX) - 1) * U0 + (np.exp(1j * PY) - 1) * V0)
    s = np.sin(theta)
    ratio = np.where(s > 0, np.sin(n * theta) / np.where(s > 0, s, 1.0), n)
    Pn = P0 * np.cos(n * theta) + (P1 - P0 * np.cos(theta)) * ratio
    return np.fft.ifft2(Pn).real[:nx, :ny]


def test_gaussian_defaults_are_the_yee_lattice_solution():
    """The Gaussian pulse at the CLI defaults (dx 0.12, C 0.1, as ``harness run --problem
    gaussian --methods fdtd``) at its first output, 20 ms: the FDTD field is the mode-by-mode
    Yee solution of :func:`yee_lattice_prediction`, and eps_pre is the prediction's.

    Tolerances: the walls are unreached at 20 ms, so the two agree to round-off (measured
    4e-16 A over 567 steps; 1e-12 A asserted), and by the triangle inequality eps_pre (1.6e-3)
    agrees to that RMS, 1e-9 relative asserted. (At 40 ms the tail ahead of the front has met
    the walls: 3e-6 A there, 6e-14 A inside r = 14 m.) A 1 % change of an update coefficient
    (cp = rho0 c0^2 dt/dx or cu = dt/(rho0 dx)) changes the phase speed by 0.5 % and p' by
    ~1e-2 A (it lowers eps_pre, to 1.0e-3, so no upper bound on eps_pre can see it)."""
    g = GaussianPulse()
    disc = resolve_discretisation(g, dx=0.12, cfl=0.1)
    m = get_method("fdtd")(g, disc)
    f = m.advance_to(0.02)
    pred = yee_lattice_prediction(g, 0.12, disc.dt, f.step)
    diff = np.max(np.abs(f.p.values.reshape(m.p.shape) - pred))
    exact = g.exact(f.p.x, f.p.y, f.t).p
    eps_pred = np.sqrt(np.mean((pred.ravel() - exact)**2)) / g.A
    eps = error_norms(g, f)["eps_pre"]
    print(f"fdtd gaussian t={f.t:.5f}: max|p - p_Yee| = {diff:.2e} A, eps_pre {eps:.9e}, "
          f"predicted {eps_pred:.9e}")
    assert diff <= 1e-12 * g.A
    assert eps == pytest.approx(eps_pred, rel=1e-9)

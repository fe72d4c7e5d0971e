"""Exact solution of the pulse scattered by a fluid cylinder [E54]-[E58]
(docs/fluid-cylinder-problem.md): the issue's three checks, (i) the free pulse before the disc
is reached, (ii) the interface conditions, (iii) the rigid limit rho2 -> infinity; also the
reduction to the free pulse for equal media, the initial data, the PDE residuals inside and
outside, a wrong matching that check (ii) rejects, and the Problem wrapper."""
import math

import numpy as np
import pytest

from problems import PROBLEMS, get_problem
from problems.cylinder_exact import RigidCylinderPulse
from problems.fluid_cylinder import FluidCylinderCase
from problems.fluid_cylinder_exact import FluidCylinderPulse
from problems.gaussian import GaussianPulse

FC = FluidCylinderPulse()                 # rho2/rho1 = 2, c2/c1 = 1.5 (the default case)
DENSE = FluidCylinderPulse(rho=10.0, c=1.0)  # resonant: quasi-modes of half-width >= 0.19
#: the pulse is below 1e-10 farther than s10 = b sqrt(log2 1e10) = 1.153 from its centre
S10 = FC.b * math.sqrt(math.log2(1e10))
FREE = GaussianPulse(A=1.0, b=0.2, c0=1.0, rho0=1.0, half_width=8.0)


def disc_points(n, r_lo, r_hi, seed):
    rng = np.random.default_rng(seed)
    r = np.sqrt(rng.uniform(r_lo**2, r_hi**2, n))
    th = rng.uniform(-np.pi, np.pi, n)
    return r * np.cos(th), r * np.sin(th)


def p0(x, y, sol=FC):
    return np.exp(-sol.alpha * ((x - sol.source_x) ** 2 + y**2))


def test_equal_media_give_the_free_pulse():
    """rho2 = rho1, c2 = c1: the eigenfunctions are J_k(omega r) everywhere [E55] and the
    solution is the free pulse [E22] (tabulated to 1e-13) at every time, inside the disc too;
    the quadrature and mode bounds are 1e-14 [E57]."""
    sol = FluidCylinderPulse(rho=1.0, c=1.0)
    x, y = disc_points(150, 0.0, 9.0, 1)
    x, y = np.concatenate([x, [0.0, 0.2]]), np.concatenate([y, [0.0, -0.1]])
    for tau in (0.0, 4.0, 7.0):
        p, u, v = sol.fields(x, y, tau)
        e = FREE.exact(x - sol.source_x, y, tau)
        err = max(np.abs(p - e.p).max(), np.abs(u - e.u).max(), np.abs(v - e.v).max())
        print(f"equal media tau={tau}: max |d(p, u, v)| = {err:.2e}")
        assert err < 1e-10


@pytest.mark.parametrize("sol", [FC, DENSE], ids=["default", "dense"])
def test_initial_data(sol):
    """tau = 0: p = p0 to 1e-10 at points with r in [0, 9] (inside: p0 < 1e-92), u = v = 0."""
    x, y = disc_points(200 if sol is FC else 60, 0.0, 9.0, 2)
    x, y = np.concatenate([x, [4.0, 3.9, 0.0]]), np.concatenate([y, [0.0, 0.1, 0.0]])
    p, u, v = sol.fields(x, y, 0.0)
    err = np.abs(p - p0(x, y, sol)).max()
    print(f"tau=0 rho={sol.rho} c={sol.c}: max|p - p0| = {err:.2e}, "
          f"n_omega = {sol.spectrum(0, 9).bounds['n_omega']}")
    assert err < 1e-10 and np.abs(u).max() == 0.0 and np.abs(v).max() == 0.0


@pytest.mark.parametrize("tau", [1.0, 2.3])
def test_free_pulse_before_the_cylinder(tau):
    """(i) Before the pulse (below 1e-10 beyond s10) reaches the disc, tau < d - a - s10 =
    2.347, nothing is scattered or transmitted: p, u, v equal the free pulse to 1e-10 at
    points inside and outside the disc."""
    assert tau < FC.source_x - FC.radius - S10
    x, y = disc_points(200, 0.0, 9.0, 5)
    p, u, v = FC.fields(x, y, tau)
    e = FREE.exact(x - FC.source_x, y, tau)
    errs = [np.abs(p - e.p).max(), np.abs(u - e.u).max(), np.abs(v - e.v).max()]
    print(f"(i) tau={tau}: max|dp|, |du|, |dv| = {errs[0]:.2e}, {errs[1]:.2e}, {errs[2]:.2e}")
    assert max(errs) < 1e-10 and np.abs(e.u).max() > 1e-2


@pytest.mark.parametrize("sol", [FC, DENSE], ids=["default", "dense"])
def test_interface_conditions(sol):
    """(ii) p and (1/rho) dp/dr continuous on r = a, from both sides' formulas [E55]-[E56]
    at 13 angles and tau = 3.5, 4.5, 6 (the pulse on the disc and after): the per-mode
    matching is exact, so the jumps are rounding (1e-8 asserted); the fields are not small.
    And through fields() at r = a -+ 1e-9 (the inner direct sums, the outer Hermite tables):
    p and the normal velocity u_r = -(1/rho) dS/dr continuous to 1e-8 (the step adds
    2e-9 |grad|)."""
    th = np.linspace(-np.pi, np.pi, 13)
    worst, big = [0.0, 0.0], [0.0, 0.0]
    for tau in (3.5, 4.5, 6.0):
        po, qo, pi_, qi = sol.at_interface(th, tau)
        worst = [max(worst[0], np.abs(po - pi_).max()), max(worst[1], np.abs(qo - qi).max())]
        big = [max(big[0], np.abs(po).max()), max(big[1], np.abs(qo).max())]
    print(f"(ii) rho={sol.rho} c={sol.c}: max jump p {worst[0]:.2e}, (1/rho) dp/dr "
          f"{worst[1]:.2e}; max |p| {big[0]:.3f}, |dp/dr| {big[1]:.3f}")
    assert max(worst) < 1e-8 and min(big) > 1e-2
    if sol is not FC:  # the fields() route once (the dense grid is 10x the cost)
        return
    h = 1e-9
    rr = np.concatenate([np.full(13, sol.radius - h), np.full(13, sol.radius + h),
                         np.linspace(0.5, 6, 600)])  # many points: the interpolated path
    tt = np.concatenate([th, th, np.zeros(600)])
    p, u, v = sol.fields(rr * np.cos(tt), rr * np.sin(tt), 4.0)
    ur = u * np.cos(tt) + v * np.sin(tt)
    jp, ju = np.abs(p[:13] - p[13:26]).max(), np.abs(ur[:13] - ur[13:26]).max()
    print(f"(ii) via fields() at a -+ 1e-9, tau=4: jump p {jp:.2e}, u_r {ju:.2e}")
    assert jp < 1e-8 and ju < 1e-8


def test_wrong_matching_fails_the_interface_check():
    """The check can fail: matching p and dp/dr (Z = c2 in place of rho2 c2) leaves p
    continuous but (1/rho) dp/dr off by far more than 1e-8."""
    wrong = FluidCylinderPulse(variant="dpdr")
    po, qo, pi_, qi = wrong.at_interface(np.linspace(-np.pi, np.pi, 13), 4.0)
    print(f"wrong matching: jump p {np.abs(po - pi_).max():.2e}, "
          f"(1/rho) dp/dr {np.abs(qo - qi).max():.2e}")
    assert np.abs(po - pi_).max() < 1e-8 and np.abs(qo - qi).max() > 1e-2


def test_rigid_limit():
    """(iii) rho2 -> infinity at c2 = 20 c1 (no inner resonance below omega_max): the outer
    coefficients (s, c) differ from the rigid (sin phi, -cos phi) by delta_k = |J_k'(y) /
    (Z J_k(y))| |H_k(x)|/|H_k'(x)| [E57] at most, so p differs by at most 2 delta_max times the
    spectral bound sum_k eps_k int omega |G_k| (|psi| <= 1). Measured O(1/rho2)."""
    rig = RigidCylinderPulse()
    px = np.array([0.0, -5 / math.sqrt(2), -5.0, 1.0, -0.7, 0.45])
    py = np.array([5.0, 5 / math.sqrt(2), 0.0, 0.8, 0.2, 0.3])
    taus = np.array([3.5, 4.0, 6.0, 8.0])
    ref = rig.history(px, py, taus)
    errs = []
    for rho in (1e4, 1e6):
        sol = FluidCylinderPulse(rho=rho, c=20.0)
        spec = sol.spectrum(float(taus.max()), 5.0)
        tol = 2 * spec.delta.max() * spec.bounds["spectral_bound"]
        err = np.abs(sol.history(px, py, taus) - ref).max()
        errs.append(err)
        print(f"(iii) rho2={rho:g}: max|p - p_rigid| = {err:.2e} (bound {tol:.2e})")
        assert err < tol
    assert errs[1] < 1e-6 and errs[0] / errs[1] > 50  # first order in 1/rho2
    # the rigid limit is not the free pulse: the check would see a missing cylinder
    assert np.abs(ref).max() > 1e-2


def test_pde_residuals():
    """p_t + rho c^2 div u = 0, rho u_t + grad p = 0 by central differences (h = 2e-3) at
    points inside and outside the disc, tau = 3.5, 4.5: truncation h^2/6 max|f'''| per
    difference with the Gaussian's 3.8 alpha^(3/2) = 274, times rho c^2 = 4.5 inside, plus
    round-off 1e-11/h."""
    h = 2e-3
    pts = np.array([[0.2, 0.1], [-0.3, 0.25], [0.0, -0.4], [0.8, 0.5], [-1.0, 0.7], [2.0, -1.0]])
    x0, y0 = pts[:, 0], pts[:, 1]
    inside = np.hypot(x0, y0) < FC.radius
    rho = np.where(inside, FC.rho, 1.0)
    kap = np.where(inside, FC.rho * FC.c**2, 1.0)
    tol = 2 * h**2 / 6 * 3.8 * FC.alpha**1.5 * kap.max() + 1e-11 / h
    n = len(pts)
    worst = 0.0
    for tau in (3.5, 4.5):
        xs = np.concatenate([x0 + h, x0 - h, x0, x0])
        ys = np.concatenate([y0, y0, y0 + h, y0 - h])
        p, u, v = FC.fields(xs, ys, tau)
        pp, up, vp = FC.fields(x0, y0, tau + h)
        pm, um, vm = FC.fields(x0, y0, tau - h)
        px = (p[:n] - p[n:2 * n]) / (2 * h)
        py = (p[2 * n:3 * n] - p[3 * n:]) / (2 * h)
        div = (u[:n] - u[n:2 * n]) / (2 * h) + (v[2 * n:3 * n] - v[3 * n:]) / (2 * h)
        res = [(pp - pm) / (2 * h) + kap * div, rho * (up - um) / (2 * h) + px,
               rho * (vp - vm) / (2 * h) + py]
        worst = max(worst, max(np.abs(r).max() for r in res))
        assert np.abs(px[inside]).max() > 1e-2
    print(f"PDE residual max {worst:.2e} (tolerance {tol:.2e})")
    assert worst < tol


def test_history_equals_fields():
    """history() (outer fast path, inner per time) and fields() are the same quadrature."""
    px, py = np.array([0.0, -5.0, 0.3]), np.array([5.0, 0.0, -0.2])
    taus = np.array([4.0, 7.5])
    H = FC.history(px, py, taus)
    for m, tau in enumerate(taus):
        assert np.abs(H[:, m] - FC.fields(px, py, float(tau))[0]).max() < 1e-13


def test_unsupported_contrasts_are_refused():
    for bad in (dict(c=0.8), dict(rho=1e3, c=1.0), dict(rho=0.01), dict(rho=-1.0),
                dict(source_x=1.0), dict(variant="x")):
        with pytest.raises(ValueError):
            FluidCylinderPulse(**bad)


def test_problem_wrapper():
    """fluid-cylinder in the suite's units: registered, the disc a MaterialRegion of medium 2,
    the rigid problem's probes/outputs/region, exact() scaled (and continuous across r = a)."""
    assert "fluid-cylinder" in PROBLEMS
    pb = get_problem("fluid-cylinder")
    assert isinstance(pb, FluidCylinderCase)
    rigid = get_problem("cylinder")
    assert pb.max_sound_speed == 510.0 and pb.medium.c0 == 340.0
    rho, c = pb.geometry.medium_at(np.array([0.0, 1.0]), np.array([0.3, 0.0]), pb.medium)
    assert list(rho) == [2.0, 1.0] and list(c) == [510.0, 340.0]
    assert pb.probes == rigid.probes and pb.output_times == rigid.output_times
    assert pb.probe_window == rigid.probe_window and pb.probe_interval == rigid.probe_interval
    x, y = np.meshgrid(np.linspace(-8.5, 8.5, 35), np.linspace(-8.5, 8.5, 35))
    out = np.hypot(x, y) > pb.radius
    for t in (None, 6 / 340):
        assert np.array_equal(pb.error_region(x, y, t)[out], rigid.error_region(x, y, t)[out])
    assert pb.error_region(np.array([0.1]), np.array([0.0]))[0]
    e0 = pb.exact(x, y, 0.0)
    assert np.abs(e0.p - np.exp(-math.log(2) * ((x - 4) ** 2 + y**2) / 0.04)).max() < 1e-15
    t = 4.0 / 340
    th = np.linspace(0, np.pi, 5)
    e = pb.exact(np.concatenate([0.5 - 1e-9 + 0 * th, 0.5 + 1e-9 + 0 * th]) * np.tile(np.cos(th), 2),
                 np.concatenate([0.5 - 1e-9 + 0 * th, 0.5 + 1e-9 + 0 * th]) * np.tile(np.sin(th), 2), t)
    assert np.abs(e.p[:5] - e.p[5:]).max() < 1e-8
    assert np.allclose(e.rho[:5] * 510.0**2, e.p[:5]) and np.allclose(e.rho[5:] * 340.0**2, e.p[5:])
    h = pb.exact_history(np.array([0.0]), np.array([5.0]), np.array([6 / 340, 8 / 340]))
    assert abs(h[0, 1] - pb.exact(np.array([0.0]), np.array([5.0]), 8 / 340).p[0]) < 1e-13
    with pytest.raises(ValueError):
        get_problem("fluid-cylinder", c2=200.0)


def test_problem_exact_is_the_nondimensional_solution_scaled():
    """``p' = A P``, ``u = A U/(rho0 c0)``, ``rho' = p'/c0^2`` of the point's medium, at
    nondimensional time ``c0 t``, as for the rigid cylinder (outside and inside the disc)."""
    pb = get_problem("fluid-cylinder", A=2.0)
    x, y = np.array([0.0, -3.0, 2.0, 0.1]), np.array([5.0, 1.0, -2.5, 0.2])
    t = 7.3 / pb.medium.c0
    e = pb.exact(x, y, t)
    P, U, V = pb.solution.fields(x, y, 7.3)
    z = pb.medium.rho0 * pb.medium.c0
    assert np.allclose(e.p, 2.0 * P, rtol=1e-14, atol=0)
    assert np.allclose(e.u, 2.0 * U / z, rtol=1e-14, atol=0)
    assert np.allclose(e.v, 2.0 * V / z, rtol=1e-14, atol=0)
    m = pb.exact(x, y, -t)  # from rest: p' even, u odd in t
    assert np.array_equal(m.p, e.p) and np.array_equal(m.u, -e.u)

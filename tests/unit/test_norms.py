"""Error norms [E24] (harness.analysis.norms.error_norms) on fields with a KNOWN error.

The computed fields are built by hand as ``exact + known perturbation``; the perturbations are
patterns whose RMS and maximum follow from trigonometry, not from the code under test:

    for N >= 3 and integers m with N not dividing 2m,  mean_{i<N} cos^2(2 pi m i / N) = 1/2

(the sum of cos(4 pi m i / N) over the N-th roots of unity vanishes), so the pattern
``sqrt(2) cos(2 pi m i / N)`` has RMS exactly 1 and maximum sqrt(2) (at i = 0). Every norm is
then a closed-form multiple of the chosen error sizes, divided by its normalisation
(A for eps_pre, c0 for eps_vel, rho0 for eps_rho); the problems use non-unit A, c0 and rho0,
so a 1 % change of any normalisation (or an RMS taken over the wrong points or at the wrong
time) moves a result by >= 1e-2 relative, against a tolerance of 1e-12.

Tolerance: ``values - exact`` recovers the perturbation to one rounding of
``exact + perturbation``, i.e. ~1.1e-16 max(|exact|, |perturbation|); the perturbations are
at least 1/100 of the exact fields (p': 0.5 against 40 for the plane wave), so the norms are
exact to ~1e-14 relative (1e-12 asserted).
"""
import math

import numpy as np
import pytest

from harness.analysis.norms import error_norms
from methods.base import Fields, Samples
from problems import GaussianPulse, PlaneWave

RTOL = 1e-12
#: error sizes (distinct, so that a norm reading another field's error fails)
E_P, E_U, E_V, E_R = 0.0123, 0.0217, 0.0171, 0.0311
#: error of the points outside the error region: enormous, so any leak shows
JUNK = 1e3


def pattern(n: int, m: int = 1) -> np.ndarray:
    """sqrt(2) cos(2 pi m i / n): RMS exactly 1, maximum sqrt(2) at i = 0 (see the module doc)."""
    assert n >= 3 and (2 * m) % n != 0
    return math.sqrt(2.0) * np.cos(2 * np.pi * m * np.arange(n) / n)


def perturbed(problem, x, y, t, name, inside, err_inside) -> Samples:
    """Samples of field ``name`` = exact + ``err_inside`` at the points ``inside`` the error
    region, exact + JUNK * scale outside it."""
    exact = getattr(problem.exact(x, y, t), name)
    scale = {"p": problem.amplitude, "u": problem.medium.c0, "v": problem.medium.c0,
             "rho": problem.medium.rho0}[name]
    err = np.full(x.shape, JUNK * scale)
    err[inside] = err_inside
    return Samples(x, y, t, exact + err)


def gaussian():
    # non-unit A, c0, rho0: a normalisation by the wrong quantity cannot pass
    return GaussianPulse(A=2.5, c0=300.0, rho0=1.2, half_width=3.0)


def plane_wave():
    return PlaneWave(A=40.0, c0=330.0, rho0=1.3)


def plane_wave_region(x, y):
    """5 < x < 10, 0.1 < y < 0.4 ([E20]), written out independently of the problem class."""
    return (x > 5.0) & (x < 10.0) & (y > 0.1) & (y < 0.4)


@pytest.mark.parametrize("make", [gaussian, plane_wave], ids=["gaussian", "plane-wave"])
def test_shared_points_known_errors(make):
    """SPH-like: p, u, v, rho on the same points (the same array object for u and v, as the
    solvers return). eps_pre = E_P, eps_pre_max = sqrt(2) E_P; the velocity error has
    |du, dv| = sqrt(2) E_U c0 |cos(2 pi i/N)| pointing in a random direction, so eps_vel = E_U
    and eps_vel_max = sqrt(2) E_U (the largest |u - u_exact|, not the largest component);
    eps_rho = E_R, eps_rho_max = sqrt(2) E_R."""
    pb = make()
    rng = np.random.default_rng(5)
    d = pb.domain
    n = 1500
    x = rng.uniform(d.xmin, d.xmax, n)
    y = rng.uniform(d.ymin, d.ymax, n)
    if pb.name == "plane-wave":  # put half the points inside the small error region
        x[:750] = rng.uniform(5.0, 10.0, 750)
        y[:750] = rng.uniform(0.1, 0.4, 750)
        inside = plane_wave_region(x, y)
    else:
        inside = np.ones(n, bool)  # the pulse's errors are taken everywhere
    k = int(inside.sum())
    assert k >= 750
    t = 0.004 if pb.name == "gaussian" else 0.04  # u != 0; the plane wave's region is lit
    c0, rho0, A = pb.medium.c0, pb.medium.rho0, pb.amplitude
    mag = pattern(k)  # signed magnitude of the velocity error
    beta = rng.uniform(0, 2 * np.pi, k)
    beta[0] = 0.7  # at the maximum both components are non-zero
    p = perturbed(pb, x, y, t, "p", inside, E_P * A * pattern(k))
    u = perturbed(pb, x, y, t, "u", inside, E_U * c0 * mag * np.cos(beta))
    v = perturbed(pb, x, y, t, "v", inside, E_U * c0 * mag * np.sin(beta))
    rho = perturbed(pb, x, y, t, "rho", inside, E_R * rho0 * pattern(k, 3))
    v = Samples(u.x, u.y, t, v.values)  # the very same coordinate arrays as u
    e = error_norms(pb, Fields(step=0, t=t, p=p, u=u, v=v, rho=rho))
    assert e["n_error_points"] == k
    r2 = math.sqrt(2.0)
    expected = {"eps_pre": E_P, "eps_pre_max": r2 * E_P, "eps_vel": E_U,
                "eps_vel_max": r2 * E_U, "eps_rho": E_R, "eps_rho_max": r2 * E_R}
    for name, want in expected.items():
        assert e[name] == pytest.approx(want, rel=RTOL, abs=0), name
    # equal (not identical) coordinate arrays count as shared points too
    v2 = Samples(u.x.copy(), u.y.copy(), t, v.values)
    e2 = error_norms(pb, Fields(step=0, t=t, p=p, u=u, v=v2, rho=rho))
    assert e2["eps_vel_max"] == pytest.approx(r2 * E_U, rel=RTOL, abs=0)


def test_constant_offset_gives_the_offset():
    """The simplest case of the issue: p' = exact + e A everywhere gives eps_pre = eps_pre_max
    = e exactly; u, v, rho likewise with c0 and rho0 (u and v offset in both components:
    |du, dv| = sqrt(2) e c0)."""
    pb = gaussian()
    x, y = np.meshgrid(np.linspace(-2.9, 2.9, 40), np.linspace(-2.9, 2.9, 40))
    x, y = x.ravel(), y.ravel()
    every = np.ones(x.size, bool)
    t, e = 0.003, 0.01
    s = lambda name, off: perturbed(pb, x, y, t, name, every, off)
    c0 = pb.medium.c0
    u = s("u", e * c0)
    f = Fields(step=0, t=t, p=s("p", e * pb.A), u=u,
               v=Samples(u.x, u.y, t, s("v", e * c0).values), rho=s("rho", e * pb.rho0))
    r = error_norms(pb, f)
    assert r["n_error_points"] == 1600
    for name, want in (("eps_pre", e), ("eps_pre_max", e), ("eps_rho", e), ("eps_rho_max", e),
                       ("eps_vel", math.sqrt(2) * e), ("eps_vel_max", math.sqrt(2) * e)):
        assert r[name] == pytest.approx(want, rel=RTOL, abs=0), name


def staggered_grid():
    """A Yee-like grid over the plane wave's error region, dx = 0.12: cell centres at
    (5.01 + 0.12 i, 0.11 + 0.12 j), i in [-5, 46], j in [-3, 5]; u on x-faces 0.06 left of the
    centres (one more column, i in [-5, 47]); v on y-faces 0.06 below (j in [-3, 6]).

    Counts inside 5 < x < 10, 0.1 < y < 0.4, by hand:
    centre columns 5.01 ... 9.93 (i = 0..41): 42; face columns 4.95 + 0.12 i > 5 for i >= 1,
    < 10 up to i = 42 (9.99): 42; centre rows 0.11, 0.23, 0.35: 3; face rows 0.05 + 0.12 j:
    0.17, 0.29 (0.41 is out): 2. So p: 42 x 3 = 126, u: 42 x 3 = 126, v: 42 x 2 = 84."""
    dx = 0.12
    xc = 5.01 + dx * np.arange(-5, 47)
    yc = 0.11 + dx * np.arange(-3, 6)
    xf = 5.01 + dx * (np.arange(-5, 48) - 0.5)
    yf = 0.11 + dx * (np.arange(-3, 7) - 0.5)
    P = [a.ravel() for a in np.meshgrid(xc, yc, indexing="ij")]
    U = [a.ravel() for a in np.meshgrid(xf, yc, indexing="ij")]
    V = [a.ravel() for a in np.meshgrid(xc, yf, indexing="ij")]
    return P, U, V


def test_staggered_components_on_their_own_points_and_time():
    """FDTD-like: u and v on different points (and different counts inside the region), both
    at the half step t - dt/2, p and rho at t. With RMS errors E_U c0 (126 u points) and
    E_V c0 (84 v points): eps_vel = sqrt(E_U^2 + E_V^2) (the mean of each component over its
    own points; pooling the 210 points would give a different number), and eps_vel_max the
    largest component error, sqrt(2) max(E_U, E_V). Evaluating the exact u at t instead of
    t - dt/2 would add ~1e-4 relative; reading the region at another field's points would
    pull in the JUNK errors."""
    pb = plane_wave()
    P, U, V = staggered_grid()
    ins = [plane_wave_region(*pts) for pts in (P, U, V)]
    assert [int(m.sum()) for m in ins] == [126, 126, 84]
    t, dt = 0.04, 1e-4
    th = t - 0.5 * dt
    c0, rho0, A = pb.medium.c0, pb.medium.rho0, pb.amplitude
    p = perturbed(pb, *P, t, "p", ins[0], E_P * A * pattern(126))
    u = perturbed(pb, *U, th, "u", ins[1], E_U * c0 * pattern(126, 5))
    v = perturbed(pb, *V, th, "v", ins[2], E_V * c0 * pattern(84, 2))
    rho = perturbed(pb, *P, t, "rho", ins[0], -E_R * rho0 * pattern(126, 4))
    e = error_norms(pb, Fields(step=400, t=t, p=p, u=u, v=v, rho=rho))
    r2 = math.sqrt(2.0)
    assert e["n_error_points"] == 126
    expected = {"eps_pre": E_P, "eps_pre_max": r2 * E_P, "eps_vel": math.hypot(E_U, E_V),
                "eps_vel_max": r2 * max(E_U, E_V), "eps_rho": E_R, "eps_rho_max": r2 * E_R}
    for name, want in expected.items():
        assert e[name] == pytest.approx(want, rel=RTOL, abs=0), name
    # the larger component error may sit on either component
    v_big = perturbed(pb, *V, th, "v", ins[2], 3 * E_U * c0 * pattern(84, 2))
    e = error_norms(pb, Fields(step=400, t=t, p=p, u=u, v=v_big, rho=rho))
    assert e["eps_vel_max"] == pytest.approx(r2 * 3 * E_U, rel=RTOL, abs=0)
    assert e["eps_vel"] == pytest.approx(math.hypot(E_U, 3 * E_U), rel=RTOL, abs=0)


def test_exact_fields_give_zero_and_empty_region_is_refused():
    pb = plane_wave()
    P, U, V = staggered_grid()
    t, th = 0.04, 0.04 - 5e-5
    ex = lambda pts, tt, name: Samples(*pts, tt, getattr(pb.exact(*pts, tt), name))
    f = Fields(step=0, t=t, p=ex(P, t, "p"), u=ex(U, th, "u"), v=ex(V, th, "v"),
               rho=ex(P, t, "rho"))
    e = error_norms(pb, f)
    assert all(e[k] == 0.0 for k in e if k.startswith("eps"))
    out = [np.array([1.0, 2.0]), np.array([0.2, 0.3])]  # x < 5: outside the region
    f = Fields(step=0, t=t, p=ex(out, t, "p"), u=ex(out, th, "u"), v=ex(out, th, "v"),
               rho=ex(out, t, "rho"))
    with pytest.raises(ValueError, match="error region holds no points"):
        error_norms(pb, f)


def test_signal_rms_of_the_gaussian_is_its_radial_integral():
    """eps_rel's denominator [E24] for the Gaussian pulse (error region: the whole 32 m box) is
    ``sqrt(int_0^R p'(r)^2 2 pi r dr / L^2) / A``: by 0.02 s the ring (radius c0 t = 6.86 m,
    width ~ b) and its wake lie inside the disc R = 16 m, which the box contains, so the box
    integral is the disc's. quad's tolerance (1e-10) and the midpoint rule's error on a field
    this smooth (below 1e-9 at 0.04 m) leave the two equal to 1e-7 relative."""
    from scipy.integrate import quad

    from harness.analysis.relative import signal_rms
    pb = GaussianPulse()
    t, half = 0.02, pb.half_width
    p = lambda r: float(pb.exact(np.array([r]), np.array([0.0]), t).p[0])  # noqa: E731
    ring = pb.c0 * t
    pts = [ring - 1.0, ring, ring + 1.0]
    energy = quad(lambda r: p(r) ** 2 * 2 * math.pi * r, 0.0, half, points=pts, limit=400,
                  epsabs=0.0, epsrel=1e-10)[0]
    expect = math.sqrt(energy / (2 * half) ** 2) / pb.amplitude
    assert signal_rms(pb, t, 0.04) == pytest.approx(expect, rel=1e-7)


def test_eps_rel_is_eps_pre_over_the_signal_rms():
    """A row's eps_rel is its eps_pre over the signal RMS at its output time, NaN without
    eps_pre; a record written before eps_rel existed gets the same value from the report."""
    from harness.analysis.relative import relative_error, signal_rms
    pb = GaussianPulse()
    assert relative_error({"eps_pre": 3.0e-3, "t": 0.04}, pb) == pytest.approx(
        3.0e-3 / signal_rms(pb, 0.04), rel=1e-15)
    assert math.isnan(relative_error({"eps_pre": math.nan, "t": 0.04}, pb))

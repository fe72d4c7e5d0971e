"""Exact solution of the plane pulse at a two-media interface [E45]-[E46] and its error region
[E47]-[E49] (docs/interface-problem.md)."""
import math

import numpy as np
import pytest

from harness.cli import main
from problems import PROBLEMS, InterfacePulse, get_problem
from problems.interface import CONTRASTS, SUPPORT

CASES = [dict(), dict(phi=30.0), dict(contrast="air-water"), dict(contrast="air-water", phi=30.0)]


def line(pb: InterfacePulse, xi, s):
    """Points ``xi n + s tau`` (tau = n turned by +90 degrees)."""
    nx, ny = pb.normal
    return xi * nx - s * ny, xi * ny + s * nx


@pytest.mark.parametrize("kw", CASES)
def test_continuity_across_the_interface(kw):
    """p' and u.n of medium 1 (incident + reflected) and of medium 2 (transmitted) agree on the
    interface xi = 0 at 41 times while the pulse crosses it (its support on the interface):
    1 + R = T and (1 - R)/Z1 = T/Z2 hold to rounding and each copy is the same Gaussian of the
    same argument there, so the relative difference is a few ulps; 1e-12 asserted. At phi = 0
    the lattice-aligned line points have xi = 0 exactly and exact() is checked on 2001 of them;
    at phi = 30 their coordinates round xi to ~1e-15 m, which moves u.n of medium 1 by
    |g'/g| |xi| / (1 - R) of itself (the two terms nearly cancel when R ~ 1: 1/(1 - R) = 1800
    for air-water), below 1e-9 here, and p' by ~1e-14."""
    pb = InterfacePulse(**kw)
    x, y = line(pb, 0.0, np.linspace(-30, 30, 2001))
    t_in, t_out = (pb.d0 - 3 * pb.b) / pb.c1, (pb.d0 + 3 * pb.b) / pb.c1
    nx, ny = pb.normal
    for t in np.linspace(t_in, t_out, 41):
        k = pb.copies_xi(np.zeros(5), t)
        p1, p2 = k["incident"] + k["reflected"], k["transmitted"]
        u1, u2 = (k["incident"] - k["reflected"]) / pb.Z1, k["transmitted"] / pb.Z2
        assert np.max(np.abs(p1 - p2)) <= 1e-12 * np.max(np.abs(p2))
        assert np.max(np.abs(u1 - u2)) <= 1e-12 * np.max(np.abs(u2))
        e = pb.exact(x, y, t)
        tol_u = 1e-12 if pb.phi == 0.0 else 1e-9
        assert np.max(np.abs(e.p - p2[0])) <= 1e-12 * abs(p2[0])
        assert np.max(np.abs(e.u * nx + e.v * ny - u2[0])) <= tol_u * abs(u2[0])
        assert np.max(np.abs(e.u * ny - e.v * nx)) <= 1e-15 * abs(u2[0])
        if pb.phi == 0.0:
            assert np.all(pb.xi(x, y) == 0.0)
    assert np.max(np.abs(pb.exact(x, y, pb.d0 / pb.c1).p)) == pytest.approx(pb.T * pb.A)


@pytest.mark.parametrize("kw", CASES)
def test_pulse_shapes_after_the_crossing(kw):
    """At the last output time the peaks are R A at xi = -(c1 t - d0) and T A at
    xi = (c2/c1)(c1 t - d0); half maximum at b from the reflected and b c2/c1 from the
    transmitted peak (the Gaussian's half width); the incident term is the tail it left."""
    pb = InterfacePulse(**kw)
    t = pb.output_times[-1]
    r = pb.c2 / pb.c1
    Z1, Z2 = pb.rho1 * pb.c1, pb.rho2 * pb.c2
    assert pb.R == pytest.approx((Z2 - Z1) / (Z2 + Z1), rel=1e-15)
    assert pb.T == pytest.approx(2 * Z2 / (Z2 + Z1), rel=1e-15)
    shift = pb.c1 * t - pb.d0
    for xi_peak, amp, width in ((-shift, pb.R, pb.b), (r * shift, pb.T, pb.b * r)):
        for s in (0.0, 1.3):
            for off, level in ((0.0, 1.0), (width, 0.5), (-width, 0.5), (2 * width, 1 / 16)):
                x, y = line(pb, np.array([xi_peak + off]), np.array([s]))
                p = pb.exact(x, y, t).p[0]
                assert p == pytest.approx(level * amp * pb.A, rel=1e-9, abs=1e-13)
    # the incident copy has left medium 1: its largest value there is at xi = 0,
    # A 2^-((c1 t - d0)/b)^2 (2^-16 at the defaults)
    x, y = line(pb, np.linspace(-8, -1e-9, 801), 0.0)
    bound = 2.0 ** -((shift / pb.b) ** 2) * pb.A
    assert np.max(np.abs(pb.copies(x, y, t)["incident"])) <= bound * (1 + 1e-9)


def _c(f, z, h):
    """Second-order central difference: truncation h^2 f'''/6."""
    return (f(z + h) - f(z - h)) / (2 * h)


def _residuals(pb, x, y, t, ht, rho, c):
    # hx = c ht would make the differences of a lattice-aligned 1D wave exact (the "magic"
    # step), leaving round-off only; 0.6 c ht keeps them truncation-dominated
    hx = 0.6 * c * ht
    ex = pb.exact
    dp_dt = _c(lambda s: ex(x, y, s).p, t, ht)
    du_dt = _c(lambda s: ex(x, y, s).u, t, ht)
    dv_dt = _c(lambda s: ex(x, y, s).v, t, ht)
    div = _c(lambda s: ex(s, y, t).u, x, hx) + _c(lambda s: ex(x, s, t).v, y, hx)
    dp_dx = _c(lambda s: ex(s, y, t).p, x, hx)
    dp_dy = _c(lambda s: ex(x, s, t).p, y, hx)
    res_c = dp_dt + rho * c**2 * div
    res_m = np.hypot(rho * du_dt + dp_dx, rho * dv_dt + dp_dy)
    return np.max(np.abs(res_c)), np.max(res_m), np.max(np.abs(dp_dt)), np.max(np.abs(dp_dx))


@pytest.mark.parametrize("kw", CASES)
def test_each_medium_satisfies_linear_acoustics(kw):
    """p_t + rho c^2 div u = 0 and rho u_t + grad p = 0 with each medium's rho, c, at points
    in each medium (stencils clear of the interface), while the pulse crosses and after. The
    Gaussian's profile has |f'''| <= 3.3 A/w^3 ... with w its width along xi, so central
    differences at phase steps c ht = 3.4e-3 m (space: 0.6 of it) leave (c ht/w)^2/6 ~ 1e-5 of a term; round-off
    1e-16/(c ht/w) ~ 1e-13. Asserted: below 1e-4 of the terms and falling 4x (3.5-4.5) when
    the step halves, i.e. the residual is the differences' truncation."""
    pb = InterfacePulse(**kw)
    rng = np.random.default_rng(7)
    for medium, sign in ((1, -1.0), (2, 1.0)):
        rho, c = (pb.rho1, pb.c1) if medium == 1 else (pb.rho2, pb.c2)
        width = pb.b * (1.0 if medium == 1 else c / pb.c1)
        xi = sign * rng.uniform(0.05, 3.0 * width + 2.0, 300)
        x, y = line(pb, xi, rng.uniform(-3, 3, 300))
        for t in (pb.d0 / pb.c1, pb.output_times[-1]):
            ht = 1e-5 * pb.c1 / c
            r1 = _residuals(pb, x, y, t, ht, rho, c)
            r2 = _residuals(pb, x, y, t, ht / 2, rho, c)
            assert r1[0] <= 1e-4 * r1[2] and r1[1] <= 1e-4 * r1[3], (medium, t, r1)
            for a, b in ((r1[0], r2[0]), (r1[1], r2[1])):
                assert 3.5 <= a / b <= 4.5, (medium, t, a, b)


def test_equal_media_give_the_free_plane_pulse():
    """rho2 = rho1, c2 = c1: R = 0 and T = 1 exactly, and the fields are the free plane pulse
    A exp(-ln2 (xi + d0 - c1 t)^2/b^2), u = p'/Z1 n, bit for bit."""
    pb = InterfacePulse(rho2=1.0, c2=340.0, phi=30.0)
    assert pb.R == 0.0 and pb.T == 1.0
    rng = np.random.default_rng(3)
    d = pb.domain
    x, y = rng.uniform(d.xmin, d.xmax, 5000), rng.uniform(d.ymin, d.ymax, 5000)
    nx, ny = pb.normal
    for t in (0.0, *pb.output_times):
        e = pb.exact(x, y, t)
        free = pb.A * np.exp(-math.log(2.0) * ((x * nx + y * ny + pb.d0 - pb.c1 * t) / pb.b) ** 2)
        np.testing.assert_array_equal(e.p, free)
        np.testing.assert_array_equal(e.u, free / (pb.rho1 * pb.c1) * nx)
        np.testing.assert_array_equal(e.v, free / (pb.rho1 * pb.c1) * ny)
        np.testing.assert_array_equal(e.rho, free / pb.c1**2)


def _fastest(pb, qx, qy, x, y):
    """First-arrival time from q to x between two half-planes (Fermat), computed independently
    of [E48]: same side in the faster medium 2, the straight line; same side in medium 1, the
    straight line or the head wave along the interface; opposite sides, the refracted path,
    its crossing point by ternary search (the time is convex in it)."""
    c1, c2 = pb.c1, pb.c2
    nx, ny = pb.normal
    xq, xx = qx * nx + qy * ny, x * nx + y * ny
    sq, sx = -qx * ny + qy * nx, -x * ny + y * nx
    direct = np.hypot(qx - x, qy - y)
    two_q, two_x = pb.in_medium2(qx, qy), pb.in_medium2(x, y)
    out = np.where(two_q & two_x, direct / c2, direct / c1)
    one = ~two_q & ~two_x
    if c2 > c1:
        th = math.asin(c1 / c2)
        dq, dxx, ell = -xq, -xx, np.abs(sq - sx)
        head = (dq + dxx) * math.cos(th) / c1 + ell / c2
        ok = one & (ell >= (dq + dxx) * math.tan(th))
        out = np.where(ok, np.minimum(out, head), out)
    cross = two_q != two_x
    lo, hi = np.minimum(sq, sx), np.maximum(sq, sx)
    cq = np.where(two_q, c2, c1)
    cx_ = np.where(two_x, c2, c1)
    f = lambda s: np.hypot(xq, s - sq) / cq + np.hypot(xx, s - sx) / cx_
    for _ in range(60):
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        left = f(m1) < f(m2)
        lo, hi = np.where(left, lo, m1), np.where(left, m2, hi)
    return np.where(cross, f(0.5 * (lo + hi)), out)


def _activation_brute(pb, qx, qy, dt=5e-6):
    """Earliest time on a dt grid up to the last output at which some copy's |argument| <= 3 b
    at q, minus dt (inf: not before then)."""
    ts = np.arange(0.0, pb.output_times[-1] + 2 * dt, dt)
    xi = pb.xi(qx, qy)[:, None]
    c1, d0, w = pb.c1, pb.d0, SUPPORT * pb.b
    two = pb.in_medium2(qx, qy)[:, None]
    args = [np.abs(xi + d0 - c1 * ts), np.abs(-xi + d0 - c1 * ts)]
    cover = np.where(two, np.abs(c1 / pb.c2 * xi + d0 - c1 * ts) <= w,
                     (args[0] <= w) | (args[1] <= w))
    first = np.where(cover.any(axis=1), ts[np.argmax(cover, axis=1)], np.inf)
    return np.maximum(first - dt, 0.0)



def _edge_points(pb) -> tuple[np.ndarray, np.ndarray]:
    """Points every 10 cm along the domain's edges."""
    qx, qy = [], []
    for (ax, ay), (bx, by) in pb.edges():
        n = int(math.ceil(math.hypot(bx - ax, by - ay) / 0.1)) + 1
        s = np.linspace(0, 1, n)
        qx.append(ax + s * (bx - ax))
        qy.append(ay + s * (by - ay))
    return np.concatenate(qx), np.concatenate(qy)


def _border_margins(pb, qx, qy, a):
    """At each output time, 150 sampled points on the border of the error region (a 10 cm
    grid): every edge point's activation a plus its first-arrival time must exceed t less the
    edge sampling's Lipschitz slack (10 cm over the slower speed). Returns the smallest margins,
    the grid X, Y and the slack."""
    d = pb.domain
    X, Y = np.meshgrid(np.arange(d.xmin, d.xmax + 1e-9, 0.1), np.arange(d.ymin, d.ymax + 1e-9, 0.1))
    slack = 0.1 / min(pb.c1, pb.c2)
    worst = []
    for t in pb.output_times:
        m = pb.error_region(X, Y, t)
        assert m.sum() > 200, t
        inner = m.copy()
        inner[1:-1, 1:-1] &= m[:-2, 1:-1] & m[2:, 1:-1] & m[1:-1, :-2] & m[1:-1, 2:]
        border = m & ~inner
        bx, by = X[border], Y[border]
        sel = np.random.default_rng(1).choice(bx.size, min(bx.size, 150), replace=False)
        bx, by = bx[sel], by[sel]
        tau = _fastest(pb, qx[None, :], qy[None, :], bx[:, None], by[:, None])
        reach = a[None, :] + tau
        worst.append(float(np.min(reach) - t))
        assert np.all(reach > t - slack), (t, np.min(reach))
    return worst, X, Y, slack

@pytest.mark.parametrize("kw", CASES + [dict(c2=250.0), dict(rho2=1.0, c2=340.0)])
def test_error_region_is_out_of_reach_of_the_edges(kw):
    """Brute force: edge points q every 10 cm, their activation a(q) from a time grid, the
    exact first-arrival time tau(q, x) from _fastest; every sampled point x on the border of
    the region (where the bound binds) has a(q) + tau(q, x) > t - 10 cm/c (the edge sampling's
    Lipschitz slack, c the slower speed) for all q. The region is non-empty at both output times and, at normal
    lattice-aligned incidence, holds the reflected and transmitted peaks at t2."""
    pb = InterfacePulse(**kw)
    qx, qy = _edge_points(pb)
    a = _activation_brute(pb, qx, qy)
    np.testing.assert_array_less(pb.activation(pb.xi(qx, qy)) - 1e-12, a + 5.1e-6)
    _, X, Y, _ = _border_margins(pb, qx, qy, a)
    if pb.phi == 0.0 and pb.contrast == "moderate" and pb.c2 > pb.c1:
        t = pb.output_times[-1]
        shift = pb.c1 * t - pb.d0
        px = np.array([-shift, shift * pb.c2 / pb.c1])
        assert np.all(pb.error_region(px, np.zeros(2), t))
    np.testing.assert_array_equal(pb.error_region(X, Y), pb.error_region(X, Y, pb.output_times[-1]))


def test_point_counts_stay_affordable():
    """A dx = 0.03 lattice of the moderate case holds at most 350 000 points (both angles)."""
    for phi in (0.0, 30.0):
        xs, ys = InterfacePulse(phi=phi).domain.lattice(0.03)
        assert xs.size * ys.size <= 350_000


def test_registered_declared_and_described():
    pb = get_problem("interface", phi=30.0, contrast="air-water")
    assert isinstance(pb, InterfacePulse) and "interface" in PROBLEMS
    (reg,) = pb.geometry.regions
    assert (reg.medium.rho0, reg.medium.c0) == (1000.0, 1480.0)
    assert (pb.medium.rho0, pb.medium.c0) == (1.2, 343.0)
    nx, ny = pb.normal
    rho, c = pb.geometry.medium_at(np.array([-nx, nx]), np.array([-ny, ny]), pb.medium)
    assert list(rho) == [1.2, 1000.0] and list(c) == [343.0, 1480.0]
    desc = pb.describe()
    for k, v in dict(problem="interface", phi=30.0, contrast="air-water", rho1=1.2, c1=343.0,
                     rho2=1000.0, c2=1480.0, A=1.0, b=0.5).items():
        assert desc[k] == v, k
    assert desc["output_times"] == list(pb.output_times) and pb.t_end == pb.output_times[-1]
    assert pb.boundary.edges == "truncated" and pb.boundary.driven_x_max is None
    assert set(CONTRASTS) == {"moderate", "air-water"}
    e0 = pb.initial(*line(pb, np.array([-pb.d0]), np.array([0.0])))
    assert e0.p[0] == pytest.approx(pb.A, rel=1e-12)


@pytest.mark.parametrize("kw, text", [
    (dict(contrast="water"), "valid choices: moderate, air-water"),
    (dict(contrast=None), "valid choices: moderate, air-water"),
    (dict(phi=math.nan), "phi must be a finite number"),
    (dict(c2=-1.0), "c2 must be positive"),
    (dict(rho1=0.0), "rho1 must be positive"),
    (dict(b=math.inf), "b must be a finite number"),
    (dict(A=0.0), "A must be non-zero"),
    (dict(rho2=True), "rho2 must be a finite number"),
])
def test_bad_parameters_are_refused(kw, text):
    with pytest.raises(ValueError, match=text):
        InterfacePulse(**kw)


def test_a_form_a_method_lacks_is_refused_clearly(capsys, tmp_path):
    """csph has its own corrected momentum: `harness run` with sph's number-density form exits
    2 naming the valid choice, before any work (the methods' media: tests/accuracy/test_media.py)."""
    assert main(["run", "--problem", "interface", "--methods", "csph", "--momentum",
                 "number-density", "--out", str(tmp_path / "o")]) == 2
    assert "valid for csph: standard" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------- oblique incidence [E60]-[E63]

OBLIQUE = [dict(incidence=20.0), dict(incidence=20.0, phi=30.0)]


def _snell(kw):
    """theta_t, R and T from independent formulas: Snell by numpy's arcsin, R from the
    normal impedances Z/cos theta (R = (Z2/ct - Z1/ci)/(Z2/ct + Z1/ci)), T = 1 + R."""
    rho1, c1, rho2, c2 = CONTRASTS[kw.get("contrast", "moderate")]
    c2 = kw.get("c2", c2)
    rho2 = kw.get("rho2", rho2)
    ti = np.deg2rad(kw.get("incidence", 0.0))
    tt = np.arcsin(c2 / c1 * np.sin(ti))
    za, zb = rho1 * c1 / np.cos(ti), rho2 * c2 / np.cos(tt)
    R = (zb - za) / (zb + za)
    return tt, R, 1.0 + R


@pytest.mark.parametrize("kw", OBLIQUE)
def test_oblique_continuity_at_the_interface(kw):
    """At 20 degrees on the moderate contrast: on xi = 0 (every sigma of the domain, 41 times
    while the pulse crosses the origin) p' and u.n of medium 1 (incident + reflected) equal
    those of medium 2 (transmitted) to 1e-12 relative (Snell makes the three arguments agree
    along the line; R, T [E60] the amplitudes); through exact() too, on lattice-aligned
    interface points at phi = 0 (xi exactly 0). The tangential velocity jumps (a fluid
    interface slips)."""
    pb = InterfacePulse(**kw)
    ci, si, ct, st = pb.angles
    d = pb.domain
    sig = np.linspace(-max(-d.ymin, d.ymax, -d.xmin, d.xmax), max(d.ymax, d.xmax), 3001)
    worst = [0.0, 0.0]
    for t in np.linspace((pb.d0 - 3 * pb.b) / pb.c1, (pb.d0 + 3 * pb.b) / pb.c1, 41):
        k = pb.copies_frame(np.zeros_like(sig), sig, t)
        p1, p2 = k["incident"] + k["reflected"], k["transmitted"]
        u1, u2 = (k["incident"] - k["reflected"]) * ci / pb.Z1, k["transmitted"] * ct / pb.Z2
        ep = np.max(np.abs(p1 - p2)) / np.max(np.abs(p2))
        eu = np.max(np.abs(u1 - u2)) / np.max(np.abs(u2))
        worst = [max(worst[0], ep), max(worst[1], eu)]
        if pb.phi == 0.0:
            x, y = np.zeros_like(sig), sig  # xi = x = 0 exactly
            e = pb.exact(x, y, t)
            assert np.all(pb.xi(x, y) == 0.0) and np.all(pb.in_medium2(x, y))
            np.testing.assert_allclose(e.p, p2, rtol=0, atol=1e-12 * np.max(np.abs(p2)))
            np.testing.assert_allclose(e.u, u2, rtol=0, atol=1e-12 * np.max(np.abs(u2)))
            xm = np.full_like(sig, -1e-300)  # the medium-1 limit: exact() of medium 1
            em = pb.exact(xm, y, t)
            assert not np.any(pb.in_medium2(xm, y))
            np.testing.assert_allclose(em.p, e.p, rtol=0, atol=1e-12 * np.max(np.abs(p2)))
            np.testing.assert_allclose(em.u, e.u, rtol=0, atol=1e-12 * np.max(np.abs(u2)))
    print(f"oblique continuity {kw}: max rel |dp'| {worst[0]:.2e}, |d u.n| {worst[1]:.2e}")
    assert worst[0] <= 1e-12 and worst[1] <= 1e-12


@pytest.mark.parametrize("kw", OBLIQUE + [dict(incidence=20.0, c2=250.0),
                                          dict(incidence=10.0, contrast="air-water")])
def test_oblique_snell_and_coefficients(kw):
    """Snell (sin theta_t/c2 = sin theta_i/c1: the trace velocity along the interface matches,
    to round-off), R and T [E60] against the independent _snell, energy flux conserved
    (ci (1 - R^2)/Z1 = ct T^2/Z2), directions unit and mirrored, u = p'/(rho c) k per copy."""
    pb = InterfacePulse(**kw)
    ci, si, ct, st = pb.angles
    tt, R, T = _snell(kw)
    assert si / pb.c1 == pytest.approx(st / pb.c2, rel=1e-15)
    assert math.asin(st) == pytest.approx(tt, rel=1e-14)
    assert pb.R == pytest.approx(R, rel=1e-13, abs=1e-15)
    assert pb.T == pytest.approx(T, rel=1e-13)
    assert pb.T == pytest.approx(1.0 + pb.R, rel=1e-15)
    assert ci * (1 - pb.R**2) / pb.Z1 == pytest.approx(ct * pb.T**2 / pb.Z2, rel=1e-13)
    k = pb.directions
    nx, ny = pb.normal
    for v in k.values():
        assert math.hypot(*v) == pytest.approx(1.0, rel=1e-15)
    assert k["incident"][0] * nx + k["incident"][1] * ny == pytest.approx(ci, rel=1e-15)
    assert k["reflected"][0] * nx + k["reflected"][1] * ny == pytest.approx(-ci, rel=1e-15)
    # a point in each medium, on each copy's centre line at t2, away from the other copies
    t = pb.output_times[-1]
    for name, Z, amp, sgn in (("reflected", pb.Z1, pb.R, -1), ("transmitted", pb.Z2, pb.T, 1)):
        (px, py) = pb.peak_points()[1]
        j = 0 if name == "reflected" else 1
        e = pb.exact(px[j:j + 1], py[j:j + 1], t)
        kx, ky = k[name]
        inc = pb.copies(px[j:j + 1], py[j:j + 1], t)["incident"][0] if sgn < 0 else 0.0
        assert e.p[0] - inc == pytest.approx(amp * pb.A, rel=1e-12)
        assert e.u[0] - inc / pb.Z1 * k["incident"][0] == pytest.approx(amp / Z * kx, rel=1e-9,
                                                                         abs=1e-15)
        assert e.v[0] - inc / pb.Z1 * k["incident"][1] == pytest.approx(amp / Z * ky, rel=1e-9,
                                                                         abs=1e-15)
    print(f"snell {kw}: theta_t {math.degrees(math.asin(st)):.6f} deg, R {pb.R:.16f}, "
          f"T {pb.T:.16f}; independent R {R:.16f}")


def test_moderate_20_degrees_hard_coded():
    """Closed-form values at 20 degrees, moderate contrast (computed by hand from
    sin theta_t = 1.5 sin 20 = 0.513030, cos 0.858372; R = (1020 ci - 340 ct)/(1020 ci + 340 ct))."""
    pb = InterfacePulse(incidence=20.0)
    assert math.degrees(math.asin(pb.angles[3])) == pytest.approx(30.8659, abs=1e-4)
    assert pb.R == pytest.approx(0.53317, abs=1e-5) and pb.T == pytest.approx(1.53317, abs=1e-5)


@pytest.mark.parametrize("kw", CASES)
def test_default_incidence_is_the_normal_incidence_case(kw):
    """incidence 0 (the default) is [E45]-[E49] bit for bit: the same fields as InterfacePulse
    without it, and as [E45]'s formula written out here; R and T [E46] exactly; the same domain,
    output times and error region; describe() only gains ``incidence: 0.0``. The oblique
    activation [E61] agrees with [E47] there (to round-off) and the piecewise bound [E61] is no lower than
    [E48] (finer pieces, distances to pieces >= to lines)."""
    pb, p0 = InterfacePulse(**kw), InterfacePulse(**kw, incidence=0.0)
    assert pb == p0 and pb.incidence == 0.0 and pb.describe()["incidence"] == 0.0
    assert pb.R == (pb.Z2 - pb.Z1) / (pb.Z2 + pb.Z1) and pb.T == 2 * pb.Z2 / (pb.Z2 + pb.Z1)
    assert pb.domain == p0.domain and pb.output_times == p0.output_times
    d = pb.domain
    rng = np.random.default_rng(11)
    x, y = rng.uniform(d.xmin, d.xmax, 3000), rng.uniform(d.ymin, d.ymax, 3000)
    nx, ny = pb.normal
    xi = x * nx + y * ny
    g = lambda s: pb.A * np.exp(-math.log(2.0) * (s / pb.b) ** 2)
    two = pb.in_medium2(x, y)
    for t in (0.0, *pb.output_times):
        e = pb.exact(x, y, t)
        pi, pr = g(xi + pb.d0 - pb.c1 * t), pb.R * g(-xi + pb.d0 - pb.c1 * t)
        pt = pb.T * g((pb.c1 / pb.c2) * xi + pb.d0 - pb.c1 * t)
        p = np.where(two, pt, pi + pr)
        un = np.where(two, pt / pb.Z2, (pi - pr) / pb.Z1)
        np.testing.assert_array_equal(e.p, p)
        np.testing.assert_array_equal(e.u, un * nx)
        np.testing.assert_array_equal(e.v, un * ny)
        np.testing.assert_array_equal(e.rho, p / np.where(two, pb.c2, pb.c1) ** 2)
    X, Y = np.meshgrid(np.arange(d.xmin, d.xmax + 1e-9, 0.2), np.arange(d.ymin, d.ymax + 1e-9, 0.2))
    for t in pb.output_times:
        np.testing.assert_array_equal(pb.error_region(X, Y, t), p0.error_region(X, Y, t))
    # the same formula in another operation order: equal to round-off
    np.testing.assert_allclose(pb.activation_at(x, y), pb.activation(xi), rtol=1e-14, atol=0)
    pieces = pb._bound(X, Y, pb.edge_pieces(), pb._piece_minima, True)
    assert np.all(pieces >= pb.arrival_bound(X, Y) - 1e-15)


@pytest.mark.parametrize("kw, text", [
    (dict(contrast="air-water", incidence=20.0), "critical angle asin\\(c1/c2\\) = 13.4"),
    (dict(incidence=41.9), "critical angle asin\\(c1/c2\\) = 41.81"),
    (dict(incidence=60.0), "beyond the critical angle"),
    (dict(incidence=-5.0), "incidence must be in \\[0, 90\\)"),
    (dict(incidence=90.0, c2=250.0), "incidence must be in \\[0, 90\\)"),
    (dict(incidence=math.nan), "incidence must be a finite number"),
])
def test_oblique_refusals(kw, text):
    """At or beyond the critical angle (total reflection: evanescent transmission and a
    Hilbert-phase-shifted reflection, not plane copies) and outside [0, 90) degrees."""
    with pytest.raises(ValueError, match=text):
        InterfacePulse(**kw)


def _activation_brute_oblique(pb, qx, qy, dt=5e-6):
    """As _activation_brute, with each copy's argument k . q built here from the angles
    (numpy's arcsin for Snell): earliest time on a dt grid at which a copy present at q has
    |argument| <= 3 b, minus dt."""
    ts = np.arange(0.0, pb.output_times[-1] + 2 * dt, dt)
    ti = np.deg2rad(pb.incidence)
    tt = np.arcsin(pb.c2 / pb.c1 * np.sin(ti))
    ph = np.deg2rad(pb.phi)
    n, tau = np.array([np.cos(ph), np.sin(ph)]), np.array([-np.sin(ph), np.cos(ph)])
    ki, kt = np.cos(ti) * n + np.sin(ti) * tau, np.cos(tt) * n + np.sin(tt) * tau
    kr = ki - 2 * (ki @ n) * n
    dot = lambda k: (qx * k[0] + qy * k[1])[:, None]
    c1, d0, w = pb.c1, pb.d0, SUPPORT * pb.b
    two = pb.in_medium2(qx, qy)[:, None]
    cov1 = (np.abs(dot(ki) + d0 - c1 * ts) <= w) | (np.abs(dot(kr) + d0 - c1 * ts) <= w)
    cov2 = np.abs(c1 / pb.c2 * dot(kt) + d0 - c1 * ts) <= w
    cover = np.where(two, cov2, cov1)
    first = np.where(cover.any(axis=1), ts[np.argmax(cover, axis=1)], np.inf)
    return np.maximum(first - dt, 0.0)


@pytest.mark.parametrize("kw", OBLIQUE + [dict(incidence=20.0, c2=250.0),
                                          dict(incidence=20.0, rho2=1.0, c2=340.0)])
def test_oblique_error_region_is_out_of_reach_of_the_edges(kw):
    """[E61] against brute force, as for normal incidence: edge points every 10 cm, their
    activation from a time grid (within one step of activation_at), exact first arrivals
    from _fastest; on the region's border at both output times every a(q) + tau(q, x) exceeds
    t - 10 cm/c_slow. The region holds the copies' cores on the normal through the origin
    [E63]: at t1 the incident/transmitted centre within +-b of the origin along k_i, at t2 the
    reflected and transmitted centres, +-b along their k and +-2 b along their fronts."""
    pb = InterfacePulse(**kw)
    d = pb.domain
    qx, qy = _edge_points(pb)
    a = _activation_brute_oblique(pb, qx, qy)
    act = pb.activation_at(qx, qy)
    fin = np.isfinite(a)
    assert np.all(act[~fin] > pb.output_times[-1])  # the grid stops at t2
    assert np.all(act[fin] <= a[fin] + 5.1e-6) and np.all(act[fin] >= a[fin] - 1e-12)
    worst, X, Y, slack = _border_margins(pb, qx, qy, a)
    k = pb.directions
    nx, ny = pb.normal
    ci, _, ct, _ = pb.angles
    s2 = pb.c1 * pb.output_times[-1] - pb.d0
    r = pb.c2 / pb.c1
    cores = [(pb.output_times[0], np.zeros(2), k["incident"], 1.0),
             (pb.output_times[0], np.zeros(2), k["transmitted"], r),
             (pb.output_times[-1], -s2 / ci * np.array(pb.normal), k["reflected"], 1.0),
             (pb.output_times[-1], r * s2 / ct * np.array(pb.normal), k["transmitted"], r)]
    for t, c, (kx, ky), width in cores:
        along, across = np.meshgrid(np.linspace(-1, 1, 5) * pb.b * width,
                                    np.linspace(-2, 2, 9) * pb.b)
        px = c[0] + along * kx - across * ky
        py = c[1] + along * ky + across * kx
        assert np.all(pb.error_region(px, py, t)), (t, c)
    print(f"oblique region {kw}: domain {d}; min over border of a + tau - t: "
          f"{worst[0] * 1e3:.3f} ms at t1, {worst[1] * 1e3:.3f} ms at t2 (slack allowed "
          f"{slack * 1e3:.3f} ms); region at t2 {pb.error_region(X, Y).mean():.1%} of the domain")


@pytest.mark.parametrize("kw", OBLIQUE)
def test_oblique_each_medium_satisfies_linear_acoustics(kw):
    """As test_each_medium_satisfies_linear_acoustics for the oblique copies [E60]: residuals
    below 1e-4 of the terms, falling 4x when the steps halve."""
    test_each_medium_satisfies_linear_acoustics(kw)

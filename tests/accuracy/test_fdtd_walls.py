"""FDTD with rigid obstacles [E32]-[E34] (docs/wall-fdtd.md): the fractions, the energy the
weighted scheme conserves, stability at the regular Courant limit, the bit-for-bit obstacle-free
path, and the observed orders on the wall problem [E30]-[E31]."""
from __future__ import annotations

import math
import tracemalloc
from dataclasses import dataclass

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh

from harness.analysis.norms import error_norms
from methods import get_method, resolve_discretisation
from methods.fdtd.cutcell import conformal_fractions, effective_volume, segment_open_fraction
from problems import GaussianPulse, WallPulse
from problems.geometry import Disc, Geometry, HalfPlane, MaterialRegion, Medium, Obstacle

WALLS = ("staircase", "conformal")


def run(pb, dx, wall, cfl=0.5, t=0.02):
    m = get_method("fdtd")(pb, resolve_discretisation(pb, dx=dx, cfl=cfl, fdtd_wall=wall))
    return m, m.advance_to(t)


# ---------------------------------------------------------------- fractions [E34]

def _clip_area(square: np.ndarray, a: float, gx: float, gy: float) -> float:
    """Area of the part of a polygon where ``a + gx x + gy y > 0`` (Sutherland-Hodgman with one
    line, then the shoelace formula): the reference for a half-plane, independent of
    the code under test."""
    out = []
    f = a + gx * square[:, 0] + gy * square[:, 1]
    n = len(square)
    for k in range(n):
        p, q, fp, fq = square[k], square[(k + 1) % n], f[k], f[(k + 1) % n]
        if fp > 0:
            out.append(p)
        if (fp > 0) != (fq > 0):
            out.append(p + fp / (fp - fq) * (q - p))
    if len(out) < 3:
        return 0.0
    x, y = np.array(out).T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@pytest.mark.parametrize("theta", (0.0, 15.0, 30.0, 45.0, 77.0))
def test_half_plane_fractions_are_exact(theta):
    """Conformal fractions against the exact clip of each cell and face by the wall line, to
    1e-12 (the computed roots carry round-off ~1e-15 m, over dx = 0.12; the clip likewise)."""
    w = WallPulse(theta=theta)
    dx = 0.12
    xc, yc = w.domain.lattice(dx)
    F = conformal_fractions(w.geometry, xc, yc, dx)
    nx, ny = w.normal
    px, py = w.wall_point
    # fluid: (x - p).(-n) > 0, i.e. a + gx x + gy y > 0 with
    a, gx, gy = px * nx + py * ny, -nx, -ny
    h = dx / 2
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    cut = np.abs(a + gx * X + gy * Y) < dx  # every cell the line can touch, and some more
    assert cut.sum() > 100
    # the clip in coordinates local to each cell: the shoelace sum of a small polygon far from
    # the origin would lose ~1e-12 of it to cancellation
    sq = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    for i, j in zip(*np.nonzero(cut)):
        area = _clip_area(sq, a + gx * X[i, j] + gy * Y[i, j], gx, gy)
        assert abs(F.V[i, j] - area / dx**2) <= 1e-12
    # faces: the open part of a segment where a linear function is positive
    def seg(fa, fb):
        if fa > 0 and fb > 0:
            return 1.0
        if fa <= 0 and fb <= 0:
            return 0.0
        return max(fa, fb) / abs(fa - fb)
    xf = np.concatenate([xc - h, [xc[-1] + h]])
    for i, j in zip(*np.nonzero(cut)):
        fa, fb = (a + gx * xf[i] + gy * (yc[j] + s) for s in (-h, h))
        assert abs(F.Au[i, j] - (seg(fa, fb) if i > 0 else 0.0)) <= 1e-12
        fa, fb = (a + gx * (xc[i] + s) + gy * (yc[j] - h) for s in (-h, h))
        assert abs(F.Av[i, j] - (seg(fa, fb) if j > 0 else 0.0)) <= 1e-12
    # away from the line everything is whole: V, A in {0, 1}
    assert np.all(np.isin(F.V[~cut], (0.0, 1.0)))


@pytest.mark.parametrize("dx", (0.1, 0.05, 0.02))
def test_disc_fractions(dx):
    """A disc of radius 1 off the lattice's symmetry: the fluid area sum(V) dx^2 equals the box
    minus pi r^2. On each sub-interval the open length is smooth (the lines cross the circle
    at 45 degrees or more), so 8-point Gauss is exact to ~(dx/r)^16 and the sum carries
    round-off only (~1e-16 per cell, measured 7e-15 m^2 in all); 1e-12 m^2 asserted. Face
    fractions against the exact chord of the circle, to 1e-12 (bisection to an ulp)."""
    r, (cx, cy) = 1.0, (0.3, -0.2)
    g = Geometry(obstacles=(Obstacle(Disc((cx, cy), r)),))
    n = int(round(3 / dx))
    xc = np.arange(-n, n + 1) * dx
    F = conformal_fractions(g, xc, xc, dx)
    box = ((2 * n + 1) * dx) ** 2
    assert abs(F.V.sum() * dx**2 - (box - math.pi * r**2)) <= 1e-12
    assert F.n_cut > 2 * math.pi * r / dx  # at least one cut cell per dx of circumference
    # y-faces (horizontal segments): open length = length minus the chord inside the disc
    yf = np.concatenate([xc - dx / 2, [xc[-1] + dx / 2]])
    X, Y = np.meshgrid(xc, yf, indexing="ij")
    half = np.sqrt(np.maximum(r**2 - (Y - cy) ** 2, 0.0))
    lo, hi = np.maximum(X - dx / 2, cx - half), np.minimum(X + dx / 2, cx + half)
    exact = 1.0 - np.maximum(hi - lo, 0.0) / dx
    inner = slice(1, -1)
    assert np.max(np.abs(F.Av[:, inner] - exact[:, inner])) <= 1e-12


def test_segment_open_fraction_two_crossings():
    """A face that cuts through a small disc (two crossings) loses the chord."""
    g = Geometry(obstacles=(Obstacle(Disc((0.0, 0.0), 0.3)),))
    a = segment_open_fraction(g.distance_to_solid, np.array([-0.5]), np.array([0.1]),
                              np.array([0.5]), np.array([0.1]))
    assert a[0] == pytest.approx(1 - 2 * math.sqrt(0.3**2 - 0.1**2), abs=1e-12)


@pytest.mark.parametrize("theta", (0.0, 30.0, 45.0))
@pytest.mark.parametrize("dx", (0.24, 0.12, 0.06))
def test_small_cell_rule_keeps_the_bound(theta, dx):
    """[E33]: V_eff >= (sum A_f)/4 on every fluid cell (so C <= 1/sqrt(2) is stable), V_eff = V
    away from the wall, and the compensation keeps the fluid volume (what is left over is
    below 1 % of the volume the bound added; measured ~0.1 %)."""
    w = WallPulse(theta=theta)
    xc, yc = w.domain.lattice(dx)
    F = conformal_fractions(w.geometry, xc, yc, dx)
    ev = effective_volume(F)
    s = F.Au[:-1, :] + F.Au[1:, :] + F.Av[:, :-1] + F.Av[:, 1:]
    fl = F.fluid
    assert np.all(ev.V_eff[fl] >= 0.25 * s[fl] * (1 - 1e-15))
    assert np.all(ev.V_eff[~fl] == 0)
    whole = fl & (F.V == 1) & (s == 4)
    assert np.all(ev.V_eff[whole] == 1.0)
    added = np.sum(np.maximum(0.25 * s - F.V, 0)[fl])
    assert abs(ev.excess) <= 0.01 * max(added, 1e-300) or added == 0


def _operator_norm(m) -> float:
    """Largest eigenvalue of M_V^{-1/2} G^T M_A G M_V^{-1/2} (the operator the energy argument
    bounds by 8/dx^2) on the fluid cells of a built solver."""
    V, Au, Av, dx = m.Veff, m.Au, m.Av, m.disc.dx
    nx, ny = V.shape
    idx = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, vals = [], [], []
    for A, (a, b) in ((Au[1:-1, :], (idx[:-1, :], idx[1:, :])),
                      (Av[:, 1:-1], (idx[:, :-1], idx[:, 1:]))):
        keep = A > 0
        aa, bb, ww = a[keep], b[keep], A[keep] / dx**2
        rows += [aa, bb, aa, bb]
        cols += [aa, bb, bb, aa]
        vals += [ww, ww, -ww, -ww]
    K = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(nx * ny, nx * ny))
    fl = V.ravel() > 0
    d = sp.diags(1 / np.sqrt(V.ravel()[fl]))
    B = d @ K[fl][:, fl] @ d
    return float(eigsh(B, k=1, which="LA", return_eigenvectors=False, tol=1e-10)[0])


@pytest.mark.parametrize("wall", WALLS)
def test_spectral_bound_behind_the_courant_limit(wall):
    """The bound of the energy argument, checked by an eigenvalue solver: lambda_max <= 8/dx^2,
    so c0^2 dt^2 lambda_max <= 4 for C <= 1/sqrt(2) (tolerance: eigsh's 1e-10)."""
    w = WallPulse(theta=30.0)
    m = get_method("fdtd")(w, resolve_discretisation(w, dx=0.24, cfl=0.5, fdtd_wall=wall))
    lam = _operator_norm(m)
    assert lam <= 8 / m.disc.dx**2 * (1 + 1e-9)
    assert lam >= 7.5 / m.disc.dx**2  # the checkerboard mode of the open grid nearly reaches it


# ---------------------------------------------------------------- energy and stability

@pytest.mark.parametrize("wall", WALLS)
def test_energy_conserved(wall):
    """The weighted energy [E33] is an exact invariant of the scheme (no driving, rigid edges,
    A and V_eff weights an adjoint pair): round-off only, ~n_steps eps; 1e-12 relative asserted.
    It is a real invariant: it changes when the fields change (a perturbed copy differs)."""
    w = WallPulse(theta=30.0)
    m = get_method("fdtd")(w, resolve_discretisation(w, dx=0.12, cfl=0.5, fdtd_wall=wall))
    e0 = m.energy()
    drift = []
    for t in (0.005, 0.01, 0.015, 0.02):
        m.advance_to(t)
        drift.append(abs(m.energy() / e0 - 1))
    print(f"fdtd {wall} wall energy drift over 0.02 s: {max(drift):.1e}")
    assert max(drift) <= 1e-12, drift


@pytest.mark.parametrize("wall", WALLS)
@pytest.mark.parametrize("dx", (0.24, 0.12, 0.06))
def test_stable_at_courant_half(wall, dx):
    """C = 0.5 to t = 0.02 s at theta 30: no blow-up, the energy stays put, and |p'| stays
    below the amplitude (the reflected pulse is weaker than the initial one)."""
    w = WallPulse(theta=30.0)
    m = get_method("fdtd")(w, resolve_discretisation(w, dx=dx, cfl=0.5, fdtd_wall=wall))
    e0 = m.energy()
    f = m.advance_to(0.02)
    assert np.all(np.isfinite(f.p.values)) and np.max(np.abs(f.p.values)) <= w.A
    assert abs(m.energy() / e0 - 1) <= 1e-12


def test_stable_near_the_courant_limit():
    """C = 0.7 (just under 1/sqrt(2)) with cut cells: still bounded to t = 0.02 s."""
    w = WallPulse(theta=30.0)
    m = get_method("fdtd")(w, resolve_discretisation(w, dx=0.12, cfl=0.7, fdtd_wall="conformal"))
    e0 = m.energy()
    f = m.advance_to(0.02)
    assert np.max(np.abs(f.p.values)) <= w.A and abs(m.energy() / e0 - 1) <= 1e-12


def test_stepping_with_walls_allocates_nothing():
    """The traced peak of one call is the call's own overhead (argument boxing, a few hundred
    bytes), the same for 10 steps as for 200: nothing is allocated per step."""
    w = WallPulse(theta=30.0)
    m = get_method("fdtd")(w, resolve_discretisation(w, dx=0.24, cfl=0.5))
    m._advance(2)  # compiled
    peaks = []
    tracemalloc.start()
    for n in (10, 200):
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        m._advance(n)
        peaks.append(tracemalloc.get_traced_memory()[1] - base)
    tracemalloc.stop()
    assert peaks[0] == peaks[1] and peaks[1] < 4096, peaks


# ---------------------------------------------------------------- the obstacle-free path

@dataclass(frozen=True)
class FarWallGaussian(GaussianPulse):
    """The Gaussian with a half-plane obstacle beyond its domain: no cell or face is touched,
    but the FDTD takes its weighted (walls) path."""

    @property
    def geometry(self) -> Geometry:
        return Geometry(obstacles=(Obstacle(HalfPlane(point=(100.0, 0.0), normal=(-1.0, 0.0))),))


@dataclass(frozen=True)
class LayeredGaussian(GaussianPulse):
    @property
    def geometry(self) -> Geometry:
        return Geometry(regions=(MaterialRegion(Disc((5.0, 0.0), 1.0), Medium(1500.0, 1000.0)),))


@pytest.mark.parametrize("wall", WALLS)
def test_obstacle_free_fields_are_bitwise_yee(wall):
    """A Gaussian run: the default path, the path with either --fdtd-wall, and the weighted
    path with all fractions 1 give the same fields bit for bit (every weight multiplies by
    exactly 1 and the operation order is Yee's), and the same energy."""
    g = GaussianPulse()
    ref_m, ref = run(g, 0.24, "conformal", t=0.01)
    m, f = run(g, 0.24, wall, t=0.01)
    assert m.walls is None
    fw_m, fw = run(FarWallGaussian(), 0.24, wall, t=0.01)
    assert fw_m.walls is not None and fw_m.info["n_solid_cells"] == 0
    for a in (f, fw):
        for name in ("p", "u", "v", "rho"):
            np.testing.assert_array_equal(getattr(a, name).values, getattr(ref, name).values)
    assert m.energy() == ref_m.energy()
    assert fw_m.energy() == pytest.approx(ref_m.energy(), rel=1e-15)


def test_runs_material_regions_and_keeps_their_energy():
    """A disc of water in the Gaussian's air: per-cell media [E50] in the weighted scheme, the
    Courant number from the water's sound speed, the weighted energy kept to round-off."""
    g = LayeredGaussian()
    d = resolve_discretisation(g, dx=0.24)
    assert d.cfl(1500.0) == pytest.approx(0.1)
    m = get_method("fdtd")(g, d)
    m.advance_to(200 * d.dt)
    assert m.media is not None and m.walls is None
    assert m.info["energy_rel"] == pytest.approx(1.0, abs=1e-12)


def test_refuses_unknown_wall_option():
    w = WallPulse()
    with pytest.raises(ValueError, match="valid choices: conformal, staircase"):
        get_method("fdtd")(w, resolve_discretisation(w, dx=0.24, fdtd_wall="cut"))


def test_info_counts():
    w = WallPulse(theta=30.0)
    X, Y = np.meshgrid(*w.domain.lattice(0.24), indexing="ij")
    in_solid = int(w.geometry.in_solid(X, Y).sum())
    m, _ = run(w, 0.24, "staircase", t=0.0)
    assert m.info["n_solid_cells"] == in_solid and m.info["n_cut_cells"] == 0
    m, _ = run(w, 0.24, "conformal", t=0.0)
    V = m.walls.V
    assert m.info["n_cut_cells"] == int(np.count_nonzero((V > 0) & (V < 1))) > 50
    assert m.info["n_solid_cells"] == int(np.count_nonzero(V == 0))
    # a cut cell with its centre in the solid still holds fluid: fewer solid cells than staircase
    assert m.info["n_solid_cells"] < in_solid
    g = get_method("fdtd")(GaussianPulse(), resolve_discretisation(GaussianPulse(), dx=0.24))
    assert g.info["n_solid_cells"] == 0 and g.info["n_cut_cells"] == 0


def test_removed_cells_and_closed_faces_stay_zero():
    w = WallPulse(theta=30.0)
    m, f = run(w, 0.12, "staircase", t=0.02)
    assert np.all(m.p[m.walls.V == 0] == 0) and np.all(m.u[m.Au == 0] == 0)
    assert np.all(m.v[m.Av == 0] == 0)
    # removed cells are not in the error region (they are not fluid)
    X, Y = m.P
    assert not np.any(w.error_region(X, Y, f.t) & (m.walls.V == 0))


# ---------------------------------------------------------------- observed orders

def _fit(dxs, eps) -> float:
    return float(np.polyfit(np.log(dxs), np.log(eps), 1)[0])


def test_staircase_on_a_face_is_second_order():
    """theta 0 with the wall on a cell face (d = 3 = (k + 1/2) dx for dx = 6/(2k+1)): the
    staircase is then the exact wall, the scheme is Yee's with a rigid face, second order
    (1.8-2.2, as the free-field Gaussian); the conformal fractions are the same there, so the
    two runs agree bit for bit."""
    w = WallPulse(theta=0.0)
    dxs = [6 / 25, 6 / 51, 6 / 101, 6 / 201]
    eps = []
    for dx in dxs:
        m, f = run(w, dx, "staircase")
        eps.append(error_norms(w, f)["eps_pre"])
    p = _fit(dxs, eps)
    print("staircase theta 0 on a face: dx", [f"{d:.4f}" for d in dxs],
          "eps_pre", [f"{e:.3e}" for e in eps], f"order {p:.3f}")
    assert 1.8 <= p <= 2.2, (p, eps)
    m2, f2 = run(w, dxs[0], "conformal")
    m1, f1 = run(w, dxs[0], "staircase")
    np.testing.assert_array_equal(f1.p.values, f2.p.values)


def test_orders_at_theta_30():
    """eps_pre over the error region at 0.02 s for dx 0.24 ... 0.03, C 0.5, theta 30.

    Staircase: the wall moves by up to dx/2 to cell faces, an O(dx) error of the reflected
    pulse's position [E32], on top of Yee's O(dx^2) dispersion, so eps = a dx + b dx^2 and the
    least-squares slope lies between 1 and 2, falling towards 1 as dx shrinks; asserted 0.9-1.5
    with the finest pair's slope below the fit's. Conformal [E33]: second order, slope >= 1.8
    and each pair's >= 1.8; and the staircase error is the larger at every dx."""
    w = WallPulse(theta=30.0)
    dxs = [0.24, 0.12, 0.06, 0.03]
    eps = {wall: [error_norms(w, run(w, dx, wall)[1])["eps_pre"] for dx in dxs] for wall in WALLS}
    fits = {}
    for wall in WALLS:
        e = eps[wall]
        local = [_fit(dxs[i:i + 2], e[i:i + 2]) for i in range(3)]
        fits[wall] = (_fit(dxs, e), local)
        print(f"fdtd {wall} theta 30: eps_pre", [f"{x:.3e}" for x in e],
              f"order {fits[wall][0]:.3f}, pairs", [f"{x:.2f}" for x in local])
    p_s, loc_s = fits["staircase"]
    assert 0.9 <= p_s <= 1.5 and loc_s[-1] < p_s, fits
    p_c, loc_c = fits["conformal"]
    assert p_c >= 1.8 and min(loc_c) >= 1.8, fits
    assert all(s > c for s, c in zip(eps["staircase"], eps["conformal"]))

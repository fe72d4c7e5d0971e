"""SPH and CSPH rigid walls [E35]-[E37] on the `wall` problem: mirror ghosts against the
symmetric free problem, layouts that keep out of the solid, corrected operators up to the
wall, stability and energy."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from harness.analysis.norms import error_norms
from methods import get_method, resolve_discretisation
from methods.sph.wall_layouts import FITTED_LAYERS
from problems import Domain, get_problem
from problems.geometry import Geometry
from problems.wall import WallPulse


@dataclass(frozen=True)
class PulseAndImage(WallPulse):
    """The wall problem's pulse and its image with no wall, on the domain mirrored across
    the wall line (theta 0): the symmetric free problem the mirror wall must reproduce."""

    @property
    def geometry(self) -> Geometry:
        return Geometry()

    @property
    def domain(self) -> Domain:
        w = self.half_width
        return Domain(-w, 2 * self.d + w, -w, w)


def _by_position(x, y, dx, *fields):
    """Fields keyed by lattice index (positions move by ~1e-6 dx: rounding finds the node)."""
    key = np.round(x / dx).astype(np.int64) * 100000 + np.round(y / dx).astype(np.int64)
    order = np.argsort(key)
    return key[order], [f[order] for f in fields]


@pytest.mark.parametrize("method, correction", [("sph", None), ("csph", "consistent"),
                                                ("csph", "gradient"), ("csph", "divergence"),
                                                ("csph", "cspm")])
@pytest.mark.parametrize("columns", [25.5, 25.0])
def test_mirror_wall_equals_the_symmetric_free_run(method, correction, columns):
    """Theta 0, the wall midway between two lattice columns (d = 25.5 dx) or on one (d = 25 dx:
    its points stay, with half their volume, each beside its coincident ghost): the ghosts are
    the free run's particles beyond and on the wall line, so the fluid half agrees to
    round-off. The free run is symmetric only to round-off itself (its sums run in another
    order), so the bound is a few hundred ulps of the field's size after 150 steps, not zero."""
    dx = 0.12
    wall = WallPulse(theta=0.0, d=columns * dx, half_width=4.0)
    free = PulseAndImage(theta=0.0, d=columns * dx, half_width=4.0)
    runs = []
    for pb in (wall, free):
        m = get_method(method)(pb, resolve_discretisation(pb, dx=dx, sph_wall="mirror",
                                                          correction=correction))
        f = m.advance_to(150 * m.disc.dt)
        keep = f.p.x < wall.d + 1e-6 * dx
        runs.append(_by_position(f.p.x[keep], f.p.y[keep], dx, f.p.values[keep],
                                 f.u.values[keep], f.v.values[keep]))
    (k0, a), (k1, b) = runs
    assert np.array_equal(k0, k1)  # the same fluid particles
    for fa, fb, scale in zip(a, b, (1.0, 1.0 / 340, 1.0 / 340)):
        assert np.max(np.abs(fa - fb)) <= 1e-12 * scale


@pytest.mark.parametrize("layout, delta", [("regular", 0.0), ("perturbed", 0.1), ("fitted", 0.0)])
@pytest.mark.parametrize("wall", ["dummy", "mirror"])
def test_layouts_keep_the_fluid_out_of_the_solid(layout, delta, wall):
    pb = get_problem("wall", theta=30.0)
    d = resolve_discretisation(pb, dx=0.24, layout=layout, delta=delta, seed=2, sph_wall=wall)
    m = get_method("sph")(pb, d)
    nf = m.n_fluid
    sd_f = pb.geometry.distance_to_solid(m.x[:nf], m.y[:nf])
    sd_w = pb.geometry.distance_to_solid(m.x[nf:], m.y[nf:])
    # fluid outside (a mirror wall keeps lattice points on the wall), walls inside the solid
    assert sd_f.min() > (-1e-9 * d.dx if wall == "mirror" else 0) and sd_w.max() <= 1e-9 * d.dx
    # wall particles reach the kernel support's depth below the wall
    assert -sd_w.min() >= m.kernel.support * d.h - 0.5 * d.dx
    if layout == "fitted":
        layer = sd_f < FITTED_LAYERS * d.dx
        k = sd_f[layer] / d.dx - 0.5
        assert np.allclose(k, np.round(k), atol=1e-9)  # layers at (k + 1/2) dx
    # the volumes add up to the fluid area the layout covers: the same within a strip of one
    # dx along the 20 m wall whichever layout represents it
    cut = get_method("sph")(pb, resolve_discretisation(pb, dx=0.24, sph_wall=wall))
    area_cut = cut.mass[:cut.n_fluid].sum() / pb.medium.rho0
    assert abs(m.mass[:nf].sum() / pb.medium.rho0 - area_cut) <= 20 * 1.5 * d.dx


def test_fitted_layout_needs_walls():
    g = get_problem("gaussian")
    with pytest.raises(ValueError, match="fitted layout follows walls"):
        get_method("sph")(g, resolve_discretisation(g, layout="fitted"))
    with pytest.raises(ValueError, match="valid choices: dummy, mirror"):
        get_method("sph")(g, resolve_discretisation(g, sph_wall="ghost"))


@pytest.mark.parametrize("layout", ["regular", "fitted"])
def test_corrected_gradient_exact_for_linear_fields_up_to_the_wall(layout):
    """CSPH's matrices see the ghosts: with every particle (ghosts too) carrying a linear rho',
    the corrected gradient is exact at every fluid particle with full support, the band along
    the wall included (no edge band there); with the ghosts' mirrored values it stays exact
    for a linear field that varies only along the wall (zero normal derivative)."""
    pb = get_problem("wall", theta=30.0)
    d = resolve_discretisation(pb, dx=0.12, layout=layout, sph_wall="mirror")
    m = get_method("csph")(pb, d)
    nf, c2 = m.n_fluid, pb.medium.c0**2
    x, y, r = m.x[:nf], m.y[:nf], m.kernel.support * d.h
    near = pb.geometry.distance_to_solid(x, y) < r
    # farther than r from the outer edges of the domain's lattice (those keep their band)
    xs, ys = pb.domain.lattice(d.dx)
    inside = ((x - r >= xs.min()) & (x + r <= xs.max()) & (y - r >= ys.min())
              & (y + r <= ys.max()))
    assert m.interior[:nf][near & inside].all()  # the wall does not make an edge band
    assert not m.interior[:nf][~inside].any()  # the outer edges do, ghosts beyond them or not
    nx, ny = pb.normal
    for gx, gy, mirrored in ((0.3e-6, -0.2e-6, False), (-ny * 1e-6, nx * 1e-6, True)):
        m.rho[:] = 1e-6 + gx * m.x + gy * m.y
        if mirrored:
            m.walls.density(m.x, m.y, m.rho, m.nl, m.kernel.kid, d.h)
        m._acceleration()
        grad = -(pb.medium.rho0 + m.rho[:nf, None]) * np.column_stack([m.ax[:nf], m.ay[:nf]]) / c2
        sel = m.interior[:nf] & m.use[:nf]
        err = np.linalg.norm(grad[sel] - [gx, gy], axis=1).max()
        assert err <= 1e-9 * np.hypot(gx, gy)


@pytest.mark.parametrize("wall", ["dummy", "mirror"])
def test_walls_reflect_stably_and_keep_the_energy(wall):
    """Theta 30, to the last output time: the error falls with dx (observed order above 1/2
    from dx 0.24 to 0.12: the wall adds no error that does not converge); the mirror wall
    conserves the fluid's energy as the adjoint pair does without walls (O(dt^2): below
    1e-3); the dummy wall's coupling is not an adjoint pair and gains energy of the order of
    the discretisation error, below eps_pre."""
    pb = get_problem("wall", theta=30.0)
    eps = []
    for dx in (0.24, 0.12):
        m = get_method("sph")(pb, resolve_discretisation(pb, dx=dx, sph_wall=wall))
        eps.append(error_norms(pb, m.advance_to(pb.output_times[-1]))["eps_pre"])
    assert eps[1] < 2**-0.5 * eps[0]
    gain = m.info["energy_rel"] - 1
    assert abs(gain) < 1e-3 if wall == "mirror" else -1e-3 < gain < eps[1]

"""Two media [E50]-[E51]: per-cell FDTD media and per-particle SPH media on the `interface`
problem: equal media add nothing, R and T, energy, the uniform-pressure equilibrium that
tells the two SPH momentum forms apart, layouts that keep each particle in its medium."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from harness.study.captures import capture_interface
from methods import get_method, resolve_discretisation
from methods.fdtd.media import square_averages
from problems import Medium
from problems.geometry import Geometry, HalfPlane, MaterialRegion
from problems.interface import InterfacePulse


@dataclass(frozen=True)
class OneMedium(InterfacePulse):
    """The interface problem with its region removed: the single-medium run to compare."""

    @property
    def geometry(self) -> Geometry:
        return Geometry()

    def in_medium2(self, x, y):
        return InterfacePulse.geometry.fget(self).regions[0].shape.contains(x, y)


def _run(method, pb, steps, **opts):
    m = get_method(method)(pb, resolve_discretisation(pb, dx=0.12, cfl=0.3, **opts))
    return m, m.advance_to(steps * m.disc.dt)


@pytest.mark.parametrize("method, opts, rel", [
    ("sph", {}, 0.0), ("sph", {"layout": "perturbed", "delta": 0.1}, 0.0),
    ("csph", {}, 0.0), ("csph", {"layout": "perturbed", "delta": 0.1}, 0.0),
    ("csph", {"correction": "divergence"}, 0.0), ("fdtd", {}, 1e-12)])
def test_equal_media_reproduce_the_single_medium_run(method, opts, rel):
    """rho2 = rho1, c2 = c1: SPH's and CSPH's per-particle media give bitwise the
    single-medium run (the same arithmetic on equal numbers: w = 1 exactly [E52]); FDTD's
    weighted scheme with uniform coefficients
    agrees with the plain Yee kernels to round-off (1/(1/K) is K to an ulp)."""
    same = dict(rho2=1.0, c2=340.0)
    _, a = _run(method, InterfacePulse(**same), 80, **opts)
    _, b = _run(method, OneMedium(**same), 80, **opts)
    assert np.array_equal(a.p.x, b.p.x)
    scale = np.max(np.abs(b.p.values))
    assert np.max(np.abs(a.p.values - b.p.values)) <= rel * scale
    assert np.max(np.abs(a.u.values - b.u.values)) <= rel * np.max(np.abs(b.u.values))


def test_fdtd_media_conserve_the_weighted_energy():
    """[E50]: the scheme with per-face densities and per-cell moduli is the adjoint pair of
    its weighted energy, which its rigid outer walls keep to round-off."""
    for contrast in ("moderate", "air-water"):
        m, _ = _run("fdtd", InterfacePulse(contrast=contrast, phi=30.0), 200)
        assert m.info["energy_rel"] == pytest.approx(1.0, abs=1e-12)


def test_fdtd_face_density_and_cell_modulus_are_the_averages_over_the_square():
    """Arithmetic density and harmonic modulus over a square a straight interface cuts at a
    known fraction (Gauss quadrature is exact for a line)."""
    geo = Geometry(regions=(MaterialRegion(HalfPlane(point=(0.3, 0.0), normal=(-1.0, 0.0)),
                                           Medium(c0=1500.0, rho0=1000.0)),))
    bg = Medium(c0=340.0, rho0=1.2)
    rho, K = square_averages(geo, bg, np.array([0.0, 0.35, 2.0]), np.zeros(3), 1.0)
    f = np.array([0.2, 0.55, 1.0])  # the region's share of each unit square (x >= 0.3)
    assert np.allclose(rho, (1 - f) * 1.2 + f * 1000.0, rtol=1e-13)
    # atol 0: 1/K is ~7e-6 and the region's share of it ~4e-10, far below allclose's default
    assert np.allclose(1 / K, (1 - f) / (1.2 * 340.0**2) + f / (1000.0 * 1500.0**2), rtol=1e-13,
                       atol=0)


def test_fdtd_reflection_and_transmission_within_one_percent_at_dx_006():
    """The issue's criterion: moderate contrast, aligned interface, dx 0.06."""
    pb = InterfacePulse()
    m = get_method("fdtd")(pb, resolve_discretisation(pb, dx=0.06, cfl=0.5))
    fields = {t: m.advance_to(t) for t in pb.output_times}
    a = capture_interface(pb, m.disc, fields)
    pk = a["peaks_1"]
    R, T = pk[0, 0] / pb.A, pk[2, 0] / pb.A
    assert abs(R / pb.R - 1) < 0.01 and abs(T / pb.T - 1) < 0.01
    assert np.all(np.isfinite(pk))


def _uniform_pressure_acceleration(method, form):
    """The acceleration when p' is the same everywhere, the interface at x = 0 (phi 0)."""
    pb = InterfacePulse()
    cls = get_method(method)
    m = cls(pb, resolve_discretisation(pb, dx=0.12, **{cls.media_option[0]: form}))
    m.rho[:] = 1e-3 / m.media.c2  # p' = 1e-3 Pa on both sides
    m._acceleration()
    inner = (np.abs(m.x) < 0.5) & (np.abs(m.y) < 2.0)  # near the interface, far from edges
    far = (np.abs(m.x) > 1.0) & (np.abs(m.x) < 2.0) & (np.abs(m.y) < 2.0)
    return np.max(np.abs(m.ax[inner])), np.max(np.abs(m.ax[far]))


@pytest.mark.parametrize("method, standard, preserving", [
    ("sph", "standard", "number-density"), ("csph", "divergence", "consistent")])
def test_only_the_volume_weighted_form_keeps_a_uniform_pressure_at_rest(method, standard,
                                                                         preserving):
    """Across a density jump the standard form's weights m_j/rho_j^2 differ on the two sides
    (sph's [E8], csph's divergence form's adjoint momentum), so a uniform pressure pushes the
    particles at the interface; the number-density form's weights are the volumes, equal on
    one lattice up to their compression p'/(rho0 c0^2) (~1e-8 here, different in the two
    media), and csph's consistent gradient sums volume-weighted differences p'_j - p'_i
    [E52], so their net force is that much smaller; away from the interface all vanish on
    the regular lattice."""
    std_near, std_far = _uniform_pressure_acceleration(method, standard)
    nd_near, nd_far = _uniform_pressure_acceleration(method, preserving)
    scale = 1e-3 / (0.12 * 1.0)  # p' / (dx rho): an O(1) pressure gradient's acceleration
    assert std_near > 0.1 * scale
    assert nd_near < 1e-6 * std_near
    assert nd_far < 1e-9 * scale and std_far < 1e-9 * scale


def test_perturbed_particles_stay_in_their_medium():
    pb = InterfacePulse(phi=30.0)
    m = get_method("sph")(pb, resolve_discretisation(pb, dx=0.12, layout="perturbed", delta=0.3,
                                                     seed=2))
    rho0, c0 = pb.geometry.medium_at(m.x, m.y, pb.medium)
    assert np.array_equal(rho0, m.media.rho0) and np.array_equal(c0**2, m.media.c2)
    assert (m.media.rho0 == 2.0).sum() > 0.3 * m.x.size  # both media are populated
    assert np.array_equal(m.mass, m.media.rho0 * 0.12**2)


def test_unsupported_combinations_are_refused_with_the_reason():
    pb = InterfacePulse()
    with pytest.raises(ValueError, match="belongs to sph"):
        get_method("csph").check(pb, resolve_discretisation(pb, dx=0.12, momentum="number-density"))
    # the Courant number is the fastest medium's: air-water's water at 1480 m/s
    aw = InterfacePulse(contrast="air-water")
    d = resolve_discretisation(aw, dx=0.12, cfl=0.7)
    assert d.cfl(1480.0) == pytest.approx(0.7)
    with pytest.raises(ValueError, match="unstable at Courant"):
        get_method("fdtd").check(aw, resolve_discretisation(aw, dx=0.12, dt=0.12 * 0.75 / 1480.0))


@pytest.mark.parametrize("method, form", [("sph", "number-density"), ("sph", "standard"),
                                          ("csph", "consistent")])
def test_no_particle_changes_medium_during_a_run(method, form):
    """The interface stays where it is: after the pulse has crossed it (the last output
    time), every particle still lies in the medium it carries. Acoustic displacements are
    |u| t ~ A/(rho c) t ~ 1e-5 m here, far below dx."""
    pb = InterfacePulse(phi=30.0)
    cls = get_method(method)
    m = cls(pb, resolve_discretisation(pb, dx=0.12, cfl=0.3, layout="perturbed", delta=0.1,
                                       **{cls.media_option[0]: form}))
    m.advance_to(pb.output_times[-1])
    rho0, c0 = pb.geometry.medium_at(m.x, m.y, pb.medium)
    assert np.array_equal(rho0, m.media.rho0) and np.array_equal(c0, m.media.c0)

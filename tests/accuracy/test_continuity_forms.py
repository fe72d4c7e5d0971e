"""The two continuity forms, ``rho`` ([E6], the rate times rho_i) and ``rho0`` ([E7], times
rho0_i), told apart exactly wherever a method has them: sph's number-density and standard
pairs across two media [E51], and csph's corrected rates (continuity_rate, used by the
consistent and divergence forms, and continuity_adjoint, the gradient form) [E16], [E52].

The two forms are the same sum times one per-particle factor, so at every particle
``rate_rho = (1 + rho'_i/rho0_i) rate_rho0`` up to one rounding; with rho' = 0.1 rho0 (a
cosine) the factor spans 0.9 ... 1.1, so forms swapped anywhere give its inverse, 20 % off at
the extremes. Tolerance 1e-13 of the largest rate: one product and one rounding apart.
"""
from __future__ import annotations

import numpy as np
import pytest

from methods import get_method, resolve_discretisation
from problems.interface import InterfacePulse

KX, KY = 2 * np.pi / 0.9, 2 * np.pi / 1.3


def _rates(method: str, **opts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rho'/rho0 per particle, rate of the rho form, rate of the rho0 form) on the interface
    problem (moderate contrast, 30 degrees: both media and a cut lattice), fluid particles."""
    pb = InterfacePulse(phi=30.0)
    out = {}
    for form in ("rho", "rho0"):
        m = get_method(method)(pb, resolve_discretisation(pb, dx=0.12, continuity=form, **opts))
        rho0 = m.media.rho0 if method == "sph" else m.pm[:, 0]
        m.rho[:] = 0.1 * rho0 * np.cos(KX * m.x + KY * m.y)
        m.u[:] = np.sin(KX * m.x - 0.3) * np.cos(KY * m.y)
        m.v[:] = np.cos(0.5 * KX * m.x) * np.sin(KY * m.y + 0.2)
        m._acceleration()  # the volumes (and csph's matrices) for this rho' (a step's order)
        m._continuity()
        nf = m.n_fluid
        out[form] = (m.rho[:nf] / rho0[:nf], m.drho[:nf].copy())
    assert np.array_equal(out["rho"][0], out["rho0"][0])
    return out["rho"][0], out["rho"][1], out["rho0"][1]


def _assert_factor(ratio, d_rho, d_rho0) -> None:
    scale = np.max(np.abs(d_rho))
    assert scale > 0 and np.ptp(ratio) > 0.19  # a live rate, a factor far from 1
    assert np.max(np.abs(d_rho - (1.0 + ratio) * d_rho0)) <= 1e-13 * scale


@pytest.mark.parametrize("momentum", ["number-density", "standard"])
def test_sph_media_continuity_forms_differ_by_the_density_factor(momentum):
    """particle_terms_media's ``dens``: ``m_i = rho_i V_i`` or ``rho0_i V_i`` (number
    density), ``rho_i`` or ``rho0_i`` (standard)."""
    _assert_factor(*_rates("sph", momentum=momentum))


@pytest.mark.parametrize("correction", ["consistent", "divergence", "gradient"])
def test_csph_continuity_forms_differ_by_the_density_factor(correction):
    """csph's ``-(rho0_i + rho'_i) div`` against ``-rho0_i div``; the consistent form's
    diffusion is not multiplied by the factor, so it is off here."""
    opts = {"diffusion": 0.0} if correction == "consistent" else {}
    _assert_factor(*_rates("csph", correction=correction, **opts))

"""Probe histories [E42]-[E44]: interpolations exact for linear fields on every layout, the
recording loop leaves the numbers alone, and the probe error norms."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from harness.analysis.norms import probe_errors, probe_peaks, probe_steps
from methods import get_method, resolve_discretisation
from methods.base import ProbeSeries
from methods.sph.kernels import KERNELS
from methods.sph.probe import KernelProbe
from problems import get_problem
from problems.gaussian import GaussianPulse

POINTS = (np.array([0.013, -1.37, 2.2, 0.5]), np.array([0.021, 0.44, -1.9, 2.61]))


def _linear(x, y):
    return 0.3 + 1.7 * x - 0.9 * y


@pytest.mark.parametrize("delta", [0.0, 0.05, 0.10, 0.30])
def test_kernel_probe_is_exact_for_linear_fields(delta):
    """[E42] reproduces constants and linear fields to round-off on regular and perturbed
    layouts, with any particle volumes; the Shepard form (no linear term) does not on
    perturbed layouts, so the correction is what makes it exact."""
    rng = np.random.default_rng(3)
    dx, h = 0.1, 0.144
    g = np.arange(-40, 41) * dx
    x, y = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    x = x + delta * dx * rng.uniform(-1, 1, x.size)
    y = y + delta * dx * rng.uniform(-1, 1, y.size)
    mass = rng.uniform(0.5, 1.5, x.size) * dx**2
    rho = _linear(x, y)  # the probe interpolates rho' (scaled); volumes m/(rho0 + rho')
    pr = KernelProbe(KERNELS["cubic"], h, x, y, *POINTS, margin=0.0)
    got = pr(x, y, mass, rho, rho0=10.0, scale=2.0)
    assert np.allclose(got, 2.0 * _linear(*POINTS), rtol=0, atol=1e-12)
    if delta > 0:  # Shepard: sum w f / sum w
        r = np.hypot(x[:, None] - POINTS[0], y[:, None] - POINTS[1])
        w = mass[:, None] / (10.0 + rho[:, None]) * KERNELS["cubic"].w(r, h)
        shepard = (w * rho[:, None]).sum(0) / w.sum(0)
        assert np.max(np.abs(shepard - _linear(*POINTS))) > 1e-4


def test_kernel_probe_refuses_a_point_without_particles():
    x, y = np.zeros(4), np.arange(4.0)
    with pytest.raises(ValueError, match="outside the fluid"):
        KernelProbe(KERNELS["cubic"], 0.1, x, y, np.array([50.0]), np.array([0.0]), 0.0)


def _with_linear_rho(method: str, layout: str = "regular", **opts):
    pb = GaussianPulse(half_width=3.0)
    disc = resolve_discretisation(pb, dx=0.12, layout=layout,
                                  delta=0.1 if layout == "perturbed" else 0.0, **opts)
    m = get_method(method)(pb, disc)
    return pb, m


@pytest.mark.parametrize("method, layout", [("sph", "regular"), ("sph", "perturbed"),
                                            ("csph", "perturbed")])
def test_particle_methods_probe_a_linear_density_exactly(method, layout):
    pb, m = _with_linear_rho(method, layout)
    m.rho[:] = 1e-3 * _linear(m.x, m.y)
    got = m.probe(*POINTS)
    assert np.allclose(got, pb.medium.c0**2 * 1e-3 * _linear(*POINTS), rtol=0, atol=1e-9)


def test_fdtd_probe_is_bilinear_and_exact_for_linear_fields():
    pb = GaussianPulse(half_width=3.0)
    m = get_method("fdtd")(pb, resolve_discretisation(pb, dx=0.12))
    X, Y = m.P
    m.p[:] = _linear(X, Y)
    assert np.allclose(m.probe(*POINTS), _linear(*POINTS), rtol=0, atol=1e-12)
    m.p[:] = X * Y  # bilinear: also exact
    assert np.allclose(m.probe(*POINTS), POINTS[0] * POINTS[1], rtol=0, atol=1e-12)
    m.p[:] = X**2  # not bilinear: the interpolation error is dx^2/4 at most, and not zero
    err = np.abs(m.probe(*POINTS) - POINTS[0] ** 2)
    assert np.max(err) <= 0.12**2 / 4 + 1e-12 and np.max(err) > 1e-4
    with pytest.raises(ValueError, match="within the cell centres"):
        m.probe(np.array([10.0]), np.array([0.0]))


def test_fdtd_probe_beside_a_wall_uses_only_fluid_cells():
    """With an obstacle, solid cells drop out and the weights are renormalised: a constant
    field in the fluid (whatever the solid holds) is reproduced exactly next to the cylinder."""
    pb = get_problem("cylinder")
    m = get_method("fdtd")(pb, resolve_discretisation(pb, dx=0.1))
    m.p[:] = np.where(m.walls.fluid, 2.5, 1e6)
    px, py = np.array([0.53, -0.36]), np.array([0.05, 0.4])  # in the fluid, beside the solid
    assert np.allclose(m.probe(px, py), 2.5, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["sph", "fdtd"])
def test_recording_probes_samples_the_given_steps_and_changes_nothing(method):
    """A run that records probes has bitwise the fields of one that does not, and each sample
    is what probe() gives after stepping to that step."""
    pb = GaussianPulse(half_width=3.0)
    disc = resolve_discretisation(pb, dx=0.12)
    a, b, c = (get_method(method)(pb, disc) for _ in range(3))
    steps = np.array([0, 7, 20, 33, 34, 60])
    s = a.record_probes(*POINTS, steps)
    fa = a.advance_to(60 * disc.dt)
    fb = b.advance_to(60 * disc.dt)
    assert np.array_equal(fa.p.values, fb.p.values) and np.array_equal(fa.u.values, fb.u.values)
    assert s.next == steps.size and np.all(np.isfinite(s.values))
    for k, st in enumerate(steps):
        c.advance_to(st * disc.dt)
        assert np.array_equal(c.probe(*POINTS), s.values[:, k])
    assert "probe" in a.timings.wall


def test_probe_errors_measure_a_one_percent_offset_exactly():
    """[E44]: a history off by 1 % of its peak everywhere scores 0.01 in both norms; the exact
    one scores 0."""
    pb = get_problem("cylinder")
    dt = 0.3 * 0.05 / pb.medium.c0
    steps = probe_steps(pb, dt)
    t = steps * dt
    assert t[0] >= pb.probe_window[0] - 1e-15 and t[-1] <= pb.probe_window[1] + 1e-15
    assert np.all(np.diff(steps) == steps[1] - steps[0])
    xy = np.array(list(pb.probes.values()))
    exact = pb.exact_history(xy[:, 0], xy[:, 1], t)
    peak = probe_peaks(pb)
    # the finer grid's peak is the larger, up to round-off where both grids hold the time of
    # the maximum (the window's ends: probe C), each computed by a matrix product of its own
    # shape (seen on an AMD EPYC: equal to 8 digits, the coarse one 1 ulp above)
    assert np.all(peak >= np.max(np.abs(exact), axis=1) * (1 - 1e-13))
    for off, want in ((0.0, 0.0), (0.01, 0.01)):
        series = ProbeSeries(xy[:, 0], xy[:, 1], steps, exact + off * peak[:, None], steps.size)
        row, arrays = probe_errors(pb, series, dt)
        assert row["probe_rms"] == pytest.approx(want, abs=1e-14)
        assert row["probe_max"] == pytest.approx(want, abs=1e-14)
        assert set(arrays) >= {"probe_t", "probe_p", "probe_exact"}


@dataclass(frozen=True)
class _Probed(GaussianPulse):
    """The Gaussian pulse with one probe, for the runner's bookkeeping."""

    @property
    def probes(self):
        return {"P": (1.0, 0.5)}

    probe_window = (0.002, 0.004)
    # five samples: the bookkeeping needs no more, and each exact time of the peak's finer
    # grid is a radial table of the Gaussian
    probe_interval = 5e-4


def test_run_case_scores_probes_on_the_rows_after_the_window():
    from harness.study.case import run_case
    pb = _Probed(half_width=3.0)
    disc = resolve_discretisation(pb, dx=0.12)
    res = run_case(pb, "fdtd", disc, [0.001, 0.004])
    first, last = res.records
    assert np.isnan(first.get("probe_rms", np.nan)) and np.isfinite(last["probe_rms"])
    assert res.probes["probe_p"].shape == (1, probe_steps(pb, disc.dt).size)

"""Every registered method passes the same checks: a tiny Gaussian run against the exact
solution, refusal of bad options before any work, fields that carry their own points and
times, a consistent symbol, and no allocation per step."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from harness.perf import bench
from harness.study.case import run_case
from methods import METHODS, Discretisation, get_method, resolve_discretisation
from problems import get_problem

from ..exact_method import ExactMethod

NAMES = list(METHODS)


@pytest.fixture(params=NAMES + ["exact"])
def cls(request):
    if request.param == "exact":
        with METHODS.registered(ExactMethod):
            yield ExactMethod
    else:
        yield get_method(request.param)


def test_tiny_gaussian_run(cls):
    """dx 0.4, 40 steps at C 0.1: every error is finite and below 10 % of the amplitude (the
    coarsest SPH case here measures about 1e-2; a sign or factor error gives O(1))."""
    pb = get_problem("gaussian")
    disc = resolve_discretisation(pb, dx=0.4)
    t = 40 * disc.dt
    rec = run_case(pb, cls.name, disc, [t]).records[0]
    assert not rec["diverged"] and rec["steps"] == 40
    for k in ("eps_pre", "eps_vel", "eps_rho"):
        assert math.isfinite(rec[k]) and 0 <= rec[k] < 0.1, (k, rec[k])
    if cls is ExactMethod:
        assert rec["eps_pre"] == 0.0 and rec["eps_vel"] == 0.0


def test_bad_options_and_layouts_are_refused_before_any_work(cls):
    pb = get_problem("gaussian")
    for f in cls.Options.specs():
        choices = f.metadata.get("choices")
        if choices:
            disc = resolve_discretisation(pb, dx=0.4, **{f.name: "no-such-" + f.name})
            with pytest.raises(ValueError, match="valid choices: " + ", ".join(choices)):
                cls(pb, disc)
    if "perturbed" not in cls.layouts:
        with pytest.raises(ValueError, match="does not support layout 'perturbed'"):
            cls(pb, resolve_discretisation(pb, dx=0.4, layout="perturbed", delta=0.1))


def test_fields_carry_their_own_points_and_times(cls):
    pb = get_problem("gaussian")
    disc = resolve_discretisation(pb, dx=0.4)
    m = cls(pb, disc)
    f = m.advance_to(7 * disc.dt)
    assert f.step == 7 and f.t == 7 * disc.dt
    for s in (f.p, f.u, f.v, f.rho):
        assert s.x.shape == s.y.shape == s.values.shape and s.values.size > 0
        # a field lives at the output time or, staggered, half a step before it
        assert s.t in (f.t, f.t - 0.5 * disc.dt)


def test_options_dataclass_and_identity(cls):
    """A method's options are a frozen dataclass; the case identity holds exactly them."""
    assert dataclasses.is_dataclass(cls.Options)
    disc = Discretisation.make(dx=0.4, h=0.576, dt=1e-4, kernel="cubic", unrelated="x")
    ident = disc.identity(cls)
    assert set(ident) == {"dx", "h", "dt", "layout", "delta", "seed", *cls.Options.names()}


def test_symbol_is_consistent(cls):
    """K(k) is odd in k and tends to a multiple of k, within the lattice-sum error of SPH at
    h/dx 1.44 (1.41 %, see results/dispersion), as k -> 0."""
    disc = Discretisation.make(dx=0.1, h=0.144, dt=1e-5)
    k = np.array([1e-3, 0.5]) / disc.dx
    try:
        K = cls.symbol(k, 0.5 * k, disc)
    except NotImplementedError:
        pytest.skip(f"{cls.name} has no dispersion analysis")
    assert K.shape == (2, 2)
    np.testing.assert_allclose(cls.symbol(-k, -0.5 * k, disc), -K, rtol=0, atol=1e-12 * np.abs(K).max())
    ratio = K[0, 0] / k[0]
    assert abs(ratio - 1) < 0.015 and abs(K[1, 0] / (0.5 * k[0]) - ratio) < 1e-6


def test_stepping_allocates_nothing(cls):
    if cls is ExactMethod:
        pytest.skip("the test double computes its fields on request")
    r = bench.memory_probe(cls.name, 4000, steps=10)
    assert r["allocated_bytes_per_step"] == 0
    assert r["n_points"] > 3000

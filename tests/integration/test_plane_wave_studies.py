"""Plane-wave studies (issue 8): taguchi, sweep-cfl, sweep-ratio, sweep-dx, quick variants."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.analysis.design import L27Design, anova, two_way_means
from harness.studies import STUDIES, sweeps, taguchi


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return tmp_path_factory.mktemp("pw")


def run(store, name: str):
    out = store / name
    assert main(["study", name, "--quick", "--out", str(out), "--store", str(store / "cases"),
                 "--jobs", "2"]) == 0
    return out


def test_taguchi_quick(store):
    out = run(store, "taguchi")
    l27 = pd.read_csv(out / "l27.csv")
    des = taguchi.design(True)
    assert list(l27.run) == list(range(1, 28)) and (l27.status == "done").all()
    # each run carries the design's levels, and every pair of factor columns is balanced
    for f, col in (("A", "dx"), ("B", "h"), ("C", "dt")):
        assert np.array_equal(l27[f], des.factor_levels(f))
        assert np.allclose(l27[col], np.asarray(des.levels[f])[l27[f]])
    pairs = pd.crosstab(l27.A, l27.B).to_numpy()
    assert (pairs == 3).all()
    for resp in taguchi.RESPONSES:
        tab = pd.read_csv(out / f"anova_{resp}.csv")
        ref = anova(l27[resp].to_numpy(), des)
        assert list(tab.source) == ["A", "B", "C", "AB", "AC", "BC", "Error", "Total"]
        assert np.allclose(tab.sum_sq, ref.sum_sq, rtol=1e-8, atol=0)
        # the 13 columns' SS add up to the total (SPEC §8)
        assert tab.sum_sq.iloc[:7].sum() == pytest.approx(tab.sum_sq.iloc[7], rel=1e-9)
    tw = pd.read_csv(out / "two_way_AB.csv")
    ref = two_way_means(l27.eps_pre.to_numpy(), des)
    assert np.allclose(np.sort(tw.eps_pre_mean), np.sort(ref.to_numpy().ravel()), rtol=1e-9)
    assert "Optimum A-B combination" in (out / "two_way_AB.md").read_text()
    for f in ("main_effects.png", "interaction_AB.svg", "anova_eps_pre.md"):
        assert (out / f).exists()


def test_sweep_cfl_quick(store):
    out = run(store, "sweep-cfl")
    r = pd.read_csv(out / "sweep_cfl.csv")
    assert len(r) == len(STUDIES["sweep-cfl"].cases(True))
    assert np.all(np.diff(r.cfl) > 0) and r.cfl.max() == pytest.approx(0.925, abs=1e-3)
    y = r.eps_pre.to_numpy()
    for i in range(3, len(y)):  # the trailing 4-point mean, recomputed
        assert r.eps_pre_ma4[i] == pytest.approx(y[i - 3:i + 1].mean(), rel=1e-6)
    assert r.eps_pre_ma4[:3].isna().all()


def test_sweep_ratio_quick(store):
    out = run(store, "sweep-ratio")
    r = pd.read_csv(out / "sweep_ratio.csv")
    assert np.allclose(r.h_ratio, np.arange(80, 481, 80) / 100)
    # the count grows with the support radius R = 2h; a disc of radius R/dx holds at most
    # pi (R/dx + 1/sqrt 2)^2 lattice points (edge particles of the strip hold fewer)
    assert np.all(np.diff(r.mean_neighbours) > 0)
    assert np.all(r.mean_neighbours <= np.pi * (2 * r.h_ratio + 2**-0.5) ** 2)


def test_sweep_dx_quick(store):
    out = run(store, "sweep-dx")
    r = pd.read_csv(out / "sweep_dx.csv")
    ok = r.status == "done"
    b, a = np.polyfit(r.dx[ok], r.eps_pre[ok], 1)
    assert np.allclose(r.eps_pre_fit, a + b * r.dx, rtol=1e-6)
    assert "Straight-line fit" in (out / "sweep_dx.md").read_text()


def test_moving_average_and_line_fit():
    y = np.array([1.0, 2.0, np.nan, 4.0, 5.0, 6.0, 7.0, 8.0])
    ma = sweeps.moving_average(y)
    assert np.isnan(ma[:6]).all()  # no window of 4 finite values before index 6
    assert ma[6] == pytest.approx(5.5) and ma[7] == pytest.approx(6.5)
    x = np.linspace(0, 1, 7)
    a, b, r2 = sweeps.line_fit(x, 3.0 + 2.0 * x)
    assert (a, b, r2) == pytest.approx((3.0, 2.0, 1.0))


def test_taguchi_full_design_is_the_spec_one():
    cases = STUDIES["taguchi"].cases(False)
    assert len(cases) == 27
    des = L27Design()
    runs = des.runs()
    for c, r in zip(cases, runs.itertuples()):
        assert (c.disc["dx"], c.disc["h"], c.disc["dt"]) == (r.dx, r.h, r.dt)
        assert c.tags["run"] == r.run and c.times == () and c.problem == "plane-wave"

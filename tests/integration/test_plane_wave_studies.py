"""Plane-wave studies (issue 8): taguchi, sweep-cfl, sweep-ratio, sweep-dx, quick variants."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.analysis.design import L27Design
from harness.analysis.norms import error_norms
from harness.studies import STUDIES, sweeps, taguchi
from harness.studies.plane_wave import QUICK_PROBLEM, QUICK_TIME
from methods import Discretisation, get_method
from problems import PlaneWave

from . import spec_anova


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return tmp_path_factory.mktemp("pw")


def run(store, name: str):
    out = store / name
    assert main(["study", name, "--quick", "--out", str(out), "--store", str(store / "cases"),
                 "--jobs", "2"]) == 0
    return out


def test_taguchi_quick(store):
    """taguchi --quick: run r of the L27 table is at the levels of [E27] (a, b, c) = (r // 9,
    (r // 3) % 3, r % 3) of its factors, and two runs redone here directly (sph on the quick
    plane wave, errors [E24]) give its eps values (rel 1e-9); each ANOVA table equals the
    ANOVA of [E27] done by hand in exact arithmetic, and the AxB table holds the mean eps_pre of
    the 3 runs of each (dx, h) cell, with the optimum the smallest (so a 1 % error anywhere
    in the chain from run to table fails)."""
    out = run(store, "taguchi")
    l27 = pd.read_csv(out / "l27.csv")
    assert list(l27.run) == list(range(1, 28)) and (l27.status == "done").all()
    r0 = l27.run - 1
    lv = {"A": r0 // 9, "B": (r0 // 3) % 3, "C": r0 % 3}
    for f, col in (("A", "dx"), ("B", "h"), ("C", "dt")):
        assert np.array_equal(l27[f], lv[f]), f
        assert np.array_equal(l27[col], np.asarray(taguchi.QUICK_LEVELS[f])[lv[f]]), col
    pw = PlaneWave(**QUICK_PROBLEM)
    for run_no in (1, 14):  # levels (0, 0, 0) and (1, 1, 1): every factor differs
        row = l27.iloc[run_no - 1]
        a, b, c = (run_no - 1) // 9, ((run_no - 1) // 3) % 3, (run_no - 1) % 3
        disc = Discretisation.make(dx=taguchi.QUICK_LEVELS["A"][a], h=taguchi.QUICK_LEVELS["B"][b],
                                   dt=taguchi.QUICK_LEVELS["C"][c])
        eps = error_norms(pw, get_method("sph")(pw, disc).advance_to(QUICK_TIME))
        for resp in taguchi.RESPONSES:
            assert row[resp] == pytest.approx(eps[resp], rel=1e-9), (run_no, resp)
    for resp in taguchi.RESPONSES:
        tab = pd.read_csv(out / f"anova_{resp}.csv").set_index("source")
        want = spec_anova.anova(l27[resp].to_numpy())
        assert list(tab.index) == list(want)
        for src, cells in want.items():
            for col, v in cells.items():
                if v is None:
                    assert pd.isna(tab.at[src, col]), (resp, src, col)
                else:
                    assert tab.at[src, col] == pytest.approx(v, rel=1e-9, abs=1e-300), (resp, src, col)
    tw = pd.read_csv(out / "two_way_AB.csv")
    means = l27.groupby(["dx", "h"]).eps_pre.agg(["mean", "size"])
    assert len(tw) == 9 and (means["size"] == 3).all()
    for t in tw.itertuples():
        assert t.eps_pre_mean == pytest.approx(means.at[(t.dx, t.h), "mean"], rel=1e-12), t
    best = means["mean"].idxmin()
    md = (out / "two_way_AB.md").read_text()
    assert f"Optimum A-B combination: dx = {best[0]:g} m, h = {best[1]:g} m" in md
    for f in ("main_effects.png", "interaction_AB.svg", "anova_eps_pre.md"):
        assert (out / f).stat().st_size > 0


def test_sweep_cfl_quick(store):
    out = run(store, "sweep-cfl")
    r = pd.read_csv(out / "sweep_cfl.csv")
    assert len(r) == len(STUDIES["sweep-cfl"].cases(True))
    sph, rb = r[r.method == "sph"], r[r.method == "rbffd"]
    assert np.all(np.diff(sph.cfl) > 0) and sph.cfl.max() == pytest.approx(0.925, abs=1e-3)
    # rbffd sweeps its own range, up to its measured limit, stable all the way
    assert np.all(np.diff(rb.cfl) > 0) and rb.cfl.max() == pytest.approx(1.12, abs=1e-9)
    assert (rb.status == "done").all()
    for g in (sph, rb):  # the trailing 4-point mean of each method's series, recomputed
        y, ma = g.eps_pre.to_numpy(), g.eps_pre_ma4.to_numpy()
        for i in range(3, len(y)):
            assert ma[i] == pytest.approx(y[i - 3:i + 1].mean(), rel=1e-6)
        assert np.isnan(ma[:3]).all()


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

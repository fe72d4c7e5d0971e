"""Issue 20: the candidate published norms [E29] and the published study side by side."""
from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness import published as pub
from harness.analysis.candidate_norms import candidate_norms, movable_points
from harness.analysis.norms import error_norms
from harness.cli import main
from harness.studies import STUDIES
from methods import get_method, resolve_discretisation
from problems import get_problem

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("method", ["sph", "fdtd"])
def test_candidate_norms_are_the_sums_they_name(method):
    """From the pressure errors themselves: eps_pre_l2n = sqrt(sum dp^2) / (N_region A) and
    eps_pre_dom = sqrt(sum dp^2 / N_movable) / A, N_movable the points neither driven nor
    copied (the solver's own driven and copied sets)."""
    pb = get_problem("plane-wave")
    disc = resolve_discretisation(pb, dx=0.1)
    m = get_method(method)(pb, disc)
    f = m.advance_to(0.004)
    row = {"problem": "plane-wave", "dx": 0.1, **error_norms(pb, f)}
    mask = pb.error_region(f.p.x, f.p.y)
    dp = f.p.values[mask] - pb.exact(f.p.x[mask], f.p.y[mask], f.p.t).p
    n_mov = (m.info["n_points"] - m.info["n_driven"] - m.info["n_copied"] if method == "sph"
             else (m.p.shape[0] - m.driven_cells.size) * (m.p.shape[1] - m.copy_dst.size))
    c = candidate_norms(row, pb)
    assert c["n_movable"] == n_mov == movable_points(pb, 0.1)
    ssq = float(np.sum(dp**2))
    assert c["eps_pre_l2n"] == pytest.approx(math.sqrt(ssq) / (dp.size * pb.amplitude), rel=1e-12)
    assert c["eps_pre_dom"] == pytest.approx(math.sqrt(ssq / n_mov) / pb.amplitude, rel=1e-12)


def test_gaussian_domain_norm_is_eps_pre_and_l2n_divides_by_sqrt_n():
    """The Gaussian's error region is the whole domain: eps_pre_dom is eps_pre itself, and
    eps_pre_l2n is eps_pre / sqrt(N) with N every point (one order of dx gained in 2D)."""
    row = {"problem": "gaussian", "dx": 0.24, "eps_pre": 0.01, "n_error_points": 133**2}
    c = candidate_norms(row, get_problem("gaussian"))
    assert c["n_movable"] == 133**2  # i dx for |i| <= 66 in [-16, 16] at dx 0.24
    assert c["eps_pre_dom"] == pytest.approx(0.01, rel=1e-15)
    assert c["eps_pre_l2n"] == pytest.approx(0.01 / 133, rel=1e-15)
    assert math.isnan(candidate_norms({**row, "eps_pre": math.nan},
                                      get_problem("gaussian"))["eps_pre_l2n"])


def test_every_study_row_carries_the_candidate_norms():
    r = pd.read_csv(ROOT / "results" / "table9" / "runs.csv")
    ok = r.eps_pre.notna()
    assert ok.all()
    np.testing.assert_allclose(r.eps_pre_l2n * np.sqrt(r.n_error_points), r.eps_pre, rtol=1e-14)
    np.testing.assert_allclose(r.eps_pre_dom, r.eps_pre, rtol=1e-14)


@pytest.fixture(scope="module")
def quick_published(tmp_path_factory) -> Path:
    """``harness study published --quick`` beside copies of the committed studies it reads."""
    work = tmp_path_factory.mktemp("pub") / "results"
    for name in STUDIES["published"].reads:
        shutil.copytree(ROOT / "results" / name, work / name)
    shutil.copytree(ROOT / "results" / "cases", work / "cases")
    out = work / "published"
    assert main(["study", "published", "--quick", "--out", str(out), "--store",
                 str(work / "cases"), "--jobs", "2"]) == 0
    return out


def test_table9_side_by_side_is_ours_over_published(quick_published):
    side = pd.read_csv(quick_published / "table9.csv")
    p = pub.table9()
    assert len(side) == (12 * 3 + 4) * 3  # (sph_corrective cells x 3 schemes + fdtd's) x norms
    runs = pd.read_csv(ROOT / "results" / "table9" / "runs.csv")
    for x in side.sample(12, random_state=0).itertuples():
        pp = p[(p.method == x.published_method) & (p.time == x.time) & np.isclose(p.dx, x.dx)
               & (p.perturbation_pct == x.perturbation_pct)].eps_pre.item()
        assert x.published == pp
        corr = {"cspm": "cspm", "csph": "consistent"}.get(x.scheme)
        sel = runs[(runs.method == ("csph" if corr else x.scheme)) & np.isclose(runs.t, x.t)
                   & np.isclose(runs.dx, x.dx) & np.isclose(runs.delta, x.perturbation_pct / 100)]
        if corr:
            sel = sel[sel.correction == corr]
        assert x.n_seeds == len(sel) == (1 if x.perturbation_pct == 0 else 5)
        assert x.ours == pytest.approx(sel[x.norm].mean(), rel=1e-12)
        assert x.ratio == pytest.approx(x.ours / pp, rel=1e-12)
    agree = pd.read_csv(quick_published / "agreement.csv")
    f = agree[(agree.scheme == "fdtd")].set_index("norm")
    s = side[side.scheme == "fdtd"]
    for norm in ("eps_pre", "eps_pre_l2n", "eps_pre_dom"):
        r = s[s.norm == norm].ratio
        assert f.loc[norm, "within_1_5"] == bool((r <= 1.5).all() and (r >= 1 / 1.5).all())


def test_taguchi_and_anova_side_by_side(quick_published):
    ts = pd.read_csv(quick_published / "taguchi.csv")
    assert list(ts.run) == list(range(1, 28))
    np.testing.assert_allclose(ts.published, pub.taguchi_runs().eps_pre, rtol=0)
    np.testing.assert_allclose(ts.ratio_eps_pre_dom, ts.eps_pre_dom / ts.published, rtol=1e-14)
    an = pd.read_csv(quick_published / "anova.csv")
    assert list(an.source) == ["A", "B", "C", "AB", "AC", "BC"]
    for norm in ("eps_pre", "eps_pre_l2n", "eps_pre_dom"):
        assert an[f"{norm}_f_share_pct"].sum() == pytest.approx(100, rel=1e-12)
    # published Table 5 reproduced from the published Table 4 by the same ANOVA, to ~1 %
    from harness.analysis.design import anova
    tab = anova(pub.taguchi_runs().eps_pre.to_numpy()).set_index("source")
    np.testing.assert_allclose(tab.loc[an.source, "f_share_pct"], an.published_f_share_pct,
                               atol=0.2)


def test_sweeps_and_sensitivity(quick_published):
    sw = pd.read_csv(quick_published / "sweeps.csv")
    assert set(sw.sweep) == {"sweep-cfl", "sweep-ratio", "sweep-dx"}
    cfl = pd.read_csv(ROOT / "results" / "sweep-cfl" / "runs.csv")
    cfl = cfl[(cfl.cfl <= 0.4) & (cfl.method == "sph")]
    row = sw[(sw.sweep == "sweep-cfl") & (sw.norm == "eps_pre_dom")].iloc[0]
    assert row.ours_min == pytest.approx(cfl.eps_pre_dom.min(), rel=1e-12)
    assert row.ours_max == pytest.approx(cfl.eps_pre_dom.max(), rel=1e-12)
    sens = pd.read_csv(quick_published / "sensitivity.csv")
    # the quick runs (dx 0.24) have no published cell; table9's regular cells do
    base = sens[np.isclose(sens.dx, 0.12) & np.isclose(sens.half_width, 16.0)]
    # fdtd's best forms are extra rows, each against the published FDTD cell
    assert set(base.scheme) == {"sph", "cspm", "fdtd", "fdtd4", "fdtd4-dablain"}
    assert base.ratio.notna().all()
    quick = sens[np.isclose(sens.dx, 0.24)]
    assert len(quick) == 9 * 2 * 3 and quick.ratio.isna().all()  # 9 cases x 2 times x 3 norms
    assert "Not compared" not in (quick_published / "summary.md").read_text()


def test_published_data_ships_with_the_package():
    for name in ("table9_published.csv", "taguchi_table4_pre.csv", "taguchi_table5_anova.csv",
                 "sweeps_published.csv"):
        assert pub.path(name).is_file()
    with pytest.raises(FileNotFoundError, match="files here: sweeps_published.csv"):
        pub.path("table10.csv")
    t = pub.table9()
    assert len(t) == 16 and t.eps_pre.between(9e-7, 2.5e-5).all()

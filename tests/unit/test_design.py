"""The L27 design and its ANOVA ([E27]), against the published tables and statsmodels."""
import argparse
from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness.cli import anova as anova_cmd
from harness.analysis.design import L27Design, anova, column_ss, optimum, read_responses, two_way_means

#: the published tables, inside the package (harness/published/README.md: what, from where)
FIXTURES = Path(__file__).resolve().parents[2] / "harness" / "published"
PRE = FIXTURES / "taguchi_table4_pre.csv"
PUBLISHED = FIXTURES / "taguchi_table5_anova.csv"


@pytest.fixture
def fixture_files():
    """The two published tables; a missing file fails the tests that need it (never a skip)."""
    missing = [p.name for p in (PRE, PUBLISHED) if not p.is_file()]
    assert not missing, f"fixture file(s) {missing} missing from {FIXTURES}"
    return PRE, PUBLISHED


def test_l27_is_orthogonal():
    arr = L27Design().array
    assert arr.shape == (27, 13)
    for k in range(13):
        assert np.bincount(arr[:, k], minlength=3).tolist() == [9, 9, 9]
    for i, j in combinations(range(13), 2):
        pairs = np.bincount(3 * arr[:, i] + arr[:, j], minlength=9)
        assert pairs.tolist() == [3] * 9, (i + 1, j + 1)


def test_runs_table():
    runs = L27Design().runs()
    assert list(runs.columns) == ["run", "A", "B", "C", "dx", "h", "dt"]
    assert runs["run"].tolist() == list(range(1, 28))
    assert runs.loc[0, ["dx", "h", "dt"]].tolist() == [0.07, 0.06, 5e-5]
    assert runs.loc[26, ["dx", "h", "dt"]].tolist() == [0.05, 0.10, 5e-7]
    # every (A, B, C) combination once: the full factorial
    assert len(set(zip(runs["A"], runs["B"], runs["C"]))) == 27


def test_anova_reproduces_published_table(fixture_files):
    pre, published = fixture_files
    ours = anova(read_responses(pre, "eps_pre_e3") * 1e-3).set_index("source")
    pub = pd.read_csv(published, comment="#").set_index("source")
    assert list(ours.index) == ["A", "B", "C", "AB", "AC", "BC", "Error", "Total"]
    assert (ours.loc[pub.index, "dof"] == pub["dof"]).all()

    def rel(src, col):
        return abs(ours.at[src, col] / pub.at[src, col] - 1)

    for src in ("A", "B", "AB", "Error"):
        assert rel(src, "sum_sq") < 0.015 and rel(src, "mean_sq") < 0.015, src
    for src in ("A", "B", "AB"):
        assert rel(src, "F") < 0.015, src
    for src in ("C", "AC", "BC"):
        assert rel(src, "sum_sq") < 0.03 and rel(src, "mean_sq") < 0.03, src
        assert abs(ours.at[src, "F"] - pub.at[src, "F"]) < 0.01, src
    six = ["A", "B", "C", "AB", "AC", "BC"]
    assert np.allclose(ours.loc[six, "f_share_pct"], pub.loc[six, "f_share_pct"], rtol=0, atol=0.1)
    assert rel("Total", "sum_sq") < 0.015
    assert ours.loc[six, "p_value"].lt(0.05).tolist() == [True, True, False, True, False, False]


def test_total_is_sum_of_column_ss():
    rng = np.random.default_rng(1)
    for _ in range(5):
        y = rng.normal(3.0, 2.0, 27)
        table = anova(y).set_index("source")
        ss_t = ((y - y.mean()) ** 2).sum()
        assert column_ss(y).sum() == pytest.approx(ss_t, rel=1e-12)
        assert table.loc[["A", "B", "C", "AB", "AC", "BC", "Error"], "sum_sq"].sum() == \
            pytest.approx(table.at["Total", "sum_sq"], rel=1e-12)
        assert table["contribution_pct"].iloc[:7].sum() == pytest.approx(100, rel=1e-12)
        assert table["f_share_pct"].iloc[:6].sum() == pytest.approx(100, rel=1e-12)


def test_anova_matches_statsmodels():
    smf = pytest.importorskip("statsmodels.formula.api")
    sm = pytest.importorskip("statsmodels.api")
    design = L27Design()
    # lower-case names: a data column "C" would shadow patsy's C() in the formula
    df = design.runs()[["A", "B", "C"]].rename(columns=str.lower)
    df["y"] = np.random.default_rng(7).lognormal(0.0, 1.0, 27)
    fit = smf.ols("y ~ C(a)*C(b) + C(a)*C(c) + C(b)*C(c)", data=df).fit()
    ref = sm.stats.anova_lm(fit, typ=1)
    ours = anova(df["y"], design).set_index("source")
    names = {"A": "C(a)", "B": "C(b)", "C": "C(c)", "AB": "C(a):C(b)", "AC": "C(a):C(c)",
             "BC": "C(b):C(c)", "Error": "Residual"}
    for src, term in names.items():
        assert ours.at[src, "sum_sq"] == pytest.approx(ref.at[term, "sum_sq"], rel=1e-9), src
        assert ours.at[src, "dof"] == ref.at[term, "df"], src
    for src in ("A", "B", "C", "AB", "AC", "BC"):
        assert ours.at[src, "F"] == pytest.approx(ref.at[names[src], "F"], rel=1e-9), src
        assert ours.at[src, "p_value"] == pytest.approx(ref.at[names[src], "PR(>F)"], rel=1e-6)


def test_two_way_means_and_optimum():
    design = L27Design()
    runs = design.runs()
    # y = 10 + (a - 1)^2 + 2 (b - 2)^2 + 0.1 c: smallest at A level 1 (dx 0.06), B level 2 (h 0.10)
    y = 10 + (runs["A"] - 1) ** 2 + 2 * (runs["B"] - 2) ** 2 + 0.1 * runs["C"]
    table = two_way_means(y, design)
    assert table.shape == (3, 3)
    assert table.index.tolist() == [0.07, 0.06, 0.05]
    assert table.columns.tolist() == [0.06, 0.08, 0.10]
    a, b = np.meshgrid(range(3), range(3), indexing="ij")
    assert np.allclose(table.to_numpy(), 10 + (a - 1) ** 2 + 2 * (b - 2) ** 2 + 0.1)
    assert optimum(y, design) == pytest.approx((0.06, 0.10, 10.1))
    assert optimum(y, design, "A", "C") == pytest.approx((0.06, 5e-5, 10.0 + 2 * 5 / 3))


def test_anova_rejects_bad_y():
    with pytest.raises(ValueError, match="27 finite"):
        anova(np.ones(26))
    with pytest.raises(ValueError, match="not finite"):
        anova(np.r_[np.ones(26), np.nan])


def test_read_responses_run_column_any_order(tmp_path):
    order = np.random.default_rng(3).permutation(27) + 1
    path = tmp_path / "r.csv"
    pd.DataFrame({"run": order, "eps": order * 0.5}).to_csv(path, index=False)
    assert np.array_equal(read_responses(path, "eps"), np.arange(1, 28) * 0.5)
    pd.DataFrame({"run": np.r_[1, np.arange(1, 27)], "eps": 1.0}).to_csv(path, index=False)
    with pytest.raises(ValueError, match="duplicated: \\[1\\]"):
        read_responses(path, "eps")
    pd.DataFrame({"run": np.arange(2, 29), "eps": 1.0}).to_csv(path, index=False)
    with pytest.raises(ValueError, match="out of range: \\[28\\]"):
        read_responses(path, "eps")
    pd.DataFrame({"eps": np.r_[np.ones(26), np.nan]}).to_csv(path, index=False)
    with pytest.raises(ValueError, match="run\\(s\\) \\[27\\]"):
        read_responses(path, "eps")


# --- the command -------------------------------------------------------------------------------

def _bad_inputs(tmp_path) -> dict[str, tuple[Path, str]]:
    """Two bad CSVs: 26 rows, and no eps_pre_e3 column; with the expected message."""
    short, other = tmp_path / "short.csv", tmp_path / "other.csv"
    pd.DataFrame({"run": range(1, 27), "eps_pre_e3": 1.0}).to_csv(short, index=False)
    pd.DataFrame({"run": range(1, 28), "eps_vel": 1.0}).to_csv(other, index=False)
    return {"short": (short, "found 26"), "other": (other, "available columns: run, eps_vel")}


def _check_outputs(out: Path, printed: str) -> None:
    for word in ("source", "sum_sq", "f_share_pct", "AB", "Error", "Total"):
        assert word in printed
    csv = pd.read_csv(out / "anova.csv")
    assert list(csv.columns) == anova_cmd.COLUMNS and len(csv) == 8
    assert csv["sum_sq"].iloc[0] == pytest.approx(1.5944e-3, rel=1e-3)
    md = (out / "anova.md").read_text()
    assert "| source |" in md and "5 % level (p < 0.05): A, B, AB." in md
    assert "contribution_pct" in md and "f_share_pct" in md


def test_cmd_anova_standalone(fixture_files, tmp_path, capsys):
    """The command body through its own parser (independent of the wiring into harness.cli)."""
    from harness.cli import UsageError
    ap = argparse.ArgumentParser()
    anova_cmd.add_parser(ap.add_subparsers(dest="command"))
    out = tmp_path / "out"
    args = ap.parse_args(["anova", str(fixture_files[0]), "--response", "eps_pre_e3",
                          "--scale", "1e-3", "--out", str(out)])
    assert args.func(args) == 0
    _check_outputs(out, capsys.readouterr().out)
    for path, message in _bad_inputs(tmp_path).values():
        bad = tmp_path / "bad"
        args = ap.parse_args(["anova", str(path), "--response", "eps_pre_e3", "--out", str(bad)])
        with pytest.raises(UsageError, match=message):
            args.func(args)
        assert not bad.exists()


def test_cli_anova(fixture_files, tmp_path, capsys):
    from harness.cli import main
    out = tmp_path / "out"
    assert main(["anova", str(fixture_files[0]), "--response", "eps_pre_e3", "--scale", "1e-3",
                 "--out", str(out)]) == 0
    _check_outputs(out, capsys.readouterr().out)


@pytest.mark.parametrize("case", ["short", "other"])
def test_cli_anova_bad_input(tmp_path, capsys, case):
    from harness.cli import main
    path, message = _bad_inputs(tmp_path)[case]
    out = tmp_path / "out"
    assert main(["anova", str(path), "--response", "eps_pre_e3", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()

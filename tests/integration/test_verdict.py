"""Issue 33: ``harness verdict`` rebuilds the committed verdict from the committed studies'
rows, byte for byte, and its figure; the README states it."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from harness.cli import main
from harness.studies.verdict import ENTRIES

ROOT = Path(__file__).resolve().parents[2]
VERDICT = ROOT / "results" / "verdict"


def test_verdict_reproduces_the_committed_one(tmp_path):
    assert main(["verdict", "--results", str(ROOT / "results"), "--out", str(tmp_path)]) == 0
    for name in ("verdict.csv", "verdict.md"):
        assert (tmp_path / name).read_bytes() == (VERDICT / name).read_bytes(), name
    assert (tmp_path / "verdict.png").stat().st_size > 0
    v = pd.read_csv(VERDICT / "verdict.csv")
    assert list(dict.fromkeys(v.problem)) == [e.label for e in ENTRIES]
    # a winner is the cheapest family reaching the target, its factor the next one's ratio
    for (_, tgt), g in v.groupby(["problem", "target"], sort=False):
        reached = g[g.reached].sort_values("seconds")
        if len(reached):
            w = reached.iloc[0]
            assert (g.winner == w.family).all()
            if len(reached) > 1:
                assert w.factor == reached.iloc[1].seconds / w.seconds


def test_verdict_refuses_a_results_tree_without_the_studies(tmp_path, capsys):
    assert main(["verdict", "--results", str(tmp_path), "--out", str(tmp_path / "v")]) == 2
    assert "harness study cputime" in capsys.readouterr().err


def test_readme_headline_is_the_verdict_figure():
    readme = (ROOT / "README.md").read_text()
    assert "results/verdict/verdict.png" in readme.split("## Commands")[0]

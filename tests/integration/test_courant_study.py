"""Issue 33: the courant study (quick) measures every scheme's best-practice Courant number;
the committed one is what each method declares; the comparison studies run it."""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from harness.cli import main
from harness.studies import STUDIES
from harness.studies.courant import FAMILIES, floor2
from methods import get_method
from problems import get_problem

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "results" / "courant" / "best.csv"


@pytest.fixture(scope="module")
def quick_courant(tmp_path_factory):
    out = tmp_path_factory.mktemp("courant") / "courant"
    # in this process: one process loads the compiled kernels once (a pool of 2 beside the other
    # xdist worker costs 60 % more CPU on the 2 cores); table9 keeps the pool path
    assert main(["study", "courant", "--quick", "--out", str(out)]) == 0
    return out


def test_quick_courant_measures_every_scheme(quick_courant):
    best = pd.read_csv(quick_courant / "best.csv")
    schemes = {"sph", "csph", "fdtd", "fdtd4", "fdtd4-dablain", "rbffd"}
    assert set(zip(best.family, best.scheme)) == {("free", s) for s in schemes}
    # the other families' cases (wall treatments, media forms, fitted layouts) in the full study
    full = STUDIES["courant"].cases(False)
    assert {c.tags["family"] for c in full} == set(FAMILIES)
    assert {c.tags["variant"] for c in full if c.tags["family"] == "rigid"} >= {"dummy", "mirror",
                                                                              "conformal", "ghost"}
    assert (best.c_best <= best.c_stable + 1e-12).all() and (best.c_best >= 0.1).all()
    # Yee's phase error falls as C rises to its limit 1/sqrt(2) in every direction [E19]:
    # its best practice is the limit, rounded down
    assert (best[best.scheme == "fdtd"].c_best == floor2(1 / math.sqrt(2))).all()
    rows = pd.read_csv(quick_courant / "courant.csv")
    assert (rows[rows.cfl == 0.1].ratio == 1.0).all()  # the reference is C 0.1
    for f in ("courant.md", "best.md", "courant_ratio.png"):
        assert (quick_courant / f).stat().st_size > 0


def _committed() -> pd.DataFrame:
    if not COMMITTED.is_file():
        pytest.fail(f"{COMMITTED} is missing: run harness study courant")
    return pd.read_csv(COMMITTED)


def test_each_method_declares_the_measured_best_practice():
    """The committed study's best-practice C of every family x scheme is the one the method
    declares, and the study ran the declared value and found it qualifies."""
    best = _committed()
    assert set(best.family) == set(FAMILIES)
    for x in best.itertuples():
        if math.isnan(x.c_best):  # unstable even at C 0.1 (csph at air-water): none declared
            assert math.isnan(x.declared), (x.family, x.scheme)
            continue
        assert x.declared == pytest.approx(x.c_best, abs=1e-12), (x.family, x.scheme)
        assert bool(x.declared_qualifies), (x.family, x.scheme)


@pytest.mark.parametrize("study", ["cputime", "wall", "media", "cylinder", "fluid-cylinder"])
def test_comparison_studies_run_each_scheme_at_its_best_practice(study):
    best = _committed().set_index(["family", "scheme"]).c_best
    n = 0
    for c in STUDIES[study].cases(False):
        if c.tags.get("block", "dx") != "dx":
            continue  # the stability and theta blocks keep their own Courant numbers
        pb, disc, _ = c.resolve()
        cls = get_method(c.method)
        key = (pb.family, cls.scheme(dict(disc.options)))
        if key in best.index and math.isnan(best[key]):
            assert cls.best_cfl(pb, disc) is None, (c, key)  # none declared: the fallback
        elif key in best.index:
            assert disc.cfl(pb.max_sound_speed) == pytest.approx(best[key], rel=1e-12), (c, key)
            n += 1
    assert n > 0
    assert get_problem("wall").family == "rigid"

"""Issue 19: the `media` study (quick): every method and momentum form that runs two media,
the measured R and T, the tables and figures."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.studies import STUDIES


@pytest.fixture(scope="module")
def quick_media(tmp_path_factory):
    out = tmp_path_factory.mktemp("media") / "media"
    # in this process (see test_courant_study): less CPU than a pool beside the other worker
    assert main(["study", "media", "--quick", "--out", str(out)]) in (0, 3)
    return out


def test_quick_media_study_has_every_combination(quick_media):
    rows = pd.read_csv(quick_media / "runs.csv")
    cases = STUDIES["media"].cases(True)
    assert len(rows) == sum(2 for _ in cases)  # two output times each
    assert set(rows.method) == {"sph", "csph", "fdtd"}
    assert set(rows[rows.method == "sph"].form) == {"standard", "number-density"}
    assert set(rows[rows.method == "csph"].form) == {"consistent", "divergence"}
    # a run that diverges is a result, recorded with where and when; none fails otherwise
    assert set(rows.status) <= {"done", "diverged"}
    s = pd.read_csv(quick_media / "media.csv")
    assert {"fdtd", "fdtd4", "fdtd4-dablain"} <= set(s.method)  # FDTD's best forms beside Yee
    fd = s[(s.method == "fdtd") & (s.t == s.groupby(["contrast", "phi"]).t.transform("max"))]
    assert np.isfinite(fd.R).all() and np.isfinite(fd["T"]).all()
    assert (np.sign(fd.R) == np.sign(fd.R_exact)).all()
    for f in ("media.md", "orders.md", "cost.md", "media_eps_dx.png", "media_accuracy_cost.png",
              "media_RT_dx.png", "media_profiles.png"):
        assert (quick_media / f).stat().st_size > 0

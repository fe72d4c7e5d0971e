"""Issue 19: the `fluid-cylinder` study (quick): every method and media form on the penetrable
cylinder, scored at the workshop probes against the exact histories [E54]-[E58]."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.studies import STUDIES


@pytest.fixture(scope="module")
def quick_fluid_cylinder(tmp_path_factory):
    # in this process: each exact spectrum (tens of seconds) is built once for every case and
    # for the tests below, instead of once per pool worker
    out = tmp_path_factory.mktemp("fluid-cylinder") / "fluid-cylinder"
    assert main(["study", "fluid-cylinder", "--quick", "--out", str(out)]) == 0
    return out


def test_quick_fluid_cylinder_study_has_every_combination(quick_fluid_cylinder):
    out = quick_fluid_cylinder
    rows = pd.read_csv(out / "runs.csv")
    cases = STUDIES["fluid-cylinder"].cases(True)
    assert len(rows) == sum(len(c.times) for c in cases) and (rows.status == "done").all()
    assert set(zip(rows.method, rows.treatment)) == {
        ("sph", "standard"), ("sph", "number-density"), ("csph", "divergence"),
        ("csph", "consistent"), ("fdtd", "yee")}
    assert set(rows[rows.method != "fdtd"].layout) == {"regular", "perturbed"}
    last = rows[np.isclose(rows.t, rows.t.max())]
    assert np.isfinite(last.eps_pre).all() and np.isfinite(last.probe_rms).all()
    assert (last.probe_rms <= last.probe_max).all()
    s = pd.read_csv(out / "fluid-cylinder.csv")
    assert set(s.label) >= {"fdtd, grid", "fdtd4, grid", "fdtd4-dablain, grid",
                            "sph number-density, regular", "csph consistent, 10%"}
    # the penetrable disc scatters less than the rigid one: the exact histories differ
    ex = pd.read_csv(out / "exact_probes.csv")
    from problems import get_problem
    rigid = get_problem("cylinder")
    xy = np.array(list(rigid.probes.values()))
    r = rigid.exact_history(xy[:, 0], xy[:, 1], ex.t.to_numpy())
    assert np.max(np.abs(ex[list(rigid.probes)].to_numpy().T - r)) > 1e-3
    for f in ("fluid-cylinder.md", "orders.md", "cost.md", "exact_probes.csv",
              "fluid-cylinder_probes.png", "fluid-cylinder_error_dx.png",
              "fluid-cylinder_accuracy_cost.png", "fluid-cylinder_maps.png"):
        assert (out / f).stat().st_size > 0
    assert not (out / "courant.md").exists()  # no check block in this study

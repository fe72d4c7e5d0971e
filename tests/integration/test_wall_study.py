"""Issue 17: the `wall` study (quick), its orders and its accuracy-cost interpolation."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.studies import STUDIES
from harness.studies.wall import cost_to_reach


@pytest.fixture(scope="module")
def quick_wall(tmp_path_factory):
    out = tmp_path_factory.mktemp("wall") / "wall"
    assert main(["study", "wall", "--quick", "--out", str(out), "--jobs", "2"]) == 0
    return out


def test_quick_wall_study_has_every_combination(quick_wall):
    rows = pd.read_csv(quick_wall / "runs.csv")
    cases = STUDIES["wall"].cases(True)
    assert len(rows) == 2 * len(cases) and (rows.status == "done").all()
    combos = set(zip(rows.method, rows.treatment))
    assert combos == {("sph", "dummy"), ("sph", "mirror"), ("csph", "dummy"),
                      ("csph", "mirror"), ("fdtd", "conformal"), ("fdtd", "staircase"),
                      ("rbffd", "mirror"), ("rbffd", "ghost")}
    assert set(rows[rows.method != "fdtd"].layout) == {"regular", "perturbed", "fitted"}
    # no instability to the last output time; every wall keeps the energy within its bound
    assert np.isfinite(rows.eps_pre).all() and (rows.energy_rel < 1.05).all()
    fd = rows[rows.method == "fdtd"]
    assert np.allclose(fd.energy_rel, 1.0, atol=1e-12)  # the weighted Yee energy is exact
    orders = pd.read_csv(quick_wall / "orders.csv")
    s = pd.read_csv(quick_wall / "wall.csv")
    # FDTD's best forms run beside Yee, each its own line (issue 30)
    assert {f"{m} {tr}, grid" for m in ("fdtd", "fdtd4", "fdtd4-dablain")
            for tr in ("conformal", "staircase")} <= set(orders.label)
    for o in orders.itertuples():  # the fit, recomputed from the summary
        g = s[(s.label == o.label) & (s.t == o.t) & (s.theta == 30.0)].sort_values("dx")
        assert o.order == pytest.approx(np.polyfit(np.log(g.dx), np.log(g.eps_pre), 1)[0],
                                        rel=1e-9)
    # rbffd's curved-wall closure runs on the straight wall beside its mirror images (issue 32)
    assert {f"rbffd {tr}, {lay}" for tr in ("mirror", "ghost")
            for lay in ("cut", "fitted")} <= set(orders.label)
    for f in ("wall.md", "orders.md", "cost.md", "wall_eps_dx.png", "wall_accuracy_cost.png",
              "wall_eps_theta.png", "wall_error_maps.png"):
        assert (quick_wall / f).stat().st_size > 0


def test_cost_to_reach_interpolates_between_the_bracketing_levels():
    s = pd.DataFrame(dict(label=["a"] * 3 + ["b"] * 2, theta=30.0, t=0.02,
                          dx=[0.2, 0.1, 0.05, 0.2, 0.1], eps_pre=[4e-2, 1.6e-2, 4e-3, 2e-2, 1.5e-2],
                          wall_s=[1.0, 8.0, 64.0, 2.0, 4.0]))
    c = cost_to_reach(s).set_index("label")
    # a: eps 1.6e-2 at 8 s and 4e-3 at 64 s; log-log: 1e-2 at 8 * 8^(log(1.6)/log(4))
    assert c.loc["a", "wall_s_to_0.01"] == pytest.approx(8 * 8 ** (math.log(1.6) / math.log(4)))
    assert c.loc["a", "wall_s_to_0.003"] != c.loc["a", "wall_s_to_0.003"]  # never extrapolated
    assert math.isnan(c.loc["b", "wall_s_to_0.01"])
    assert not c.loc["a", "bound_0.01"]
    s.loc[0, "eps_pre"] = 5e-3  # the coarsest level reaches 1e-2: its seconds, a bound
    c = cost_to_reach(s).set_index("label")
    assert c.loc["a", "wall_s_to_0.01"] == 1.0 and c.loc["a", "bound_0.01"]

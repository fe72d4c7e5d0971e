"""Issue 18: the `cylinder` study (quick) and `harness exact`."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.studies import STUDIES
from harness.studies.cylinder import RIGID, TABLE_TAUS, scattered_split
from problems import get_problem


@pytest.fixture(scope="module")
def quick_cylinder(tmp_path_factory):
    # in this process: each exact spectrum (tens of seconds) is built once for every case and
    # for the tests below, instead of once per pool worker
    out = tmp_path_factory.mktemp("cylinder") / "cylinder"
    assert main(["study", "cylinder", "--quick", "--out", str(out)]) == 0
    return out


def test_quick_cylinder_study_has_every_combination(quick_cylinder):
    rows = pd.read_csv(quick_cylinder / "runs.csv")
    cases = STUDIES["cylinder"].cases(True)
    assert len(rows) == sum(len(c.times) for c in cases) and (rows.status == "done").all()
    combos = set(zip(rows.method, rows.treatment))
    assert combos == {("sph", "dummy"), ("sph", "mirror"), ("csph", "dummy"),
                      ("csph", "mirror"), ("fdtd", "conformal"), ("fdtd", "staircase"),
                      ("rbffd", "ghost"), ("rbffd", "mirror")}
    assert set(rows[rows.method != "fdtd"].layout) == {"regular", "perturbed", "fitted"}
    last = rows[np.isclose(rows.t, rows.t.max())]
    # no instability to c0 t = 10; every case scored at its probes
    assert np.isfinite(last.eps_pre).all() and np.isfinite(last.probe_rms).all()
    assert (last.probe_rms <= last.probe_max).all()
    assert np.allclose(last.probe_rms, last[["probe_rms_A", "probe_rms_B", "probe_rms_C"]].max(axis=1))
    s = pd.read_csv(quick_cylinder / "cylinder.csv")
    orders = pd.read_csv(quick_cylinder / "orders.csv")
    assert {f"{m} {tr}, grid" for m in ("fdtd", "fdtd4", "fdtd4-dablain")
            for tr in ("conformal", "staircase")} <= set(orders.label)
    for o in orders.itertuples():  # the fit, recomputed from the summary
        if o.n_levels < 2:  # rbffd's curved mirror is refused at dx 0.2 (a small disc)
            assert math.isnan(o.order_probe_rms)
            continue
        g = s[(s.label == o.label) & (s.block == "dx") & np.isclose(s.t, s.t.max())].sort_values("dx")
        assert o.order_probe_rms == pytest.approx(
            np.polyfit(np.log(g.dx), np.log(g.probe_rms), 1)[0], rel=1e-9)
    # rbffd with both closures, each its own line (issue 32; degree 2 in the full study only)
    assert {f"rbffd {tr}, {lay}" for tr in ("ghost", "mirror")
            for lay in ("cut", "fitted", "10%")} <= set(orders.label)
    assert {"degree": 2} in [dict(f) for f in RIGID.extra_forms["rbffd"]]
    assert any(c.disc.get("degree") == 2 for c in STUDIES["cylinder"].cases(False))
    for f in ("cylinder.md", "orders.md", "cost.md", "courant.md", "exact_probes.csv",
              "attribution.md",
              "cylinder_probes.png", "cylinder_error_dx.png", "cylinder_accuracy_cost.png",
              "cylinder_maps.png"):
        assert (quick_cylinder / f).stat().st_size > 0


def test_attribution_splits_probe_a_s_error_at_the_scattered_arrival(quick_cylinder):
    """The error's RMS before and after the split are the two parts of its RMS over the
    window (so they bracket it), and the whole is the summary's probe A error."""
    at = pd.read_csv(quick_cylinder / "attribution.csv")
    s = pd.read_csv(quick_cylinder / "cylinder.csv")
    s = s[(s.block == "dx") & np.isclose(s.t, s.t.max()) & s.probe_rms_A.notna()]
    assert len(at) == len(s)
    for x in at.itertuples():
        ref = s[(s.label == x.label) & np.isclose(s.dx, x.dx)].probe_rms_A
        assert x.whole == pytest.approx(float(ref.iloc[0]), rel=1e-12)
        assert min(x.before, x.after) <= x.whole * (1 + 1e-12)
        assert x.whole <= max(x.before, x.after) * (1 + 1e-12)
    pb = get_problem("cylinder")
    tau = scattered_split(pb) * pb.medium.c0
    # between the direct pulse's arrival (6.40) and the first scattered one (8.33 at A)
    assert math.hypot(4, 5) < tau < 8.3


def test_exact_probe_table_is_the_exact_history(quick_cylinder):
    ex = pd.read_csv(quick_cylinder / "exact_probes.csv")
    assert list(ex.c0_t) == list(TABLE_TAUS)
    pb = get_problem("cylinder")
    for name, (x, y) in pb.probes.items():
        direct = [pb.exact(np.array([x]), np.array([y]), t).p[0] for t in ex.t[::4]]
        assert np.allclose(ex[name][::4], direct, rtol=0, atol=1e-10)


def test_harness_exact_writes_every_problem_s_reference(tmp_path, capsys):
    pts = tmp_path / "pts.csv"
    pd.DataFrame({"x": [0.0, -5.0, 0.1], "y": [5.0, 0.0, 0.2]}).to_csv(pts, index=False)
    out = tmp_path / "exact.csv"
    c0 = get_problem("cylinder").medium.c0
    assert main(["exact", "--problem", "cylinder", "--points", str(pts), "--times",
                 f"{6 / c0!r},{10 / c0!r}", "--out", str(out)]) == 0
    df = pd.read_csv(out)
    assert list(df.columns) == ["t", "x", "y", "p", "u", "v", "rho", "in_error_region"]
    assert len(df) == 6
    pb = get_problem("cylinder")
    for t, g in df.groupby("t"):
        e = pb.exact(g.x.to_numpy(), g.y.to_numpy(), t)
        assert np.array_equal(g.p.to_numpy(), e.p) and np.array_equal(g.u.to_numpy(), e.u)
    inside = df[df.x == 0.1]  # (0.1, 0.2) is in the cylinder: no fluid, no error region
    assert not inside.in_error_region.any() and (inside.p == 0).all()
    assert df[df.x != 0.1].in_error_region.all()
    # inline points, problem parameters, every registered problem
    for name in ("gaussian", "plane-wave", "wall"):
        assert main(["exact", "--problem", name, "--points", "0.1,0.2;1,1", "--times", "0.001"]) == 0
    assert main(["exact", "--problem", "wall", "--points", "0,0", "--param", "theta=15",
                 "--times", "0.001"]) == 0
    capsys.readouterr()
    assert main(["exact", "--problem", "nope", "--points", "0,0"]) == 2
    assert "valid choices" in capsys.readouterr().err
    assert main(["exact", "--problem", "wall", "--points", "0,0", "--param", "phi=3"]) == 2
    assert "theta" in capsys.readouterr().err
    assert main(["exact", "--problem", "wall", "--points", "0;0"]) == 2
    assert main(["exact", "--problem", "wall", "--points", "0,0", "--times", "-1"]) == 2
    assert not math.isnan(df.p.iloc[0])

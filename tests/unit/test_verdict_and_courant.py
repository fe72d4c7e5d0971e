"""The verdict's and the courant study's arithmetic on rows with known answers: seconds to a
target interpolated log-log between the bracketing levels, the winner and its factor, the
level a family would need (extrapolated from its order), the lower envelope of a family's
points; a scheme's best-practice C interpolated to the 1 % line or stopped by a divergence."""
from __future__ import annotations

import math

import pandas as pd
import pytest

from harness.studies.courant import best_c, floor2
from harness.studies.verdict import Entry, pareto, verdict


def _rows(method, dxs, errs, secs, **cols):
    return [dict(method=method, dx=dx, eps_rel=e, wall_step_s=s, t=0.02, status="done",
                 layout="regular", delta=0.0, seed=0, n_points=1, cfl=0.5, **cols)
            for dx, e, s in zip(dxs, errs, secs)]


def test_verdict_interpolates_names_the_winner_and_extrapolates_the_rest():
    # fdtd: 4e-2 at 1 s, 1e-2 at 8 s (order 2 in dx); sph: 5e-2, 2.5e-2 (order 1), 10 s, 80 s
    rows = pd.DataFrame(_rows("fdtd", [0.2, 0.1], [4e-2, 1e-2], [1.0, 8.0], fdtd_order=2,
                              fdtd_time="leapfrog")
                        + _rows("sph", [0.2, 0.1], [5e-2, 2.5e-2], [10.0, 80.0]))
    e = Entry("toy", "toy", targets=(0.03, 0.01, 0.005))
    v = verdict(rows, e).set_index(["target", "family"])
    # 3e-2 lies between fdtd's levels: log-log, f = log(4/3)/log(4) of the way from 1 s to 8 s
    f = math.log(4 / 3) / math.log(4)
    assert v.loc[(0.03, "fdtd"), "seconds"] == pytest.approx(8.0 ** f)
    assert v.loc[(0.03, "sph"), "seconds"] == pytest.approx(
        10 * 8 ** (math.log(5 / 3) / math.log(2)))
    assert v.loc[(0.03, "fdtd"), "winner"] == "fdtd"
    assert v.loc[(0.03, "fdtd"), "factor"] == pytest.approx(
        v.loc[(0.03, "sph"), "seconds"] / v.loc[(0.03, "fdtd"), "seconds"])
    # 1e-2: fdtd reaches it at its finest level; sph does not: order 1 from 2.5e-2 at 0.1
    assert v.loc[(0.01, "fdtd"), "seconds"] == pytest.approx(8.0)
    assert not v.loc[(0.01, "sph"), "reached"]
    assert v.loc[(0.01, "sph"), "extrapolated_dx"] == pytest.approx(0.1 * 0.01 / 0.025)
    assert math.isnan(v.loc[(0.01, "fdtd"), "factor"])  # the only family to reach it
    # 5e-3: nobody; fdtd's level from order 2: 0.1 sqrt(0.5)
    assert v.loc[(0.005, "fdtd"), "extrapolated_dx"] == pytest.approx(0.1 * math.sqrt(0.5))
    assert v.loc[(0.005, "fdtd"), "winner"] == ""


def test_pareto_keeps_the_points_nothing_beats():
    g = pd.DataFrame(dict(seconds=[1, 2, 3, 4], err=[0.5, 0.6, 0.2, 0.3]))
    assert list(pareto(g).err) == [0.5, 0.2]


def _series(cs, ratios, stable=None, n=1):
    stable = stable or [True] * len(cs)
    return pd.DataFrame([dict(family="free", method="m", variant="", layout_label="regular",
                              dx=0.1 * (k + 1), cfl=c, ratio=r, stable=s, on_grid=True)
                         for k in range(n) for c, r, s in zip(cs, ratios, stable)])


def test_best_c_interpolates_to_the_one_percent_line():
    b = best_c(_series([0.1, 0.2, 0.3], [1.0, 1.004, 1.016]))
    # 1.01 is half-way from 1.004 to 1.016: C 0.25
    assert b["c_best"] == pytest.approx(0.25) and b["c_stable"] == pytest.approx(0.3)


def test_best_c_stops_at_a_divergence_and_a_more_accurate_c_qualifies():
    b = best_c(_series([0.1, 0.2, 0.3, 0.4], [1.0, 0.9, 0.8, math.nan],
                       [True, True, True, False]))
    assert b["c_best"] == pytest.approx(0.3) and b["c_stable"] == pytest.approx(0.3)
    assert b["found"].startswith("diverges")
    assert floor2(0.70710678) == 0.7 and floor2(0.3) == 0.3

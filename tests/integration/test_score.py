"""Issue 34: `harness score` scores an outside code's output with the suite's own norms.

The suite's own runs, written out as an outside code would write them and scored back, give
their case records' errors to round-off; every bad input is refused before any exact solution
is evaluated, naming the problem; the example's own numpy Yee joins the cputime study's
figures."""
from __future__ import annotations

import hashlib
import math
import runpy
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import harness.study.score as score_module
from harness.cli import EXIT_USAGE, main
from harness.study.case import EPS_KEYS, run_case
from methods import Fields, resolve_discretisation
from problems import get_problem

ROOT = Path(__file__).resolve().parents[2]
CPUTIME = ROOT / "results" / "cputime"
#: the same float64 operations on the same numbers, in another order at most (the RMS's sum)
ROUND_OFF = 1e-12


def fields_table(fields: dict[float, Fields]) -> pd.DataFrame:
    """A run's fields as an outside code writes them: one row per point and output time, the
    fields that share points in one row (a staggered grid's others on rows of their own, the
    rest of the row empty), each field's own time in t_F."""
    parts = []
    for t, f in sorted(fields.items()):
        groups: list[tuple[np.ndarray, np.ndarray, dict]] = []
        for name in ("p", "u", "v", "rho"):
            s = getattr(f, name)
            for gx, gy, cols in groups:
                if gx.shape == s.x.shape and np.array_equal(gx, s.x) and np.array_equal(gy, s.y):
                    break
            else:
                cols = {}
                groups.append((s.x, s.y, cols))
            cols[name], cols[f"t_{name}"] = s.values, s.t
        for gx, gy, cols in groups:
            parts.append(pd.DataFrame({"x": gx, "y": gy, "t": t, **cols}))
    return pd.concat(parts, ignore_index=True)


def _score(argv: list[str]) -> pd.DataFrame:
    assert main(["score", *argv]) == 0
    return pd.read_csv(argv[argv.index("--out-csv") + 1])


@pytest.mark.parametrize("method", ["sph", "fdtd"])
def test_a_suite_run_scored_from_its_csv_gives_its_record(method, tmp_path, capsys):
    """sph (every field at its particles) and fdtd (p', rho' at cell centres, u and v on the
    faces half a step earlier) on the Gaussian at both output times: the scored rows are the
    case record's errors to round-off, from the CSV and from an .npz; the row carries the
    columns of a study's runs.csv."""
    g = get_problem("gaussian")
    disc = resolve_discretisation(g, dx=0.4)
    res = run_case(g, method, disc, list(g.output_times))
    table = fields_table(res.fields)
    csv, scores = tmp_path / "run.csv", tmp_path / "scores.csv"
    table.to_csv(csv, index=False)
    base = ["--problem", "gaussian", "--dx", "0.4", "--dt", repr(disc.dt), "--seconds", "2.5",
            "--out-csv", str(scores)]
    rows = _score(["--fields", str(csv), "--label", f"{method} again", *base])
    assert len(rows) == len(res.records) == 2
    for rec in res.records:
        row = rows[np.isclose(rows.t, rec["t"], rtol=1e-15)].iloc[0]
        for k in EPS_KEYS:
            assert row[k] == pytest.approx(rec[k], rel=ROUND_OFF, abs=0), k
        assert row.n_error_points == rec["n_error_points"] and row.t_actual == rec["t_actual"]
    runs_cols = set(pd.read_csv(CPUTIME / "runs.csv").columns)
    core = {"case", "status", "problem", "method", "layout", "delta", "seed", "dx", "h", "dt",
            "cfl", "t", "t_actual", "n_points", "n_error_points", "steps", "wall_s", "cpu_s",
            "wall_setup_s", "wall_step_s", "diverged", "error", "code_version", "concurrency",
            "n_movable", "eps_pre_l2n", "eps_pre_dom", *EPS_KEYS}
    assert core <= runs_cols and core <= set(rows.columns)
    assert (rows.method == f"{method} again").all() and (rows.wall_s == 2.5).all()
    assert rows.cfl.iloc[0] == pytest.approx(disc.cfl(g.c0), rel=ROUND_OFF)
    if method == "sph":  # co-located fields: the same numbers from an .npz of arrays
        npz = tmp_path / "run.npz"
        np.savez(npz, **{c: table[c].to_numpy() for c in table.columns})
        again = _score(["--fields", str(npz), "--label", "from npz", *base])
        a, b = again[again.method == "from npz"], rows
        for k in EPS_KEYS:
            np.testing.assert_allclose(a[k].to_numpy(), b[k].to_numpy(), rtol=ROUND_OFF, atol=0)
        # scoring the same run again replaces its rows, it does not add to them
        assert len(_score(["--fields", str(npz), "--label", "from npz", *base])) == 4
        assert "2 earlier row(s) of the same run replaced" in capsys.readouterr().out


def test_cylinder_probe_histories_scored_from_csv_give_the_record(tmp_path):
    """fdtd on the rigid cylinder at dx 0.4 (C 0.5: 21 probe samples), its probe histories
    written as probe, t, p and its fluid cells' fields at the last output time: the scored row
    is the record's probe errors [E44] and field errors [E24] to round-off, on one row, and
    joins the committed cylinder study's figures."""
    pb = get_problem("cylinder")
    disc = resolve_discretisation(pb, dx=0.4, cfl=0.5)
    t_last = pb.output_times[-1]
    res = run_case(pb, "fdtd", disc, [t_last])
    rec = res.records[-1]
    a = res.probes
    hist = pd.DataFrame({"probe": np.repeat(a["probe_names"], a["probe_t"].size),
                         "t": np.tile(a["probe_t"], a["probe_names"].size),
                         "p": a["probe_p"].ravel()})
    probes, fields = tmp_path / "probes.csv", tmp_path / "fields.csv"
    hist.to_csv(probes, index=False)
    table = fields_table(res.fields)
    # FDTD's grid covers the cylinder too: an outside code gives its fluid points only
    fluid = pb.geometry.distance_to_solid(table.x.to_numpy(), table.y.to_numpy()) >= 0
    table[fluid].to_csv(fields, index=False)
    figs = tmp_path / "figures"
    rows = _score(["--problem", "cylinder", "--probes", str(probes), "--fields", str(fields),
                   "--dx", "0.4", "--dt", repr(disc.dt), "--label", "fdtd again",
                   "--seconds", "1.5", "--out-csv", str(tmp_path / "scores.csv"),
                   "--study", str(ROOT / "results" / "cylinder"), "--out", str(figs)])
    assert len(rows) == 1 and rows.t.iloc[0] == t_last
    row = rows.iloc[0]
    keys = [k for k in rec if k.startswith("probe_")] + list(EPS_KEYS)
    assert len(keys) == 8 + len(EPS_KEYS)
    for k in keys:
        assert row[k] == pytest.approx(rec[k], rel=ROUND_OFF, abs=0), k
    assert row.n_error_points == rec["n_error_points"]
    # the cylinder study's own figures (probe error against dx and cost) with the point added
    for f in ("cylinder_error_dx", "cylinder_accuracy_cost"):
        assert "fdtd again (scored)" in (figs / f"{f}.svg").read_text()


def test_the_exact_solution_at_any_points_scores_zero(tmp_path, capsys):
    """`harness exact`'s own table at scattered points (its extra column ignored, with a
    warning): every error is exactly 0, over every point (the Gaussian's region is its whole
    domain)."""
    rng = np.random.default_rng(3)
    pts = tmp_path / "points.csv"
    pd.DataFrame({"x": rng.uniform(-16, 16, 400), "y": rng.uniform(-16, 16, 400)}).to_csv(
        pts, index=False)
    exact = tmp_path / "exact.csv"
    assert main(["exact", "--problem", "gaussian", "--points", str(pts), "--out",
                 str(exact)]) == 0
    rows = _score(["--problem", "gaussian", "--fields", str(exact), "--label", "exact",
                   "--out-csv", str(tmp_path / "scores.csv")])
    assert "in_error_region ignored" in capsys.readouterr().err
    assert list(rows.t) == [0.02, 0.04] and (rows.n_error_points == 400).all()
    assert (rows[list(EPS_KEYS)].to_numpy() == 0).all()
    assert rows.dx.isna().all() and rows.eps_pre_l2n.isna().all()  # no --dx given


# -- refusals -------------------------------------------------------------------------------

@pytest.fixture
def no_work(monkeypatch):
    """Scoring raises: a refusal that reaches the norms was not refused before any work."""
    def boom(*a, **k):
        raise AssertionError("the norms were evaluated before the refusal")
    monkeypatch.setattr(score_module, "error_norms", boom)
    monkeypatch.setattr(score_module, "probe_errors", boom)


def _gaussian_fields(spacing: float = 0.8, t: float = 0.02) -> pd.DataFrame:
    xs = np.arange(-16.0, 16.0 + 1e-9, spacing)
    x, y = (a.ravel() for a in np.meshgrid(xs, xs, indexing="ij"))
    return pd.DataFrame({"x": x, "y": y, "t": t, "p": 0.0, "u": 0.0, "v": 0.0, "rho": 0.0})


def _cylinder_probes(times=(7.0, 8.0, 9.0)) -> pd.DataFrame:
    c0 = get_problem("cylinder").medium.c0
    return pd.DataFrame([{"probe": n, "t": tau / c0, "p": 0.0} for n in "ABC" for tau in times])


def _refused(tmp_path, capsys, problem: str, flag: str, data, *extra: str,
             name: str = "in.csv") -> str:
    """Write ``data`` (a frame, or text), score it, and return the refusal's message; it must
    exit with EXIT_USAGE, name the problem and leave no scores file."""
    path = tmp_path / name
    if isinstance(data, pd.DataFrame):
        data.to_csv(path, index=False)
    elif isinstance(data, dict):
        np.savez(path, **data)
    else:
        path.write_text(data)
    out = tmp_path / "scores.csv"
    capsys.readouterr()
    code = main(["score", "--problem", problem, flag, str(path), "--label", "x",
                 "--out-csv", str(out), *extra])
    err = capsys.readouterr().err
    assert code == EXIT_USAGE, err
    assert not out.exists()
    return err


def test_every_bad_fields_input_is_refused_before_any_work(tmp_path, capsys, no_work):
    good = _gaussian_fields()

    def refused(data, *extra, name="in.csv"):
        err = _refused(tmp_path, capsys, "gaussian", "--fields", data, *extra, name=name)
        assert "gaussian" in err
        return err

    # missing columns, named with what a fields table needs
    err = refused(good.drop(columns="p"))
    assert "missing column(s) p" in err and "x, y, t, p" in err
    assert "missing column(s) t" in refused(good.drop(columns="t"))
    assert "give both velocity components" in refused(good.drop(columns="v"))
    # times that are not output times, naming them
    err = refused(good.assign(t=0.03))
    assert "not among the output times" in err and "0.02, 0.04" in err
    # a sample time off the output time: needs the code's dt, and lies within one step of it
    assert "--dt" in refused(good.assign(t_p=0.0199))
    assert "more than one time step" in refused(good.assign(t_p=0.0199), "--dt", "1e-5")
    # points outside the domain
    bad = good.copy()
    bad.loc[5, "x"] = 16.5
    err = refused(bad)
    assert "outside the domain [-16, 16] x [-16, 16]" in err and "line 7" in err
    # NaN (written out, or in an .npz) and infinite values; text that is no number
    bad = good.copy()
    bad.loc[3, "p"] = np.nan
    assert "line 5" in refused(bad.to_csv(index=False, na_rep="nan"))
    assert "NaN" in refused(bad.to_csv(index=False, na_rep="NaN"))
    assert "infinite" in refused(good.assign(u=np.inf))
    assert "not a finite number" in refused(good.to_csv(index=False).replace("0.0\n", "zero\n", 1))
    assert "NaN or infinite" in refused({c: bad[c].to_numpy() for c in bad.columns},
                                        name="in.npz")
    # too few points in the error region to score
    err = refused(good.iloc[:10])
    assert "only 10 points of p" in err and "at least 25" in err
    # rows without any value, points twice
    bad = good.copy()
    bad.loc[2, ["p", "u", "v", "rho"]] = np.nan  # empty cells: nothing on this row
    assert "hold no field value" in refused(bad)
    assert "given twice" in refused(pd.concat([good, good.iloc[:3]]))
    # a problem without probes has no probe histories to score
    err = _refused(tmp_path, capsys, "gaussian", "--probes", _cylinder_probes())
    assert "gaussian declares no probes" in err
    # unknown problem, bad parameter, bad numbers, nothing to score, not a scores file
    err = _refused(tmp_path, capsys, "nope", "--fields", good)
    assert "valid choices" in err and "gaussian" in err
    assert "gaussian's parameters: A, b" in refused(good, "--param", "radius=2")
    err = _refused(tmp_path, capsys, "gaussian", "--fields", good, "--dx", "-1")
    assert "--dx must be a positive" in err
    capsys.readouterr()
    assert main(["score", "--problem", "gaussian", "--label", "x"]) == EXIT_USAGE
    assert "nothing to score" in capsys.readouterr().err
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    good.to_csv(tmp_path / "in.csv", index=False)
    assert main(["score", "--problem", "gaussian", "--fields", str(tmp_path / "in.csv"),
                 "--label", "x", "--out-csv", str(tmp_path / "other.csv")]) == EXIT_USAGE
    assert "not a scores file" in capsys.readouterr().err


def test_every_bad_probe_or_solid_input_is_refused_before_any_work(tmp_path, capsys, no_work):
    good = _cylinder_probes()

    def refused(data, flag="--probes", *extra):
        err = _refused(tmp_path, capsys, "cylinder", flag, data, *extra)
        assert "cylinder" in err
        return err

    assert "missing column(s) probe" in refused(good.drop(columns="probe"))
    err = refused(good.replace({"probe": {"B": "D"}}))
    assert "'D'" in err and "its probes: A, B, C" in err
    assert "no history for probe(s) C" in refused(good[good.probe != "C"])
    c0 = get_problem("cylinder").medium.c0
    err = refused(pd.concat([good, pd.DataFrame([{"probe": "A", "t": 11 / c0, "p": 0.0}])]))
    assert "outside cylinder's probe window" in err and "c0 t = 6 to 10" in err
    bad = good.copy()
    bad.loc[1, "p"] = np.nan
    assert "not a finite number" in refused(bad.to_csv(index=False, na_rep="nan"))
    assert "column p is empty" in refused(bad)
    assert "other times than probe A" in refused(good.drop(index=4))
    assert "given twice" in refused(pd.concat([good, good.iloc[:1]]))
    # fields: a point inside the rigid cylinder
    xs = np.arange(-8.0, 8.01, 0.5)
    x, y = (a.ravel() for a in np.meshgrid(xs, xs, indexing="ij"))
    fields = pd.DataFrame({"x": x, "y": y, "t": 10 / c0, "p": 0.0})
    err = refused(fields, "--fields")
    assert "inside a solid" in err and "x = 0, y = 0" in err


def test_study_figures_are_refused_where_they_cannot_be_drawn(tmp_path, capsys, no_work):
    fields = _gaussian_fields()
    study = ["--study", str(CPUTIME), "--seconds", "1"]
    err = _refused(tmp_path, capsys, "gaussian", "--fields", fields, *study)
    assert "--study needs --out" in err
    err = _refused(tmp_path, capsys, "gaussian", "--fields", fields, *study, "--out",
                   str(ROOT / "results" / "score"))
    assert "the results of the study" in err
    err = _refused(tmp_path, capsys, "gaussian", "--fields", fields.assign(t=0.04), *study,
                   "--out", str(tmp_path / "fig"))
    assert "eps_pre at t = 0.02 s" in err
    err = _refused(tmp_path, capsys, "gaussian", "--fields", fields, "--study", str(CPUTIME),
                   "--out", str(tmp_path / "fig"))
    assert "--seconds" in err
    err = _refused(tmp_path, capsys, "gaussian", "--fields", fields, "--param", "b=0.4", *study,
                   "--out", str(tmp_path / "fig"))
    assert "parameters" in err
    err = _refused(tmp_path, capsys, "cylinder", "--probes", _cylinder_probes(), *study,
                   "--out", str(tmp_path / "fig"))
    assert "no finished cases of problem cylinder; its problems: gaussian" in err
    err = _refused(tmp_path, capsys, "gaussian", "--fields", fields, "--study", str(tmp_path),
                   "--out", str(tmp_path / "fig"))
    assert "meta.json" in err
    err = _refused(tmp_path, capsys, "gaussian", "--fields", fields, "--out", str(tmp_path))
    assert "give --study" in err
    assert not (tmp_path / "fig").exists()


# -- the example ----------------------------------------------------------------------------

def _digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.iterdir()}


def test_score_external_example_joins_the_cputime_figures(tmp_path, monkeypatch):
    """examples/score_external.py --quick: its numpy Yee's levels scored (eps_pre falls with
    dx at Yee's order or near it) and drawn on the cputime study's figures in its own folder;
    the committed results are untouched."""
    before = _digests(CPUTIME)
    out = tmp_path / "example"
    script = ROOT / "examples" / "score_external.py"
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", [str(script), "--quick", "--out", str(out)])
    runpy.run_path(str(script), run_name="__main__")
    scores = pd.read_csv(out / "scores.csv").sort_values("dx")
    assert list(scores.dx) == [0.2, 0.4] and (scores.method == "numpy yee").all()
    assert (scores.t == 0.02).all() and (scores.n_error_points == scores.n_points).all()
    order = math.log(scores.eps_pre.iloc[1] / scores.eps_pre.iloc[0]) / math.log(2)
    assert 1.2 < order < 2.5  # second-order Yee, pre-asymptotic at these coarse levels
    for f in ("accuracy_cost", "error_dx"):
        for ext in ("png", "svg"):
            assert (out / f"{f}.{ext}").stat().st_size > 0
    assert "numpy yee (scored)" in (out / "accuracy_cost.svg").read_text()
    assert _digests(CPUTIME) == before

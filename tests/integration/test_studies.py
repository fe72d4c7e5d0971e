"""Study framework (issue 5): quick studies, case store, resume after SIGKILL, Dask, report."""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.study.store import CaseStore
from harness.studies import STUDIES
from harness.studies.common import by_scheme
from harness.study.report import report_study
from harness.study.runner import run_study
from harness.study.spec import CaseSpec, Study

from . import held

ROOT = Path(__file__).resolve().parents[2]
TIMING = ("wall", "cpu")


def numbers(csv: Path) -> pd.DataFrame:
    """A runs.csv without its timing columns (wall/CPU seconds differ run to run)."""
    df = pd.read_csv(csv)
    return df[[c for c in df.columns if not c.startswith(TIMING)]]


def harness_cmd(*args: str) -> list[str]:
    return [sys.executable, "-c", "import sys; from harness.cli import main; sys.exit(main())",
            *args]


@pytest.fixture(scope="module")
def table9_ref(tmp_path_factory) -> Path:
    """table9 --quick through the local process pool (2 workers), timed for the CI budget."""
    out = tmp_path_factory.mktemp("ref") / "table9"
    assert main(["study", "table9", "--quick", "--out", str(out), "--jobs", "2"]) == 0
    return out


def test_table9_quick_has_every_row(table9_ref):
    rows = pd.read_csv(table9_ref / "runs.csv")
    assert (rows["status"] == "done").all()
    spec = STUDIES["table9"].cases(True)
    assert len(rows) == 2 * len(spec)  # two output times per case
    form = rows.correction.fillna("")  # csph runs its default form and the published cspm
    # ... and fdtd its (2,2), (2,4) and (2,4)+dablain forms
    order, time = rows.fdtd_order.fillna(0), rows.fdtd_time.fillna("")
    for m, f, o, tm in (("sph", "", 0, ""), ("csph", "consistent", 0, ""),
                        ("csph", "cspm", 0, ""), ("fdtd", "", 2, "leapfrog"),
                        ("fdtd", "", 4, "leapfrog"), ("fdtd", "", 4, "dablain")):
        for dx in (0.4, 0.32):
            for d in ((0.0,) if m == "fdtd" else (0.0, 0.05, 0.10)):
                for t in (0.02, 0.04):
                    sel = rows[(rows.method == m) & (form == f) & (order == o) & (time == tm)
                               & (rows.dx == dx) & (rows.delta == d) & (rows.t == t)]
                    assert len(sel) == (1 if d == 0 else 2), (m, f, o, tm, dx, d, t)
    # the table is the mean / sample std over seeds of the tidy rows, recomputed here
    tab = pd.read_csv(table9_ref / "table9.csv")
    sel = rows[(rows.method == "csph") & (form == "consistent") & (rows.dx == 0.32)
               & (rows.delta == 0.10) & (rows.t == 0.04)]
    r = tab[(tab.method == "csph") & (tab.dx == 0.32) & (tab.delta == 0.10) & (tab.t == 0.04)].iloc[0]
    assert r.eps_pre_mean == pytest.approx(np.mean(sel.eps_pre), rel=1e-9)
    assert r.eps_pre_std == pytest.approx(np.std(sel.eps_pre, ddof=1), rel=1e-6)
    md = (table9_ref / "table9.md").read_text()
    fdtd = [line for line in md.splitlines() if line.startswith("| fdtd")]
    assert len(fdtd) == 2 * 3 and all(line.count("n/a") == 4 for line in fdtd)
    for f in ("table9.png", "table9.svg", "meta.json"):
        assert (table9_ref / f).stat().st_size > 0


def test_convergence_quick(tmp_path):
    out = tmp_path / "convergence"
    # in this process (see test_courant_study); table9 above keeps the pool path
    assert main(["study", "convergence", "--quick", "--out", str(out)]) == 0
    rows = pd.read_csv(out / "runs.csv")
    assert (rows["status"] == "done").all()
    # (sph, csph, cspm, rbffd) x 3 layouts x 3 dx + fdtd x 3 dx + its two best forms x 2 dx
    # (the finest level skipped)
    assert len(rows) == 2 * (4 * 3 * 3 + 3 + 2 * 2)
    orders = pd.read_csv(out / "orders.csv")
    scheme = by_scheme(rows).method  # cspm, fdtd4, fdtd4-dablain: forms of csph and fdtd
    for o in orders.itertuples():  # the fit, recomputed from the tidy rows
        g = rows[(scheme == o.method) & (rows.delta == o.delta) & (rows.t == o.t)]
        slope = np.polyfit(np.log(g.dx), np.log(g.eps_pre), 1)[0]
        assert o.order == pytest.approx(slope, rel=1e-8)
    # Yee is second order; these coarse levels (2-8 points per pulse half-width) are not yet
    # asymptotic, so only a clearly super-linear rate is asserted here
    fd = orders[(orders.method == "fdtd") & (orders.t == 0.02)].order.iloc[0]
    assert 1.5 < fd < 2.3
    for f in ("orders.md", "convergence.png", "convergence.svg"):
        assert (out / f).exists()


def test_resume_after_sigkill(tmp_path):
    """SIGKILL part-way, truncate one finished record, --resume: the finished cases are not
    recomputed, the truncated one is, and the result equals an uninterrupted run's."""
    ref = tmp_path / "ref"
    assert main(["study", "sweep-dx", "--quick", "--out", str(ref)]) == 0
    out, hold = tmp_path / "killed", tmp_path / "hold"
    proc = held.spawn(["study", "sweep-dx", "--quick", "--out", str(out)], tmp_path / "log",
                      HOLD=str(hold), HOLD_AFTER="2")
    held.wait_for(lambda: held.reached(hold), "two cases stored", [proc])
    os.killpg(proc.pid, signal.SIGKILL)  # held at the start of its third case
    proc.wait()
    cases = out / "cases"
    done = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in cases.glob("*.json")}
    assert len(done) == 2 < len(STUDIES["sweep-dx"].cases(True))
    assert not (out / "runs.csv").exists()
    # a truncated record is detected and recomputed, never read as data
    victim = sorted(done)[0]
    (cases / victim).write_bytes(done[victim][0][:50])
    res = subprocess.run(harness_cmd("study", "sweep-dx", "--quick", "--out", str(out), "--resume"),
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert f"{len(done) - 1} already stored" in res.stderr
    assert "unreadable" in res.stderr or "corrupt" in res.stderr
    for name, (data, mtime) in done.items():
        if name != victim:  # finished cases were not recomputed
            assert (cases / name).read_bytes() == data
            assert (cases / name).stat().st_mtime_ns == mtime
    assert json.loads((cases / victim).read_text())["status"] == "done"
    pd.testing.assert_frame_equal(numbers(out / "runs.csv"), numbers(ref / "runs.csv"))
    for f in ("sweep_dx.csv", "sweep_dx.md"):
        assert (out / f).read_bytes() == (ref / f).read_bytes()


def test_dask_local_cluster_gives_the_same_values(table9_ref, tmp_path):
    """The fdtd cases of table9 --quick (each form, both levels) on a Dask LocalCluster: the
    numbers of the local pool's run, and its table's rows."""
    out = tmp_path / "table9"
    assert main(["study", "table9", "--quick", "--out", str(out), "--executor", "dask",
                 "--jobs", "2", "--methods", "fdtd"]) == 0
    ref = numbers(table9_ref / "runs.csv")
    ref = ref[ref.method == "fdtd"].reset_index(drop=True)
    got = numbers(out / "runs.csv")
    assert len(got) == len(ref) == 2 * 2 * 3  # 2 levels x 2 times x 3 forms
    others = sorted(set(ref.columns) - set(got.columns))  # the particle methods' columns
    assert ref[others].isna().all().all()
    pd.testing.assert_frame_equal(got, ref[got.columns], check_dtype=False)
    tab, ref_tab = pd.read_csv(out / "table9.csv"), pd.read_csv(table9_ref / "table9.csv")
    pd.testing.assert_frame_equal(
        tab, ref_tab[ref_tab.method.str.startswith("fdtd")].reset_index(drop=True),
        check_dtype=False)
    recs = [json.loads(p.read_text()) for p in (out / "cases").glob("*.json")]
    assert {r["worker"]["executor"] for r in recs} == {"dask"}


def _toy_cases(quick: bool) -> list[CaseSpec]:
    return [CaseSpec("gaussian", "sph", {"dx": 0.4}, (0.004,)),
            CaseSpec("gaussian", "sph", {"dx": 0.4, "cfl": 6.0}, (0.04,)),      # blows up
            CaseSpec("gaussian", "fdtd", {"dx": 0.4}, (0.004,), {"A": "one"})]  # raises in set-up


def test_failures_are_stored_and_the_study_carries_on(tmp_path, monkeypatch):
    toy = Study("toy", "a case that works, one that diverges, one that raises", _toy_cases,
                lambda data: [])
    monkeypatch.setitem(STUDIES, "toy", toy)
    run_study(toy, tmp_path)
    rows = pd.read_csv(tmp_path / "runs.csv")
    assert list(rows.status) == ["done", "diverged", "failed"]
    assert rows.error.iloc[1].startswith("diverged at step")
    assert isinstance(rows.error.iloc[2], str) and rows.error.iloc[2]
    assert np.isfinite(rows.eps_pre.iloc[0]) and rows.eps_pre.iloc[1:].isna().all()


def test_bad_study_arguments_are_refused(tmp_path, capsys):
    assert main(["study", "nope", "--out", str(tmp_path)]) == 2
    assert "valid choices: table9" in capsys.readouterr().err
    assert main(["study", "cputime", "--quick", "--jobs", "2", "--out", str(tmp_path)]) == 2
    assert "serially" in capsys.readouterr().err
    assert main(["study", "table9", "--executor", "mpi", "--out", str(tmp_path)]) == 2
    assert "valid choices: local, dask" in capsys.readouterr().err
    assert main(["report", str(tmp_path / "missing")]) == 2
    assert not list(tmp_path.iterdir())


def test_store_rejects_records_that_are_not_its_own(tmp_path):
    store = CaseStore(tmp_path)
    rec = {"format": 1, "key": "abc", "spec": {}, "status": "done", "rows": [],
           "provenance": {}, "worker": {}}
    store.save(rec)
    assert store.load("abc") == rec
    (tmp_path / "abd.json").write_text((tmp_path / "abc.json").read_text())  # wrong key inside
    assert store.load("abd") is None
    (tmp_path / "abc.json").write_text("{\"format\": 1, \"key\": \"abc\"")  # truncated
    assert store.load("abc") is None


COMMITTED = sorted(p.parent.name for p in (ROOT / "results").glob("*/meta.json")
                   if "study" in json.loads(p.read_text()))


FULL_SIZE = ("table9", "convergence", "snapshots", "cputime", "taguchi", "sweep-cfl",
             "sweep-ratio", "sweep-dx", "published", "wall", "courant")


@pytest.mark.parametrize("name", FULL_SIZE)
def test_full_size_results_are_committed(name):
    """Each study's committed results are its full-size (not --quick) run, finished, with a
    stored record for every case of the full-size case list, computed for that very case (its
    stored spec is the case's canonical spec: same problem, method, dx, h, dt, layout, seed,
    options and output times), and one tidy row per case and output time."""
    assert name in COMMITTED
    src = ROOT / "results" / name
    meta = json.loads((src / "meta.json").read_text())
    assert meta["study"] == name and meta["quick"] is False and meta["status"] == "finished"
    store = CaseStore((src / meta["store"]).resolve())
    recs = [store.load(c["key"]) for c in meta["cases"]]
    assert all(r is not None for r in recs), "a listed case has no readable record"
    specs = STUDIES[name].cases(False)
    canon = lambda d: json.dumps(d, sort_keys=True)  # noqa: E731
    assert sorted(canon(r["spec"]) for r in recs) == sorted(canon(c.canonical()) for c in specs)
    assert {r["status"] for r in recs} <= {"done", "diverged"}
    rows = pd.read_csv(src / "runs.csv")
    assert len(rows) == sum(len(r["spec"]["times"]) for r in recs)


@pytest.mark.parametrize("name", COMMITTED)
def test_report_reproduces_committed_tables(name, tmp_path):
    src = ROOT / "results"
    meta = json.loads((src / name / "meta.json").read_text())
    assert meta["quick"] is False and meta["status"] == "finished"
    work = tmp_path / "results"
    for study in (name, *STUDIES[name].reads):  # and the studies its report reads
        shutil.copytree(src / study, work / study)
        m = json.loads((src / study / "meta.json").read_text())
        store = (src / study / m["store"]).resolve()
        shutil.copytree(store, (work / study / m["store"]).resolve(), dirs_exist_ok=True)
    report_study(work / name, STUDIES)
    tables = [p for p in (src / name).iterdir() if p.suffix in (".csv", ".md")]
    assert len(tables) >= 2
    for p in tables:
        assert (work / name / p.name).read_bytes() == p.read_bytes(), p.name


def test_refresh_only_one_method_keeps_the_others_records(tmp_path, monkeypatch):
    """``--only csph`` after a code change: csph cases are recomputed under the new code
    version, the sph case keeps its earlier record (same key, same numbers), and runs.csv says
    which code computed each row. Bad requests are refused before any work."""
    import harness.study.runner as hs

    cases = lambda quick: [CaseSpec("gaussian", "sph", {"dx": 0.4}, (0.004,)),  # noqa: E731
                           CaseSpec("gaussian", "csph", {"dx": 0.4}, (0.004,))]
    toy = Study("toy2", "one sph and one csph case", cases, lambda data: [])
    monkeypatch.setitem(STUDIES, "toy2", toy)
    with pytest.raises(ValueError, match="needs the study's earlier run"):
        run_study(toy, tmp_path, resume=True, only=("csph",))
    run_study(toy, tmp_path)
    first = json.loads((tmp_path / "meta.json").read_text())["cases"]
    with pytest.raises(ValueError, match="has no fdtd cases; its methods: csph, sph"):
        run_study(toy, tmp_path, resume=True, only=("fdtd",))
    old_sph = hs.spec_code_version(toy.cases(False)[0].canonical())
    old = hs.spec_code_version(toy.cases(False)[1].canonical())
    monkeypatch.setattr(hs, "spec_code_version", lambda canon: old + "-changed")
    run_study(toy, tmp_path, resume=True, only=("csph",))
    second = json.loads((tmp_path / "meta.json").read_text())
    assert second["cases"][0]["key"] == first[0]["key"]  # sph kept
    assert second["cases"][1]["key"] != first[1]["key"]  # csph recomputed
    assert second["refreshed_methods"] == ["csph"]
    rows = pd.read_csv(tmp_path / "runs.csv")
    assert list(rows.code_version) == [old_sph, old + "-changed"]
    assert rows.correction.isna().iloc[0] and rows.correction.iloc[1] == "consistent"
    # a full run under the changed code recomputes the sph case as well
    run_study(toy, tmp_path, resume=True)
    assert set(pd.read_csv(tmp_path / "runs.csv").code_version) == {old + "-changed"}

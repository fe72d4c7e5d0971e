"""Reliability (issue 7): hostile input, memory refusal, interruption, warnings."""
from __future__ import annotations

import json
import signal
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from harness.cli import EXIT_USAGE, main
from harness.studies import STUDIES

from . import held, spec_anova

ROOT = Path(__file__).resolve().parents[2]
#: the published tables, inside the repository (tests/fixtures/README.md: what, from where)

hostile_number = st.one_of(
    st.sampled_from(["0", "-1", "nan", "inf", "-inf", "1e308", "1e-308", "abc", "", "0x10",
                     "1,2", "--", "1e400"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
#: values small enough that an accepted run finishes in well under a second
tiny_ok = {"--dx": st.sampled_from(["0.5", "0.8", "1.0"]),
           "--t-end": st.sampled_from(["0.002", "0.004"]),
           "--h-ratio": st.sampled_from(["1.2", "1.44", "2"]),
           "--cfl": st.sampled_from(["0.1", "0.3", "0.7"])}
options = ["--problem", "--methods", "--dx", "--h", "--h-ratio", "--dt", "--cfl", "--t-end",
           "--times", "--layout", "--delta", "--seed", "--kernel", "--continuity", "--correction"]
choice_values = {"--problem": ["gaussian", "plane-wave", "nope", ""],
                 "--methods": ["sph", "fdtd", "csph", "sph,fdtd", "sph,,", "x", ","],
                 "--layout": ["regular", "perturbed", "hex"],
                 "--kernel": ["cubic", "wendland", "gauss"],
                 "--continuity": ["rho", "rho0", "mass"],
                 "--correction": ["gradient", "divergence", "none"],
                 "--seed": ["0", "7", "-3", "1.5", "x"],
                 "--delta": ["0", "0.05", "0.49", "0.5", "-0.1", "nan"],
                 "--times": ["0.001", "0.002,0.004", "-1", "0,0.001", "nan", "a,b"]}


@st.composite
def run_argv(draw) -> list[str]:
    argv = ["run", "--problem", "gaussian", "--dx", "0.8", "--t-end", "0.002"]
    for opt in draw(st.lists(st.sampled_from(options), max_size=5, unique=True)):
        if opt in choice_values:
            val = draw(st.sampled_from(choice_values[opt]))
        elif opt in tiny_ok:
            val = draw(st.one_of(tiny_ok[opt], hostile_number))
        else:
            val = draw(hostile_number)
        argv += [opt, val]
    return argv


def _check_outcome(code: int, out_dir: Path, err: str) -> None:
    assert "Traceback" not in err
    if code == 0 or code == 3:
        df = pd.read_csv(out_dir / "runs.csv")  # complete outputs, never partial
        assert len(df) >= 1 and (out_dir / "meta.json").exists()
    else:
        assert code in (EXIT_USAGE,) and err.strip(), err
        assert not out_dir.exists() or not any(out_dir.iterdir())


@settings(derandomize=True, max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(argv=run_argv())
def test_run_never_tracebacks(argv, tmp_path_factory, capsys):
    out = tmp_path_factory.mktemp("fuzz") / "out"
    try:
        code = main(argv + ["--out", str(out)])
    except SystemExit as exc:  # argparse's own refusals (bad type, missing value)
        code = exc.code
    err = capsys.readouterr().err
    _check_outcome(code, out, err)


@settings(derandomize=True, max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rows=st.integers(0, 40), column=st.sampled_from(["eps_pre", "y", ""]),
       junk=st.sampled_from(["", "nan", "x", "1e400", "-1"]), scale=st.sampled_from(["1", "0", "-2", "nan", "1e-3"]))
def test_anova_never_tracebacks(rows, column, junk, scale, tmp_path_factory, capsys):
    d = tmp_path_factory.mktemp("anova")
    lines = ["run,eps_pre"] + [f"{i + 1},{0.1 + 0.01 * i}" for i in range(rows)]
    if junk and rows:
        lines[1] = f"1,{junk}"
    (d / "in.csv").write_text("\n".join(lines) + "\n")
    out = d / "out"
    try:
        code = main(["anova", str(d / "in.csv"), "--response", column, "--scale", scale,
                     "--out", str(out)])
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if code == 0:
        assert (out / "anova.csv").exists() and (out / "anova.md").exists()
    else:
        assert code == EXIT_USAGE and err.strip()
        assert not (out / "anova.csv").exists()


def test_anova_on_the_fixture_and_on_bad_files(tmp_path, capsys):
    """`harness anova` on the published eps_pre values (no --scale): every number of the
    written anova.csv equals the ANOVA of [E27] done by hand in exact arithmetic
    (:mod:`.spec_anova`), to the 10 digits it is written with, so a 1 % error in any sum of
    squares, dof, F, p or percentage fails; the printed table names each source and the
    significant ones. A missing column is refused, naming the columns, and writes nothing."""
    fx = ROOT / "harness" / "published" / "taguchi_table4_pre.csv"
    assert fx.is_file(), f"fixture missing: {fx}"
    out = tmp_path / "ok"
    assert main(["anova", str(fx), "--response", "eps_pre_e3", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    data = pd.read_csv(fx, comment="#", dtype={"eps_pre_e3": str})
    assert data["run"].tolist() == list(range(1, 28))
    want = spec_anova.anova(data["eps_pre_e3"])
    got = pd.read_csv(out / "anova.csv").set_index("source")
    assert list(got.index) == ["A", "B", "C", "AB", "AC", "BC", "Error", "Total"]
    for src, row in want.items():
        for col, v in row.items():
            if v is None:
                assert pd.isna(got.at[src, col]), (src, col)
            else:
                assert got.at[src, col] == pytest.approx(v, rel=1e-8, abs=1e-300), (src, col)
    starts = {line.split()[0] for line in printed.splitlines() if line.split()}
    assert set(want) <= starts  # one printed row per source
    sig = [s for s, r in want.items() if r["p_value"] is not None and r["p_value"] < 0.05]
    assert sig == ["A", "B", "AB"]
    assert f"significant at the 5 % level: {', '.join(sig)}" in printed
    bad = tmp_path / "bad"
    assert main(["anova", str(fx), "--response", "nope", "--out", str(bad)]) == EXIT_USAGE
    assert "available columns: run, eps_pre_e3" in capsys.readouterr().err
    assert not bad.exists()


def test_memory_estimate_refuses_a_run_that_cannot_fit(tmp_path, capsys):
    assert main(["run", "--problem", "gaussian", "--methods", "sph", "--dx", "1e-4",
                 "--out", str(tmp_path / "o")]) == EXIT_USAGE
    err = capsys.readouterr().err
    assert "memory" in err and "GiB" in err
    assert not (tmp_path / "o").exists()


def test_courant_warning_needs_force(tmp_path, capsys):
    argv = ["run", "--problem", "gaussian", "--methods", "sph", "--dx", "0.8", "--cfl", "1.5",
            "--t-end", "0.004", "--out", str(tmp_path / "o")]
    assert main(argv) == EXIT_USAGE
    assert "--force" in capsys.readouterr().err
    code = main(argv + ["--force"])
    assert code in (0, 3)
    df = pd.read_csv(tmp_path / "o" / "runs.csv")
    assert "Courant" in df["warning"].iloc[0]


def test_declared_best_practice_runs_without_force(tmp_path, capsys):
    """sph's best practice on the Gaussian (C 1.0, courant study) is above the sweep-cfl range:
    the courant study vouches for it, so it runs without --force; just above it still refuses."""
    from methods import get_method, resolve_discretisation
    from problems import get_problem
    pb = get_problem("gaussian")
    sph = get_method("sph")
    best = sph.best_cfl(pb, resolve_discretisation(pb, method=sph, dx=0.8))
    assert best is not None and best > 0.925
    argv = ["run", "--problem", "gaussian", "--methods", "sph", "--dx", "0.8", "--t-end", "0.004"]
    assert main(argv + ["--cfl", f"{best:g}", "--out", str(tmp_path / "a")]) in (0, 3)
    df = pd.read_csv(tmp_path / "a" / "runs.csv")
    assert "warning" not in df or df["warning"].isna().all()
    assert main(argv + ["--cfl", f"{best * 1.01:g}", "--out", str(tmp_path / "b")]) == EXIT_USAGE
    assert f"above {best:g}" in capsys.readouterr().err


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_study_keeps_finished_cases_and_resumes(sig, tmp_path):
    out, hold = tmp_path / "st", tmp_path / "hold"
    # a shell starts background jobs with SIGINT ignored; give the study the terminal's default
    proc = held.spawn(["study", "sweep-dx", "--quick", "--out", str(out)], tmp_path / "log",
                      HOLD=str(hold), HOLD_AFTER="2",
                      preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    held.wait_for(lambda: held.reached(hold), "two cases stored", [proc])
    proc.send_signal(sig)  # held at the start of its third case
    proc.wait(timeout=held.HANG)
    err = (tmp_path / "log").read_text()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "--resume" in err
    kept = {p.name: p.read_bytes() for p in (out / "cases").glob("*.json")}
    assert kept and all(json.loads(v)["status"] == "done" for v in kept.values())
    assert not list((out / "cases").glob(".*.tmp"))  # no half-written record left behind
    assert main(["study", "sweep-dx", "--quick", "--out", str(out), "--resume"]) == 0
    for name, data in kept.items():
        assert (out / "cases" / name).read_bytes() == data
    rows = pd.read_csv(out / "runs.csv")
    assert len(rows) == len(STUDIES["sweep-dx"].cases(True)) and (rows.status == "done").all()

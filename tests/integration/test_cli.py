"""`harness run` / `harness list` end to end."""
import json
import subprocess
import sys

import pandas as pd
import pytest

from harness.cli import main

REQUIRED = ["problem", "method", "layout", "delta", "seed", "dx", "h", "dt", "cfl", "t",
            "n_points", "steps", "eps_pre", "eps_vel", "eps_rho", "eps_pre_max", "wall_s",
            "cpu_s", "diverged"]


def test_run_gaussian_fdtd_defaults(tmp_path, capsys):
    assert main(["run", "--problem", "gaussian", "--methods", "fdtd", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "eps_pre" in out and "fdtd" in out
    df = pd.read_csv(tmp_path / "runs.csv")
    assert set(REQUIRED) <= set(df.columns)
    assert list(df["t"]) == [0.02, 0.04]
    assert (df["dx"] == 0.12).all() and (abs(df["cfl"] - 0.1) < 1e-12).all()
    assert (abs(df["h"] / df["dx"] - 1.44) < 1e-12).all()
    assert (df["eps_pre"] < 0.01).all() and not df["diverged"].any()
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert {"versions", "git_commit", "machine", "discretisation", "problem"} <= set(meta)
    for fig in ("profile_y0.png", "pressure_map.png"):
        assert (tmp_path / fig).stat().st_size > 10_000


def test_run_sph_and_fdtd_side_by_side(tmp_path):
    argv = ["run", "--problem", "gaussian", "--methods", "sph,fdtd", "--dx", "0.24", "--t-end",
            "0.02", "--layout", "perturbed", "--delta", "0.05", "--seed", "2", "--out", str(tmp_path)]
    # fdtd has no perturbed layouts: refused before any work, naming what it supports
    assert main(argv) == 2
    argv[argv.index("--layout"):argv.index("--out")] = []
    assert main(argv + ["--kernel", "wendland"]) == 0
    df = pd.read_csv(tmp_path / "runs.csv")
    assert list(df["method"]) == ["sph", "fdtd"] and (df["t"] == 0.02).all()
    assert df.loc[0, "kernel"] == "wendland" and df.loc[0, "mean_neighbours"] > 20


@pytest.mark.parametrize("argv, text", [
    (["run", "--problem", "nope"], "valid choices: plane-wave, gaussian"),
    (["run", "--methods", "nope"], "valid choices: sph, csph, fdtd"),
    (["run", "--cfl", "0.9"], "C <= 0.707107"),
    (["run", "--dx", "-1"], "--dx must be a positive"),
    (["run", "--t-end", "7.2e216"], "time steps; at most 1e+08"),  # found by the fuzz test
])
def test_bad_input_is_refused(argv, text, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "o")]) == 2
    assert text in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_console_script_lists():
    out = subprocess.run([sys.executable, "-m", "harness.cli", "list"], capture_output=True,
                         text=True, check=True).stdout
    assert "gaussian" in out and "plane-wave" in out and "fdtd" in out

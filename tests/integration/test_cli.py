"""`harness run` / `harness list` end to end."""
import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from methods import METHODS
from problems import PROBLEMS, GaussianPulse

from ..perf.reference import yee_step

REQUIRED = ["problem", "method", "layout", "delta", "seed", "dx", "h", "dt", "cfl", "t",
            "n_points", "steps", "eps_pre", "eps_vel", "eps_rho", "eps_pre_max", "wall_s",
            "cpu_s", "diverged"]


def _yee_reference(times):
    """The default Gaussian fdtd run (dx 0.12, C 0.1) done in numpy [E17]-[E19]: cell centres
    on the lattice i*dx of [-16, 16]^2, u, v on faces from the exact solution at -dt/2, rigid
    outer faces; eps_pre and eps_vel [E24] at the step nearest each time."""
    g = GaussianPulse()
    dx = 0.12
    dt = 0.1 * dx / g.c0
    xc = np.arange(-round(16 / dx), round(16 / dx) + 1) * dx
    xf = np.r_[xc - 0.5 * dx, xc[-1] + 0.5 * dx]
    P = np.meshgrid(xc, xc, indexing="ij")
    U = np.meshgrid(xf, xc, indexing="ij")
    V = np.meshgrid(xc, xf, indexing="ij")
    p = g.exact(*P, 0.0).p
    u, v = g.exact(*U, -0.5 * dt).u, g.exact(*V, -0.5 * dt).v
    u[[0, -1], :] = 0.0
    v[:, [0, -1]] = 0.0
    cu, cp = dt / (g.rho0 * dx), g.rho0 * g.c0**2 * dt / dx
    out, step = [], 0
    for t in times:
        while step < round(t / dt):
            yee_step(p, u, v, cu, cp)
            step += 1
        tn = step * dt
        dp = p - g.exact(*P, tn).p
        du, dv = u - g.exact(*U, tn - 0.5 * dt).u, v - g.exact(*V, tn - 0.5 * dt).v
        out.append({"steps": step, "n_points": p.size,
                    "eps_pre": np.sqrt(np.mean(dp**2)) / g.A,
                    "eps_vel": np.sqrt(np.mean(du**2) + np.mean(dv**2)) / g.c0,
                    "eps_pre_max": np.max(np.abs(dp)) / g.A})
    return out


def test_run_gaussian_fdtd_defaults(tmp_path, capsys):
    """`harness run` with the defaults: the records carry the default discretisation, and the
    errors are those of the same Yee run done in numpy (rel 1e-9: the same operations; a 1 %
    error in a Yee coefficient, the start time of u or the error norm moves eps_pre by far
    more), printed in the summary."""
    assert main(["run", "--problem", "gaussian", "--methods", "fdtd", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "eps_pre" in out and "fdtd" in out
    df = pd.read_csv(tmp_path / "runs.csv")
    assert set(REQUIRED) <= set(df.columns)
    assert list(df["t"]) == [0.02, 0.04]
    assert (df["dx"] == 0.12).all() and (abs(df["cfl"] - 0.1) < 1e-12).all()
    assert (abs(df["h"] / df["dx"] - 1.44) < 1e-12).all()
    assert not df["diverged"].any()
    for row, want in zip(df.itertuples(), _yee_reference([0.02, 0.04])):
        assert (row.steps, row.n_points) == (want["steps"], want["n_points"])
        for k in ("eps_pre", "eps_vel", "eps_pre_max"):
            assert getattr(row, k) == pytest.approx(want[k], rel=1e-9), (row.t, k)
        assert row.eps_rho == pytest.approx(row.eps_pre * 1.0 / 340.0**2, rel=1e-9)  # A/(rho0 c0^2)
        assert f"{row.eps_pre:.4e}" in out  # the summary table shows the same numbers
    assert list(df["steps"]) == [567, 1133] and (df["n_points"] == 267**2).all()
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
    """The installed console script ``harness`` is ``harness.cli:main``, and its ``list`` names
    every registered problem and every registered method with its layouts, in two sections."""
    from importlib.metadata import entry_points
    (ep,) = entry_points(group="console_scripts", name="harness")
    assert ep.value == "harness.cli:main" and ep.load() is main
    out = subprocess.run([sys.executable, "-m", "harness.cli", "list"], capture_output=True,
                         text=True, check=True).stdout
    lines = out.splitlines()
    assert lines[0] == "problems:" and "methods:" in lines
    cut = lines.index("methods:")
    problems = [ln.split()[0] for ln in lines[1:cut]]
    methods = {ln.split()[0]: ln for ln in lines[cut + 1:] if ln.startswith("  ")}
    assert problems == list(PROBLEMS) and {"gaussian", "plane-wave"} <= set(problems)
    assert list(methods) == list(METHODS) and {"sph", "csph", "fdtd"} <= set(methods)
    for name, cls in METHODS.items():
        assert f"layouts: {', '.join(cls.layouts)};" in methods[name]

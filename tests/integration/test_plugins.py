"""A method from outside the suite works like a built-in one: registered in-process, or shipped
by another installed distribution through the ``sph_acoustics_bench.methods`` entry point."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd

from harness.cli import main
from methods import METHODS

from ..exact_method import ExactMethod

ROOT = Path(__file__).resolve().parents[2]


def test_a_method_defined_in_the_tests_runs_harness_run_and_a_study(tmp_path, capsys):
    with METHODS.registered(ExactMethod):
        assert main(["list"]) == 0
        assert "exact" in capsys.readouterr().out
        out = tmp_path / "run"
        assert main(["run", "--problem", "gaussian", "--methods", "exact,fdtd", "--dx", "0.4",
                     "--times", "0.004", "--gain", "1.0", "--out", str(out)]) == 0
        rows = pd.read_csv(out / "runs.csv")
        assert list(rows.method) == ["exact", "fdtd"]
        assert rows.eps_pre.iloc[0] == 0.0 and rows.eps_pre.iloc[1] > 0
        assert main(["run", "--methods", "exact", "--dx", "0.4", "--times", "0.004", "--gain",
                     "-1", "--out", str(tmp_path / "bad")]) == 2
        assert "--gain must be positive" in capsys.readouterr().err
        study = tmp_path / "t9"
        assert main(["study", "table9", "--quick", "--methods", "exact", "--out", str(study)]) == 0
        t9 = pd.read_csv(study / "table9.csv")
        assert set(t9.method) == {"exact"} and (t9.eps_pre_mean == 0).all()
        assert set(t9.delta) == {0.0, 0.05, 0.1}  # it accepts perturbed layouts
    assert "exact" not in METHODS


PLUGIN = '''
from tests.exact_method import ExactMethod


class PluginExact(ExactMethod):
    """The exact solution, from an installed plugin."""

    name = "plugin-exact"
'''


def _plugin_dist(where: Path) -> Path:
    """A minimal installed distribution on a path: a package and its dist-info with two entry
    points, one good and one broken."""
    pkg = where / "sab_demo_plugin"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text(PLUGIN)
    info = where / "sab_demo_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: sab-demo-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[sph_acoustics_bench.methods]\n"
        "plugin-exact = sab_demo_plugin:PluginExact\n"
        "broken = sab_demo_plugin_missing:Nothing\n")
    return where


def test_an_entry_point_plugin_runs_in_harness_run(tmp_path):
    site = _plugin_dist(tmp_path / "site")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    exe = shutil.which("harness") or sys.executable
    cmd = [exe] if exe.endswith("harness") else [exe, "-m", "harness.cli"]
    ls = subprocess.run(cmd + ["list"], env=env, capture_output=True, text=True, timeout=300)
    assert ls.returncode == 0, ls.stderr
    assert "plugin-exact" in ls.stdout
    # the broken plugin is named, and does not stop the others
    assert "method plugin 'broken'" in ls.stderr and "ModuleNotFoundError" in ls.stderr
    out = tmp_path / "run"
    r = subprocess.run(cmd + ["run", "--methods", "plugin-exact", "--dx", "0.4", "--times",
                              "0.004", "--out", str(out)], env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    rows = pd.read_csv(out / "runs.csv")
    assert list(rows.method) == ["plugin-exact"] and rows.eps_pre.iloc[0] == 0.0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["methods"] == ["plugin-exact"]

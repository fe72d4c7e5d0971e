"""Run a case from Python: a problem and two methods from the registries, their errors against
the exact solution in ``runs.csv``, read back with pandas.

    python examples/run_gaussian.py [--quick]

The same steps as ``harness run --problem gaussian --methods sph,fdtd`` (see docs/python-api.md).
"""
import sys
from pathlib import Path

import pandas as pd

from harness.study.single import execute
from methods import METHODS, resolve_discretisation
from problems import PROBLEMS

quick = "--quick" in sys.argv
problem = PROBLEMS["gaussian"]()                   # the problem with its defaults
dx = 0.4 if quick else problem.defaults.dx         # particle / cell spacing (m)
disc = resolve_discretisation(problem, dx=dx)      # h and dt from the problem's defaults
methods = [m for m in ("sph", "fdtd") if m in METHODS]
times = [0.01, 0.02] if quick else [0.02, 0.04]    # output times (s)

out = Path("example-run")
execute(problem, methods, disc, times, out)        # runs.csv, meta.json and figures in out/

runs = pd.read_csv(out / "runs.csv")
print(runs[["method", "t", "n_points", "eps_pre", "wall_s"]].to_string(index=False))
best = runs[runs.t == max(times)].sort_values("eps_pre").iloc[0]
print(f"smallest eps_pre at t = {max(times)} s: {best.method} ({best.eps_pre:.3e})")

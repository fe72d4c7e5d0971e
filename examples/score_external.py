"""Score a solver that is not a suite method beside the suite's own: a numpy Yee scheme written
here (not `methods/fdtd`) runs the Gaussian pulse and writes its fields as CSV; `harness score`
scores them with the suite's norms [E24] against the exact solution and draws them on the
cputime study's accuracy-cost plane and eps_pre-against-dx figure (results/cputime: every
method timed alone on one machine; your seconds are your machine's).

    python examples/score_external.py [--quick] [--out DIR]

writes DIR/yee_dx<dx>.csv (default DIR: example-score), DIR/scores.csv (one row per level)
and DIR/accuracy_cost.png/.svg, DIR/error_dx.png/.svg. Each level is scored as on the command
line (docs/usage.md, `harness score`):

    harness score --problem gaussian --fields DIR/yee_dx0.2.csv --label "numpy yee" --dx 0.2 \\
        --seconds S --out-csv DIR/scores.csv --study results/cputime --out DIR
"""
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from harness.cli import main

ROOT = Path(__file__).resolve().parents[1]
quick = "--quick" in sys.argv
out = Path(sys.argv[sys.argv.index("--out") + 1]) if "--out" in sys.argv else Path("example-score")
levels = (0.4, 0.2) if quick else (0.4, 0.2, 0.1, 0.05)   # cell size (m)
T = 0.02                   # the Gaussian's first output time, where the cputime study scores
C0, RHO0, B, W = 340.0, 1.0, 0.5, 16.0   # the pulse's defaults: c0, rho0, half-width b, domain


def yee(dx: float, t_end: float, cfl: float = 0.5):
    """The pulse p' = exp(-ln2 r^2/b^2) from rest on [-W, W]^2: p' at the cell centres i*dx,
    u and v on the faces, the outer faces rigid. Returns the centres, p' and the velocity there
    at t_end (the faces' average, synchronised from t_end - dt/2 by half a step)."""
    xc = np.arange(-round(W / dx), round(W / dx) + 1) * dx
    x, y = np.meshgrid(xc, xc, indexing="ij")
    p = np.exp(-np.log(2) / B**2 * (x**2 + y**2))
    u, v = np.zeros((xc.size + 1, xc.size)), np.zeros((xc.size, xc.size + 1))
    steps = int(np.ceil(t_end / (cfl * dx / C0)))
    dt = t_end / steps             # the last step lands on t_end

    def push(h):                   # u += -h/rho0 grad p' on the inner faces
        u[1:-1] -= h / (RHO0 * dx) * (p[1:] - p[:-1])
        v[:, 1:-1] -= h / (RHO0 * dx) * (p[:, 1:] - p[:, :-1])

    push(dt / 2)                   # u at +dt/2: the leapfrog's start from rest
    for n in range(steps):
        p -= RHO0 * C0**2 * dt / dx * (u[1:] - u[:-1] + v[:, 1:] - v[:, :-1])
        push(dt if n < steps - 1 else dt / 2)
    return x, y, p, 0.5 * (u[1:] + u[:-1]), 0.5 * (v[:, 1:] + v[:, :-1])


out.mkdir(parents=True, exist_ok=True)
for k, dx in enumerate(levels):
    start = time.perf_counter()
    x, y, p, u, v = yee(dx, T)
    seconds = time.perf_counter() - start   # the solver's seconds, not writing or scoring
    csv = out / f"yee_dx{dx:g}.csv"
    pd.DataFrame({"x": x.ravel(), "y": y.ravel(), "t": T, "p": p.ravel(), "u": u.ravel(),
                  "v": v.ravel(), "rho": p.ravel() / C0**2}).to_csv(csv, index=False)
    argv = ["score", "--problem", "gaussian", "--fields", str(csv), "--label", "numpy yee",
            "--dx", f"{dx:g}", "--seconds", repr(seconds), "--out-csv", str(out / "scores.csv")]
    if k == len(levels) - 1:        # the figures once, with every level's point
        argv += ["--study", str(ROOT / "results" / "cputime"), "--out", str(out)]
    if main(argv) != 0:
        sys.exit(f"harness score refused {csv}")

scores = pd.read_csv(out / "scores.csv")
cols = ["method", "dx", "t", "n_points", "eps_pre", "eps_vel", "wall_s"]
print(scores[cols].to_string(index=False))

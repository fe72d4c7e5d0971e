"""Condition numbers of rbffd's local weight systems [E69], what docs/rbffd.md states.

    python -m harness.dev.rbffd_conditioning --out results/rbffd

In coordinates shifted to the centre and divided by dx, a stencil's saddle-point system
depends on its nodes' geometry only, not on dx, so one patch answers for every level: a
square patch of ``2 * HALF + 1`` nodes a side at ``DX``, regular and perturbed (10 %, 25 %;
seed 0, the layouts' own perturbation), the stencils of the central ``2 * INNER + 1`` square
(far from the patch edge, whose one-sided stencils the method replaces by mirror images).
Writes ``conditioning.csv`` (one row per system and layout), ``conditioning.md`` and
``meta.json``.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from methods.layouts import perturb
from methods.rbffd.solver import DEFAULTS
from methods.rbffd.weights import condition_numbers

DX, HALF, INNER = 0.03, 40, 30
DELTAS = (0.0, 0.1, 0.25)
SEED = 0


def systems() -> list[tuple[str, int, int, int]]:
    """(label, polynomial degree, spline power, stencil size) of each default system: the
    derivatives of each degree and the hyperviscosity of the default degree 4."""
    out = []
    for deg, (n, phs, k, _gamma) in sorted(DEFAULTS.items()):
        out.append((f"d/dx, d/dy of degree {deg}", deg, phs, n))
    n, _, k, _ = DEFAULTS[4]
    out.append((f"Lap^{k} (hyperviscosity of degree 4)", 2 * k, 2 * k + 3, n))
    return out


def measure() -> pd.DataFrame:
    g = np.arange(-HALF, HALF + 1) * DX
    X, Y = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    rows = []
    for delta in DELTAS:
        x, y = perturb(X, Y, np.ones(X.size, bool), delta, DX, SEED)
        c = np.flatnonzero((np.abs(X) <= INNER * DX) & (np.abs(Y) <= INNER * DX))
        tree = cKDTree(np.column_stack([x, y]))
        for label, deg, phs, n in systems():
            _, st = tree.query(np.column_stack([x[c], y[c]]), k=n)
            k = condition_numbers(x, y, st, DX, deg, phs)
            rows.append(dict(system=label, degree=deg, phs=phs, stencil=n, delta=delta,
                             n_stencils=int(c.size), cond_median=float(np.median(k)),
                             cond_max=float(k.max())))
    return pd.DataFrame(rows)


def render(df: pd.DataFrame) -> str:
    head = "| system | spline | stencil | " + " | ".join(
        "regular" if d == 0 else f"{d:.0%} (median / largest)" for d in DELTAS) + " |"
    lines = [head, "| --- | --- | --- |" + " --- |" * len(DELTAS)]
    for label, g in df.groupby("system", sort=False):
        cells = []
        for d in DELTAS:
            r = g[g.delta == d].iloc[0]
            cells.append(f"{r.cond_median:.2e}" if d == 0
                         else f"{r.cond_median:.2e} / {r.cond_max:.2e}")
        r0 = g.iloc[0]
        lines.append(f"| {label} | r^{r0.phs} | {r0.stencil} | " + " | ".join(cells) + " |")
    return ("2-norm condition numbers of rbffd's scaled local systems [E69] "
            f"(`python -m harness.dev.rbffd_conditioning`; {int(df.n_stencils.iloc[0])} "
            f"stencils a layout, seed {SEED}):\n\n" + "\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    df = measure()
    df.to_csv(a.out / "conditioning.csv", index=False)
    (a.out / "conditioning.md").write_text(render(df))
    (a.out / "meta.json").write_text(json.dumps(
        {"script": "harness.dev.rbffd_conditioning", "dx": DX, "half": HALF, "inner": INNER,
         "deltas": list(DELTAS), "seed": SEED, "numpy": np.__version__}, indent=1) + "\n")
    print(render(df))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

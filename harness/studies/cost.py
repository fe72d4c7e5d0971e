"""The accuracy-cost plane: eps_pre [E24] against wall-clock seconds, one curve per method x
layout and one panel per problem, from the ``runs.csv`` of any studies (``harness plot-cost``).

Each case counts once, at its last output time, and costs its solver's wall seconds to it:
set-up (with the exact initial fields), neighbour search and stepping, not the evaluation of
the errors against the exact solution. Perturbed layouts average their seeds at each dx.
Seconds are comparable only between cases timed alone: rows with ``concurrency`` above 1
(other cases running beside them) are reported.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..output import style
from ..output.tables import layout_label
from .common import dash, line_styles, solver_seconds


def load_costs(dirs: list[Path]) -> pd.DataFrame:
    """One row per (problem, method, layout, dx): mean eps_pre and wall seconds over seeds."""
    frames = []
    for d in dirs:
        f = Path(d) / "runs.csv"
        if not f.exists():
            raise FileNotFoundError(f"{d}: no runs.csv (is it a study's output folder?)")
        frames.append(pd.read_csv(f))
    r = pd.concat(frames, ignore_index=True)
    missing = {"case", "status", "concurrency"} - set(r.columns)
    if missing:
        raise FileNotFoundError(f"{', '.join(map(str, dirs))}: runs.csv lacks {sorted(missing)} "
                                "(a study's records have them; harness run's do not)")
    r = r[r["status"] == "done"].drop_duplicates(subset=["case", "t"])
    r = r[r["t"] == r.groupby("case")["t"].transform("max")].copy()
    r["wall_s"] = solver_seconds(r)
    keys = ["problem", "method", "delta", "dx"]
    out = (r.groupby(keys, sort=False)
           .agg(eps_pre=("eps_pre", "mean"), wall_s=("wall_s", "mean"), t=("t", "first"),
                seeds=("seed", "nunique"), concurrency=("concurrency", "max"))
           .reset_index())
    return out


def cost_figure(costs: pd.DataFrame, path: Path) -> list[Path]:
    """eps_pre against wall seconds (log-log), one panel per problem."""
    plt = style.pyplot()
    problems = list(pd.unique(costs["problem"]))
    fig, axes = plt.subplots(1, len(problems), figsize=(6.4 * len(problems), 4.8), squeeze=False)
    for ax, pb in zip(axes[0], problems):
        c = costs[costs["problem"] == pb]
        for (m, d), g in c.groupby(["method", "delta"], sort=False):
            g = g.sort_values("wall_s")
            ax.loglog(g["wall_s"], g["eps_pre"], dash(d), **line_styles(m), ms=5,
                      label=f"{m}, {layout_label(d)}")
            for row in (g.itertuples() if d == 0 else ()):  # dx labels once per method
                ax.annotate(f"{row.dx:g}", (row.wall_s, row.eps_pre), fontsize=6,
                            textcoords="offset points", xytext=(3, 3), color="0.35")
        ax.set_xlabel("wall-clock seconds: set-up + neighbour search + stepping")
        ax.set_ylabel(f"eps_pre at t = {c['t'].max():g} s")
        ax.set_title(f"{pb}: error against cost (point labels: dx in m)")
        ax.legend(fontsize=7)
    return style.save(fig, path, ("png", "svg"))

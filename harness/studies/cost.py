"""The accuracy-cost plane: eps_pre [E24] against wall-clock seconds, one curve per scheme
(each form of a method, e.g. fdtd4) x layout and one panel per problem, from the ``runs.csv``
of any studies (``harness plot-cost``).

Each case counts once, at its last output time, and costs its solver's wall seconds to it:
set-up (with the exact initial fields), neighbour search and stepping, not the evaluation of
the errors against the exact solution. Perturbed layouts average their seeds at each dx.
Seconds are comparable only between cases timed alone: rows with ``concurrency`` above 1
(other cases running beside them) are reported. The same plane, and eps_pre against dx, with an
outside code's points added (``harness score --study``): :func:`scored_figures`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..output import style
from ..output.tables import layout_label
from .common import by_scheme, dash, draw_scored, line_styles, solver_seconds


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
    return costs_of(r)


def costs_of(rows: pd.DataFrame) -> pd.DataFrame:
    """:func:`load_costs` of a study's rows already read."""
    r = rows[rows["status"] == "done"].drop_duplicates(subset=["case", "t"])
    r = by_scheme(r[r["t"] == r.groupby("case")["t"].transform("max")])  # a form, a curve
    r["wall_s"] = solver_seconds(r)
    keys = ["problem", "method", "delta", "dx"]
    out = (r.groupby(keys, sort=False)
           .agg(eps_pre=("eps_pre", "mean"), wall_s=("wall_s", "mean"), t=("t", "first"),
                seeds=("seed", "nunique"), concurrency=("concurrency", "max"))
           .reset_index())
    return out


def cost_figure(costs: pd.DataFrame, path: Path, x: str = "wall_s",
                extra: pd.DataFrame | None = None) -> list[Path]:
    """eps_pre against wall seconds (``x = "wall_s"``) or against dx (``x = "dx"``), log-log,
    one panel per problem; ``extra``: outside points (label, problem, dx, t, wall_s, eps_pre)
    drawn in the scored style in their problem's panel, those at the panel's time."""
    plt = style.pyplot()
    problems = list(pd.unique(costs["problem"]))
    fig, axes = plt.subplots(1, len(problems), figsize=(6.4 * len(problems), 4.8), squeeze=False)
    for ax, pb in zip(axes[0], problems):
        c = costs[costs["problem"] == pb]
        for (m, d), g in c.groupby(["method", "delta"], sort=False):
            g = g.sort_values(x)
            ax.loglog(g[x], g["eps_pre"], dash(d), **line_styles(m), ms=5,
                      label=f"{m}, {layout_label(d)}")
            for row in (g.itertuples() if d == 0 and x == "wall_s" else ()):  # dx once per method
                ax.annotate(f"{row.dx:g}", (row.wall_s, row.eps_pre), fontsize=6,
                            textcoords="offset points", xytext=(3, 3), color="0.35")
        t = c["t"].max()
        if extra is not None:
            at = (extra["problem"] == pb) & np.isclose(extra["t"], t, rtol=1e-9, atol=0)
            draw_scored(ax, extra[at], x, "eps_pre", annotate_dx=x == "wall_s")
        if x == "wall_s":
            ax.set_xlabel("wall-clock seconds: set-up + neighbour search + stepping")
            ax.set_title(f"{pb}: error against cost (point labels: dx in m)")
        else:
            ax.set_xlabel("dx (m)")
            ax.set_title(f"{pb}: error against dx")
        ax.set_ylabel(f"eps_pre at t = {t:g} s")
        ax.legend(fontsize=7)
    return style.save(fig, path, ("png", "svg"))


def scored_figures(rows: pd.DataFrame, extra: pd.DataFrame, out: Path) -> list[Path]:
    """A study's accuracy-cost plane and eps_pre against dx (``accuracy_cost``, ``error_dx``
    in ``out``) from its rows, with the outside points ``extra`` added: the figures of a study
    without its own (:attr:`harness.study.spec.Study.scored_figures`)."""
    costs = costs_of(rows)
    return (cost_figure(costs, Path(out) / "accuracy_cost", "wall_s", extra)
            + cost_figure(costs, Path(out) / "error_dx", "dx", extra))

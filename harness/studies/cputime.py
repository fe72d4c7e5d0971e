"""cputime: wall and CPU seconds by phase (set-up, neighbour search, stepping) against dx and N
for every method x layout, with the fitted exponent p of time ~ N^p (docs/usage.md).

The cases span the convergence study's methods and layouts, sph and csph from 1e4 to 1.6e5
particles (dx 0.32-0.08), fdtd (each of its best forms too) from 1.8e4 to 2.6e6 cells
(dx 0.24-0.02), up to the first output
time t0 = 0.02 s (time per step does not depend on t). They
run serially in one process with the JIT warm, never inside a parallel sweep; a stored record
from a parallel run is not reused for timing.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from problems import get_problem

from ..output import style
from ..study.spec import Study, StudyData
from ..analysis.fits import loglog_slope
from ..output.tables import layout_label, markdown, write_table
from ..study.spec import CaseSpec
from .common import (by_scheme, dash, forms_of, gaussian_case, layouts_for, levels_for,
                     line_styles, practice_cfl)

PHASES = ("setup", "neighbour", "step")
T0 = 0.02
GAUSSIAN = get_problem("gaussian")


def cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    if quick:
        levels = {"particle": (0.4, 0.32, 0.24), "grid": (0.24, 0.12, 0.06)}
    else:
        levels = {"particle": (0.32, 0.24, 0.16, 0.12, 0.08), "grid": (0.24, 0.12, 0.06, 0.03, 0.02)}
    out = []
    for m in methods:
        for opts in forms_of(m, published=False):
            for d in layouts_for(m):
                for dx in levels_for(m, levels):
                    c = gaussian_case(m, dx, d, **opts, **practice_cfl(m, GAUSSIAN, **opts))
                    out.append(CaseSpec(c.problem, c.method, c.disc, (T0,)))
    return out


def timing_table(rows: pd.DataFrame) -> pd.DataFrame:
    """One row per case at its last output time (timings are cumulative)."""
    last = rows.sort_values("t").groupby("case", sort=False).tail(1)
    last = last.set_index("case").loc[rows["case"].unique()].reset_index()
    out = last[["method", "layout", "delta", "dx", "n_points", "steps", "t"]].copy()
    out.insert(2, "layout_label", [layout_label(d) for d in out["delta"]])
    for ph in PHASES:
        for kind in ("wall", "cpu"):
            col = f"{kind}_{ph}_s"
            out[col] = last[col].fillna(0.0).to_numpy() if col in last else 0.0
    out["wall_total_s"] = sum(out[f"wall_{ph}_s"] for ph in PHASES)
    run = out["wall_step_s"] + out["wall_neighbour_s"]
    out["s_per_step"] = run / out["steps"]
    out["point_updates_per_s"] = out["n_points"] * out["steps"] / run
    pairs = last["pairs"].to_numpy() if "pairs" in last else np.full(len(out), np.nan)
    # one visit: neighbour j of i contributes to both the continuity and momentum sums
    out["pair_visits_per_s"] = pairs * out["steps"] / out["wall_step_s"]
    for col in ("numba_threads", "concurrency"):
        out[col] = last[col].to_numpy() if col in last else np.nan
    return out


def exponents(tt: pd.DataFrame) -> pd.DataFrame:
    res = []
    for (m, d), g in tt.groupby(["method", "delta"], sort=False):
        res.append({"method": m, "layout": layout_label(d), "delta": d, "n_cases": len(g),
                    "N_min": int(g.n_points.min()), "N_max": int(g.n_points.max()),
                    "p_total_wall": loglog_slope(g.n_points, g.wall_total_s),
                    "p_per_step": loglog_slope(g.n_points, g.s_per_step),
                    "p_stepping_wall": loglog_slope(g.n_points, g.wall_step_s + g.wall_neighbour_s)})
    return pd.DataFrame(res)


def report(data: StudyData) -> list[str]:
    tt = timing_table(by_scheme(data.rows))
    lines = [[x.method, x.layout_label, f"{x.dx:g}", x.n_points, x.steps, f"{x.wall_setup_s:.3f}",
              f"{x.wall_neighbour_s:.3f}", f"{x.wall_step_s:.3f}", f"{x.s_per_step * 1e3:.3f}",
              f"{x.point_updates_per_s:.3e}"] for x in tt.itertuples()]
    md = markdown(["method", "layout", "dx", "N", "steps", "setup s", "neighbour s", "stepping s",
                   "ms/step", "point-updates/s"], lines)
    md += ("\nWall seconds by exclusive phase; stepping excludes neighbour rebuilds. Serial, one "
           "case at a time, JIT warm. Rows with concurrency > 1 were timed inside a parallel "
           "sweep and are not fit for comparison.\n")
    files = write_table(data.out, "cputime", tt, md, "cputime: seconds by phase")
    ex = exponents(tt)
    lines = [[x.method, x.layout, f"{x.N_min}-{x.N_max}", f"{x.p_total_wall:.3f}",
              f"{x.p_stepping_wall:.3f}", f"{x.p_per_step:.3f}"] for x in ex.itertuples()]
    md = markdown(["method", "layout", "N range", "p (total wall)", "p (stepping wall)",
                   "p (per step)"], lines)
    md += "\nExponents p of time ~ N^p, least squares in log-log.\n"
    files += write_table(data.out, "exponents", ex, md, "cputime: time ~ N^p")
    files += _figure(tt, ex, data.out / "cputime")
    return files


def _figure(tt: pd.DataFrame, ex: pd.DataFrame, path) -> list[str]:
    plt = style.pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.4))
    for (m, d), g in tt.groupby(["method", "delta"], sort=False):
        p = ex[(ex.method == m) & (ex.delta == d)]["p_total_wall"].iloc[0]
        lab = f"{m}, {layout_label(d)}"
        a.loglog(g.n_points, g.wall_total_s, dash(d), **line_styles(m), ms=5,
                 label=f"{lab}: p = {p:.2f}")
        b.loglog(g.dx, g.wall_total_s, dash(d), **line_styles(m), ms=5, label=lab)
    a.set_xlabel("N (particles or cells)")
    b.set_xlabel("dx (m)")
    for ax in (a, b):
        ax.set_ylabel("wall seconds (set-up + neighbours + stepping)")
        ax.legend(fontsize=7)
    a.set_title("time against N")
    b.set_title("time against dx")
    return [p.name for p in style.save(fig, path, ("png", "svg"))]


STUDY = Study("cputime", "seconds by phase against dx and N, every method x layout",
              cases, report, serial=True)

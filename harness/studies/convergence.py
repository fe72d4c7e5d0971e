"""convergence: eps_pre of every method x layout against dx on the Gaussian pulse, with the
observed order from a least-squares fit of log eps_pre against log dx (docs/usage.md)."""
from __future__ import annotations

import pandas as pd

from ..output import style
from ..study.spec import Study, StudyData
from ..analysis.fits import loglog_slope
from ..output.tables import layout_label, markdown, write_table
from .common import by_scheme, convergence_cases, dash, line_styles


def orders(rows: pd.DataFrame) -> pd.DataFrame:
    out = []
    for (m, d, t), g in rows.groupby(["method", "delta", "t"], sort=False):
        g = g.groupby("dx", sort=True)["eps_pre"].mean()
        out.append({"method": m, "layout": layout_label(d), "delta": d, "t": t,
                    "order": loglog_slope(g.index, g.values), "n_levels": int(g.notna().sum()),
                    "dx_min": g.index.min(), "dx_max": g.index.max()})
    return pd.DataFrame(out)


def report(data: StudyData) -> list[str]:
    r = by_scheme(data.rows)
    tidy = r[["method", "layout", "delta", "seed", "dx", "n_points", "t", "eps_pre", "eps_vel",
              "eps_rho", "status"]]
    files = write_table(data.out, "convergence", tidy, "", "")[:1]
    o = orders(r)
    lines = [[x.method, x.layout, f"{x.t:g}", f"{x.order:.3f}", x.n_levels,
              f"{x.dx_min:g}-{x.dx_max:g}"] for x in o.itertuples()]
    md = markdown(["method", "layout", "t (s)", "observed order", "levels", "dx range (m)"], lines)
    files += write_table(data.out, "orders", o, md + "\nOrder: least-squares slope of "
                         "log eps_pre against log dx.\n", "convergence: observed orders")
    files += _figure(r, o, data.out / "convergence")
    return files


def _figure(r: pd.DataFrame, o: pd.DataFrame, path) -> list[str]:
    plt = style.pyplot()
    t1 = r["t"].max()
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    for (m, d), g in r[r.t == t1].groupby(["method", "delta"], sort=False):
        g = g.groupby("dx")["eps_pre"].mean()
        p = o[(o.method == m) & (o.delta == d) & (o.t == t1)]["order"].iloc[0]
        ax.loglog(g.index, g.values, dash(d), **line_styles(m), ms=5,
                  label=f"{m}, {layout_label(d)}: order {p:.2f}")
    xs = r["dx"].unique()
    lo, hi = min(xs), max(xs)
    for q, ls in ((1, (0, (1, 3))), (2, (0, (5, 5)))):
        y0 = r[r.t == t1]["eps_pre"].max()
        ax.loglog([lo, hi], [y0 * (lo / hi) ** q, y0], color="0.5", ls=ls, lw=0.8,
                  label=f"slope {q}")
    ax.set_xlabel("dx (m)")
    ax.set_ylabel(f"eps_pre at t = {t1:g} s")
    ax.set_title("Gaussian pulse: convergence")
    ax.legend(fontsize=7)
    return [p.name for p in style.save(fig, path, ("png", "svg"))]


STUDY = Study("convergence", "eps_pre against dx, every method x layout, Gaussian pulse",
              convergence_cases, report)

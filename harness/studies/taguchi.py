"""taguchi: 27 plane-wave runs of sph on the L27(3^13) design [E27] (A = dx, B = h,
C = dt), the ANOVA of eps_pre, eps_vel and eps_rho, the AxB two-way table of mean eps_pre and
the optimum A-B combination; figures of the main effects and of the AxB interaction."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..analysis import anova_table as anova_cli
from ..output import style
from ..analysis.design import L27Design, anova, optimum, two_way_means
from ..output.records import atomic_write_text, write_csv
from ..study.spec import CaseSpec, Study, StudyData
from ..output.tables import fmt_e, markdown, write_table
from .plane_wave import plane_wave_case

RESPONSES = ("eps_pre", "eps_vel", "eps_rho")
#: quick variant: coarser levels (same design, same code path), shortened problem
QUICK_LEVELS = {"A": (0.14, 0.12, 0.10), "B": (0.12, 0.16, 0.20), "C": (5e-5, 3e-5, 2e-5)}


def design(quick: bool) -> L27Design:
    return L27Design(levels=QUICK_LEVELS) if quick else L27Design()


def cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    runs = design(quick).runs()
    return [plane_wave_case(quick, {"run": int(r.run), "A": int(r.A), "B": int(r.B), "C": int(r.C)},
                            method=m, dx=float(r.dx), h=float(r.h), dt=float(r.dt))
            for m in methods for r in runs.itertuples()]


def report(data: StudyData) -> list[str]:
    des = design(data.quick)
    r = data.rows.sort_values("run", kind="stable").reset_index(drop=True)
    l27 = r[["run", "A", "B", "C", "dx", "h", "dt", "cfl", "h_ratio", *RESPONSES, "status"]]
    lines = [[x.run, x.A + 1, x.B + 1, x.C + 1, f"{x.dx:g}", f"{x.h:g}", f"{x.dt:g}",
              f"{x.cfl:.3f}", *(fmt_e(getattr(x, k)) for k in RESPONSES)] for x in l27.itertuples()]
    md = markdown(["run", "A", "B", "C", "dx (m)", "h (m)", "dt (s)", "C = c0 dt/dx", *RESPONSES],
                  lines)
    files = write_table(data.out, "l27", l27, md, "taguchi: the L27 runs and their errors")
    bad = r.loc[~np.isfinite(r.eps_pre), "run"].tolist()
    if bad:  # an ANOVA needs all 27 responses: say so rather than analyse a partial design
        atomic_write_text(data.out / "anova.md", f"# ANOVA not computed\n\nRuns {bad} diverged "
                          "or failed; the L27 ANOVA needs all 27 responses.\n")
        return files + ["anova.md"]
    for resp in RESPONSES:
        tab = anova(r[resp].to_numpy(), des)
        write_csv(data.out / f"anova_{resp}.csv", tab[anova_cli.COLUMNS])
        atomic_write_text(data.out / f"anova_{resp}.md", anova_cli.markdown(tab, f"{resp} (taguchi)"))
        files += [f"anova_{resp}.csv", f"anova_{resp}.md"]
    y = r["eps_pre"].to_numpy()
    tw = two_way_means(y, des, "A", "B")
    a, b, m = optimum(y, des, "A", "B")
    tidy = tw.stack().rename("eps_pre_mean").reset_index()
    md = markdown(["dx \\ h"] + [f"{v:g}" for v in tw.columns],
                  [[f"{i:g}"] + [fmt_e(v) for v in row] for i, row in zip(tw.index, tw.to_numpy())])
    md += f"\nOptimum A-B combination: dx = {a:g} m, h = {b:g} m (mean eps_pre {fmt_e(m)}).\n"
    files += write_table(data.out, "two_way_AB", tidy, md, "taguchi: mean eps_pre by dx and h")
    files += _figures(r, des, tw, data.out)
    return files


def _figures(r: pd.DataFrame, des: L27Design, tw: pd.DataFrame, out) -> list[str]:
    plt = style.pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True)
    for ax, f in zip(axes, ("A", "B", "C")):
        lv = des.factor_levels(f)
        for resp, mk in zip(RESPONSES, "os^"):
            y = r[resp].to_numpy()
            means = [y[lv == k].mean() for k in range(3)]
            ax.plot(range(3), np.array(means) / y.mean(), marker=mk, label=resp)
        ax.set_xticks(range(3), [f"{v:g}" for v in des.levels[f]])
        ax.set_xlabel(f"{f}: {des.names[f]}")
    axes[0].set_ylabel("level mean / overall mean")
    axes[-1].legend(fontsize=8)
    fig.suptitle("taguchi: main effects")
    files = [p.name for p in style.save(fig, out / "main_effects", ("png", "svg"))]
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for h in tw.columns:
        ax.plot(tw.index, tw[h], "o-", label=f"h = {h:g} m")
    ax.set_xlabel("dx (m)")
    ax.set_ylabel("mean eps_pre")
    ax.set_title("taguchi: A x B interaction")
    ax.legend()
    files += [p.name for p in style.save(fig, out / "interaction_AB", ("png", "svg"))]
    return files


STUDY = Study("taguchi", "L27 design of dx, h and dt on the plane wave (sph), with ANOVA",
              cases, report, methods=("sph",))

"""table9: eps_pre of sph, csph and fdtd on the Gaussian pulse at t0 and t1, dx 0.12 and 0.06,
regular and 5 % / 10 %-perturbed layouts over several seeds (docs/usage.md)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..output import style
from ..study.spec import CaseSpec, Study, StudyData
from ..output.tables import fmt_e, layout_label, markdown, write_table
from .common import DELTAS, by_scheme, gaussian_case, layouts_for, methods_in, with_forms


def cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    dxs, seeds = ((0.4, 0.32), range(2)) if quick else ((0.12, 0.06), range(5))
    return [gaussian_case(m, dx, delta, seed, **opts) for dx in dxs
            for m, opts in with_forms(methods)
            for delta in layouts_for(m) for seed in (seeds if delta else (0,))]


def summarise(rows: pd.DataFrame) -> pd.DataFrame:
    """Mean and sample standard deviation of eps_pre over seeds, per method x t x dx x layout;
    diverged or failed seeds are counted, not averaged."""
    keys = ["method", "t", "dx", "delta"]
    g = rows.groupby(keys, sort=False)
    out = g.agg(n_seeds=("seed", "size"), n_failed=("eps_pre", lambda s: int(s.isna().sum())),
                eps_pre_mean=("eps_pre", "mean"),
                eps_pre_std=("eps_pre", lambda s: float(s.std(ddof=1)) if s.notna().sum() > 1
                             else np.nan)).reset_index()
    out.insert(3, "layout", [layout_label(d) for d in out["delta"]])
    return out


def report(data: StudyData) -> list[str]:
    s = summarise(by_scheme(data.rows))
    dxs = sorted(s["dx"].unique(), reverse=True)
    header = ["method", "t (s)"] + [f"dx {dx:g}, {layout_label(d)}" for dx in dxs for d in DELTAS]
    lines = []
    for m in methods_in(s):
        for t in sorted(s["t"].unique()):
            cells = [m, f"{t:g}"]
            for dx in dxs:
                for d in DELTAS:
                    r = s[(s.method == m) & (s.t == t) & (s.dx == dx) & (s.delta == d)]
                    if r.empty:
                        cells.append("n/a")
                        continue
                    r = r.iloc[0]
                    cell = fmt_e(r.eps_pre_mean)
                    if d:
                        cell += f" ± {fmt_e(r.eps_pre_std, 1)} (n={r.n_seeds - r.n_failed})"
                    cells.append(cell)
            lines.append(cells)
    note = ("\neps_pre [E24] of the Gaussian pulse; perturbed cells: mean ± sample standard "
            "deviation over seeds. n/a: FDTD has no perturbed layout. csph: the default "
            "(consistent) form; cspm: the published study's corrective method [E28].\n")
    files = write_table(data.out, "table9", s, markdown(header, lines) + note,
                        "table9: eps_pre, Gaussian pulse")
    files += _figure(s, data.out / "table9")
    return files


def _figure(s: pd.DataFrame, path) -> list[str]:
    plt = style.pyplot()
    dxs = sorted(s["dx"].unique(), reverse=True)
    t1 = s["t"].max()
    fig, axes = plt.subplots(1, len(dxs), figsize=(5 * len(dxs), 3.8), squeeze=False, sharey=True)
    width = 0.25
    names = methods_in(s)
    for ax, dx in zip(axes[0], dxs):
        shown = [[] for _ in names]  # bar positions of each method (a label under its bars)
        for k, d in enumerate(DELTAS):
            sel = [s[(s.method == m) & (s.t == t1) & (s.dx == dx) & (s.delta == d)] for m in names]
            y = [r.eps_pre_mean.iloc[0] if len(r) else np.nan for r in sel]
            e = [r.eps_pre_std.iloc[0] if len(r) else np.nan for r in sel]
            x = np.arange(len(names)) + (k - 1) * width
            ax.bar(x, y, width, yerr=np.nan_to_num(e), capsize=3, label=layout_label(d))
            for i, v in enumerate(y):
                if np.isfinite(v):
                    shown[i].append(x[i])
        ax.set_xticks([np.mean(p) if p else i for i, p in enumerate(shown)], names)
        ax.set_title(f"dx = {dx:g} m, t = {t1:g} s")
        ax.set_yscale("log")
    axes[0][0].set_ylabel("eps_pre")
    axes[0][-1].legend(title="layout")
    return [p.name for p in style.save(fig, path, ("png", "svg"))]


STUDY = Study("table9", "SPH, CSPH and FDTD on the Gaussian pulse, regular and perturbed layouts",
              cases, report)

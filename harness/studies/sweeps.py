"""Plane-wave sweeps of sph (docs/usage.md): sweep-cfl (eps_pre vs Courant number, 4-point moving
average), sweep-ratio (eps_pre and mean neighbour count vs h/dx), sweep-dx (eps_pre vs dx with
a straight-line fit). Divergent runs are kept and marked."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from methods import get_method, resolve_discretisation
from problems import get_problem

from ..output import style
from ..study.spec import CaseSpec, Study, StudyData
from ..output.tables import fmt_e, markdown, write_table
from .plane_wave import plane_wave_case

C0 = get_problem("plane-wave").medium.c0


# quick variants: fewer points, and for cfl / ratio a 2x coarser lattice (same C and h/dx range)
def cfl_cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    """The published dt range (C 0.014-0.92 at dx 0.05) for a method without a hard Courant
    limit; a method with one sweeps its own range, ``C = limit/n ... limit``."""
    dx, n = (0.10, 6) if quick else (0.05, 30)
    out = []
    for m in methods:
        cls = get_method(m)
        lim = cls.cfl_limit(resolve_discretisation(get_problem("plane-wave"), dx=dx, cfl=0.1))
        if lim is None:
            lo, hi = (2e-5, 2.72e-4) if quick else (2e-6, 1.36e-4)
            out += [plane_wave_case(quick, method=m, dx=dx, h=2 * dx, dt=float(dt))
                    for dt in np.linspace(lo, hi, n)]
        else:
            out += [plane_wave_case(quick, method=m, dx=dx, cfl=float(c))
                    for c in np.linspace(lim / n, lim, n)]
    return out


def ratio_cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    ratios = np.arange(80, 481, 80 if quick else 4) / 100
    dx = 0.10 if quick else 0.05
    return [plane_wave_case(quick, method=m, dx=dx, h_ratio=float(q), cfl=0.35)
            for m in methods for q in ratios]


def dx_cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    dxs = np.arange(45 if quick else 15, 66, 5) / 1000
    return [plane_wave_case(quick, method=m, dx=float(d), h_ratio=1.5, cfl=0.35)
            for m in methods for d in dxs]


def moving_average(y: np.ndarray, n: int = 4) -> np.ndarray:
    """Trailing n-point mean over the finite values (nan until n finite values are seen)."""
    out = np.full(y.shape, np.nan)
    for i in range(n - 1, y.size):
        w = y[i - n + 1:i + 1]
        if np.isfinite(w).all():
            out[i] = w.mean()
    return out


def _rows(data: StudyData, x: str) -> pd.DataFrame:
    r = data.rows.sort_values(x, kind="stable").reset_index(drop=True)
    r["diverged_run"] = r["status"] != "done"
    return r


def _plot(r: pd.DataFrame, x: str, xlabel: str, title: str, extra=None):
    plt = style.pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.2))
    _draw(ax, r, x, xlabel, title, extra)
    return fig, ax


def _draw(ax, r: pd.DataFrame, x: str, xlabel: str, title: str, extra=None) -> None:
    """eps_pre of the runs against x on ax, divergent runs marked above them."""
    ok = ~r.diverged_run
    ax.plot(r[x][ok], r.eps_pre[ok], "o", ms=4, label="eps_pre")
    if (~ok).any():
        top = np.nanmax(r.eps_pre) if ok.any() else 1.0
        ax.plot(r[x][~ok], np.full((~ok).sum(), top * 1.3), "rx", ms=7, label="diverged")
    if extra:
        extra(ax)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("eps_pre")
    ax.set_yscale("log")
    ax.set_title(title)
    ax.legend(fontsize=8)


def report_cfl(data: StudyData) -> list[str]:
    """Per method: eps_pre against C with its 4-point moving average, and the largest stable
    and smallest divergent C; one panel a method (each sweeps its own range)."""
    rows = _rows(data, "cfl")
    parts, mds = [], []
    for method, r in rows.groupby("method", sort=False):
        r = r.reset_index(drop=True)
        r["eps_pre_ma4"] = moving_average(r.eps_pre.to_numpy())
        parts.append(r)
        ok = r[~r.diverged_run]
        last = ok.cfl.max() if len(ok) else math.nan
        first_bad = r[r.diverged_run].cfl.min() if r.diverged_run.any() else math.nan
        mds.append(f"### {method} (dx {r.dx.iloc[0]:g})\n\n" + markdown(
            ["dt (s)", "C", "eps_pre", "4-pt mean", "status"],
            [[f"{x.dt:.4g}", f"{x.cfl:.3f}", fmt_e(x.eps_pre), fmt_e(x.eps_pre_ma4), x.status]
             for x in r.itertuples()])
            + f"\nLargest stable C: {last:.3f}; smallest divergent C: "
              f"{'none' if math.isnan(first_bad) else f'{first_bad:.3f}'}.\n")
    r = pd.concat(parts, ignore_index=True)
    tidy = r[["method", "dt", "cfl", "dx", "h", "steps", "eps_pre", "eps_pre_ma4", "eps_vel",
              "eps_rho", "status", "error"]]
    files = write_table(data.out, "sweep_cfl", tidy, "\n".join(mds), "sweep-cfl: eps_pre against C")
    plt = style.pyplot()
    fig, axes = plt.subplots(1, len(parts), figsize=(7 * len(parts), 4.2), squeeze=False)
    for ax, p in zip(axes[0], parts):
        _draw(ax, p, "cfl", "Courant number C = c0 dt / dx",
              f"sweep-cfl, {p.method.iloc[0]} (dx {p.dx.iloc[0]:g})",
              lambda ax, p=p: ax.plot(p.cfl, p.eps_pre_ma4, "-", label="4-point moving average"))
    return files + [q.name for q in style.save(fig, data.out / "sweep_cfl", ("png", "svg"))]


def report_ratio(data: StudyData) -> list[str]:
    r = _rows(data, "h_ratio")
    r["eps_pre_ma4"] = moving_average(r.eps_pre.to_numpy())
    tidy = r[["h_ratio", "h", "dx", "dt", "cfl", "mean_neighbours", "eps_pre", "eps_pre_ma4",
              "eps_vel", "eps_rho", "status", "error"]]
    ok = r[~r.diverged_run]
    best = ok.loc[ok.eps_pre.idxmin()] if len(ok) else None
    md = markdown(["h/dx", "neighbours", "eps_pre", "4-pt mean", "status"],
                  [[f"{x.h_ratio:.2f}", f"{x.mean_neighbours:.1f}", fmt_e(x.eps_pre),
                    fmt_e(x.eps_pre_ma4), x.status] for x in r.itertuples()])
    if best is not None:
        md += f"\nSmallest eps_pre {fmt_e(best.eps_pre)} at h/dx = {best.h_ratio:.2f}.\n"
    files = write_table(data.out, "sweep_ratio", tidy, md, "sweep-ratio: eps_pre against h/dx")

    def twin(ax):
        ax.plot(r.h_ratio, r.eps_pre_ma4, "-", label="4-point moving average")
        ax2 = ax.twinx()
        ax2.plot(r.h_ratio, r.mean_neighbours, "k:", lw=1)
        ax2.set_ylabel("mean neighbour count (dotted)")
    fig, ax = _plot(r, "h_ratio", "h / dx", f"sweep-ratio (dx {r.dx.iloc[0]:g}, C 0.35)", twin)
    ax.legend(fontsize=8)
    return files + [p.name for p in style.save(fig, data.out / "sweep_ratio", ("png", "svg"))]


def line_fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Least-squares straight line y = a + b x: (a, b, R^2)."""
    b, a = np.polyfit(x, y, 1)
    res = y - (a + b * x)
    return float(a), float(b), float(1 - res @ res / ((y - y.mean()) @ (y - y.mean())))


def report_dx(data: StudyData) -> list[str]:
    r = _rows(data, "dx")
    ok = r[~r.diverged_run]
    a, b, r2 = line_fit(ok.dx.to_numpy(), ok.eps_pre.to_numpy()) if len(ok) > 1 else (math.nan,) * 3
    r["eps_pre_fit"] = a + b * r.dx
    tidy = r[["dx", "h", "dt", "cfl", "n_points", "eps_pre", "eps_pre_fit", "eps_vel", "eps_rho",
              "status", "error"]]
    md = markdown(["dx (m)", "N", "eps_pre", "line fit", "status"],
                  [[f"{x.dx:g}", x.n_points, fmt_e(x.eps_pre), fmt_e(x.eps_pre_fit), x.status]
                   for x in r.itertuples()])
    md += f"\nStraight-line fit: eps_pre = {a:.4e} + {b:.4e} dx (R^2 = {r2:.4f}).\n"
    files = write_table(data.out, "sweep_dx", tidy, md, "sweep-dx: eps_pre against dx")
    fig, ax = _plot(r, "dx", "dx (m)", "sweep-dx (h/dx 1.5, C 0.35)",
                    lambda ax: ax.plot(r.dx, r.eps_pre_fit, "-",
                                       label=f"fit {a:.3g} + {b:.3g} dx, R^2 {r2:.3f}"))
    ax.set_yscale("linear")
    ax.legend(fontsize=8)
    return files + [p.name for p in style.save(fig, data.out / "sweep_dx", ("png", "svg"))]


CFL = Study("sweep-cfl", "eps_pre against the Courant number, plane wave (sph; rbffd over "
            "its own range)", cfl_cases, report_cfl, methods=("sph", "rbffd"))
RATIO = Study("sweep-ratio", "eps_pre and neighbour count against h/dx, plane wave (sph)",
              ratio_cases, report_ratio, methods=("sph",))
DX = Study("sweep-dx", "eps_pre against dx with a straight-line fit, plane wave (sph)", dx_cases,
           report_dx, methods=("sph",))

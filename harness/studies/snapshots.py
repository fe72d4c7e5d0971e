"""snapshots: contour maps of rho' at 500, 1000, 1500 and 2000 steps and profiles along the
x-axis against the exact solution (rho' at 1000 steps; rho', p', u at 2000 steps), Gaussian
pulse, dx 0.06, C 0.02, h/dx 1.44 (docs/usage.md). The fields are kept in the case store (.npz)."""
from __future__ import annotations

import numpy as np

from problems import get_problem

from ..output import style
from ..study.spec import CaseSpec, Study, StudyData
from ..output.tables import fmt_e, markdown, write_table

STEPS = (500, 1000, 1500, 2000)
LABELS = {"rho": "rho' (kg/m^3)", "p": "p' (Pa)", "u": "u (m/s)"}
CFL = 0.02


def cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    # quick: 4x coarser with 4x fewer steps, so the same physical times
    dx, steps = (0.24, tuple(s // 4 for s in STEPS)) if quick else (0.06, STEPS)
    c0 = get_problem("gaussian").medium.c0
    dt = CFL * dx / c0
    return [CaseSpec("gaussian", m, {"dx": dx, "h_ratio": 1.44, "dt": dt}, tuple(n * dt for n in steps),
                     tags={}, capture="snapshot") for m in methods]


def report(data: StudyData) -> list[str]:
    r = data.rows
    lines = [[x.method, x.steps, f"{x.t_actual:.6g}", fmt_e(x.eps_pre), fmt_e(x.eps_rho),
              fmt_e(x.eps_vel)] for x in r.itertuples()]
    md = markdown(["method", "steps", "t (s)", "eps_pre", "eps_rho", "eps_vel"], lines)
    tidy = r[["method", "steps", "t", "t_actual", "dx", "dt", "cfl", "eps_pre", "eps_rho", "eps_vel"]]
    files = write_table(data.out, "snapshots", tidy, md, "snapshots: errors at each snapshot")
    ok = r[r.status == "done"].groupby("case", sort=False)["method"].first()
    arrays = {m: data.store.arrays(k) for k, m in ok.items()}
    if not arrays:
        return files
    files += _maps(arrays, data.out / "snapshots_rho")
    files += _profiles(arrays, data.out / "snapshots_profiles")
    return files


def _maps(arrays: dict, path) -> list[str]:
    plt = style.pyplot()
    n_t = sum(1 for k in next(iter(arrays.values())) if k.startswith("map_axes_"))
    fig, axes = plt.subplots(len(arrays), n_t, figsize=(3.4 * n_t, 3.2 * len(arrays)),
                             squeeze=False)
    vmax = max(float(np.nanmax(np.abs(a["map_0"]))) for a in arrays.values())
    for row, (m, a) in zip(axes, arrays.items()):
        for i, ax in enumerate(row):
            g = a[f"map_{i}"].astype(float)
            x0, y0, s = a[f"map_axes_{i}"]
            xs, ys = x0 + s * np.arange(g.shape[1]), y0 + s * np.arange(g.shape[0])
            levels = np.linspace(-vmax, vmax, 21)
            cs = ax.contourf(xs, ys, np.nan_to_num(g), levels=levels, cmap=style.DIVERGING,
                             extend="both")
            gx, gy = np.meshgrid(xs, ys)
            box = style.field_extent(gx.ravel(), gy.ravel(), np.nan_to_num(g).ravel())
            ax.set_xlim(box[0], box[1])
            ax.set_ylim(box[2], box[3])
            ax.set_aspect("equal")
            ax.set_title(f"{m}: {int(a[f't_{i}'][1])} steps", fontsize=9)
            ax.tick_params(labelsize=7)
    fig.colorbar(cs, ax=axes.ravel().tolist(), label="rho' (kg/m^3)")
    return [p.name for p in style.save(fig, path, ("png", "svg"))]


def _profiles(arrays: dict, path) -> list[str]:
    plt = style.pyplot()
    problem = get_problem("gaussian")
    a0 = next(iter(arrays.values()))
    n_t = sum(1 for k in a0 if k.startswith("map_axes_"))
    i1, i2 = min(1, n_t - 1), n_t - 1  # 1000 and 2000 steps
    panels = [("rho", i1), ("rho", i2), ("p", i2), ("u", i2)]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    for ax, (name, i) in zip(axes.ravel(), panels):
        t = a0[f"t_{i}"][0]
        for m, a in arrays.items():
            ax.plot(a[f"{name}_x_{i}"], a[f"{name}_{i}"], ".", ms=2.5, label=m)
        x = a0[f"{name}_x_{i}"]
        xs = np.linspace(max(0.0, x.min()), x.max(), 4001)
        ax.plot(xs, getattr(problem.exact(xs, np.zeros_like(xs), t), name), "k-", lw=0.9,
                label="exact")
        ax.set_xlim(0, min(x.max(), problem.medium.c0 * t + 4.0))
        ax.set_title(f"{LABELS[name]} along y = 0 at {int(a0[f't_{i}'][1])} steps (t = {t:.4g} s)",
                     fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel(LABELS[name])
        ax.legend(fontsize=7)
    fig.tight_layout()
    return [p.name for p in style.save(fig, path, ("png", "svg"))]


STUDY = Study("snapshots", "rho' maps and axis profiles at 500-2000 steps, Gaussian pulse",
              cases, report)

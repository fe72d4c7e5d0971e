"""wall: the Gaussian pulse beside a rigid wall at an angle to the lattice [E30]-[E37]: every
method x wall treatment x layout against dx at theta 30 degrees and against theta at the
middle dx, with observed orders, the accuracy-cost plane and error maps near the wall
(docs/usage.md).

Each method declares how it realises walls (``wall_option``: the option and its choices) and
its layouts; the study iterates them, so a new method with walls joins it by declaring both.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from methods import get_method
from problems import get_problem

from ..analysis.fits import loglog_slope
from ..output import style
from ..output.tables import fmt_e, markdown, write_table
from ..study.spec import CaseSpec, Study, StudyData
from .common import (by_scheme, cost_cell, dash, form_levels, forms_of, line_styles,
                     practice_cfl, seconds_to_reach, solver_seconds, wall_label, wall_layouts)

THETA, THETAS = 30.0, (0.0, 15.0, 45.0)
LEVELS = {"particle": (0.24, 0.12, 0.06, 0.03), "grid": (0.24, 0.12, 0.06, 0.03, 0.015)}
MIDDLE = 0.06
SEEDS = (0, 1, 2)
#: at the finest particle level one seed per perturbed layout (cost: docs/usage.md)
FINEST_SEEDS = (0,)
DELTAS = (0.05, 0.10)
QUICK = dict(levels={"particle": (0.48, 0.32), "grid": (0.48, 0.32, 0.24)}, middle=0.32,
             thetas=(0.0,), seeds=(0,), deltas=(0.10,))
TARGETS = (1e-2, 3e-3)


def _case(method, option, treatment, dx, layout, delta, seed, theta, block, capture="",
          opts=None):
    disc = {option: treatment, **(opts or {})}
    cfl = practice_cfl(method, get_problem("wall", theta=theta), **disc)  # best practice
    return CaseSpec("wall", method, {"dx": dx, "layout": layout, "delta": delta, "seed": seed,
                                     **disc, **cfl},
                    problem_params={"theta": theta},
                    tags={"treatment": treatment, "theta": theta, "block": block},
                    capture=capture)


def cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    """theta 30 at every level of each method's family; theta 0, 15, 45 at the middle dx."""
    q = QUICK if quick else dict(levels=LEVELS, middle=MIDDLE, thetas=THETAS, seeds=SEEDS,
                                 deltas=DELTAS)
    out = []
    for m in methods:
        cls = get_method(m)
        if not hasattr(cls, "wall_option"):
            continue  # a method without walls has no place in this study
        option, treatments = cls.wall_option
        for opts in forms_of(m, published=False):
            levels = form_levels(m, opts, q["levels"][cls.family])
            for tr in treatments:
                for dx in levels:
                    finest = dx == min(levels) and not quick and cls.family != "grid"
                    seeds = FINEST_SEEDS if finest else q["seeds"]
                    for lay, d, s in wall_layouts(m, seeds, q["deltas"]):
                        # the error maps: each method's default form at its finest level
                        cap = ("wall_error" if dx == min(levels) and lay == "regular"
                               and not opts else "")
                        out.append(_case(m, option, tr, dx, lay, d, s, THETA, "dx", cap, opts))
                for th in q["thetas"]:
                    for lay, d, s in wall_layouts(m, q["seeds"], q["deltas"]):
                        out.append(_case(m, option, tr, q["middle"], lay, d, s, th, "theta",
                                         "", opts))
    return out


def summarise(rows: pd.DataFrame) -> pd.DataFrame:
    """Mean (and sample std) over seeds of eps_pre, energy and wall seconds per method x
    treatment x layout x dx x theta x output time; diverged or failed seeds are counted."""
    keys = ["method", "method_class", "treatment", "layout", "delta", "dx", "theta", "t"]
    r = by_scheme(rows)
    if "energy_rel" not in r:
        r["energy_rel"] = np.nan
    r["wall_s"] = solver_seconds(r)  # as harness plot-cost counts them
    g = r.groupby(keys, sort=False)
    out = g.agg(n_seeds=("seed", "size"), n_failed=("eps_pre", lambda s: int(s.isna().sum())),
                eps_pre=("eps_pre", "mean"),
                eps_pre_std=("eps_pre", lambda s: float(s.std(ddof=1)) if s.notna().sum() > 1
                             else np.nan),
                eps_pre_max=("eps_pre_max", "mean"), energy_rel=("energy_rel", "mean"),
                wall_s=("wall_s", "mean"), n_points=("n_points", "mean")).reset_index()
    out.insert(3, "label", [wall_label(x) for x in out.itertuples()])
    return out


def orders(s: pd.DataFrame) -> pd.DataFrame:
    """Least-squares order of eps_pre in dx per combination at theta 30."""
    out = []
    for (label, t), g in s[s.theta == THETA].groupby(["label", "t"], sort=False):
        g = g.dropna(subset=["eps_pre"]).sort_values("dx")
        out.append(dict(label=label, t=t, n_levels=len(g),
                        order=loglog_slope(g.dx, g.eps_pre) if len(g) > 1 else math.nan,
                        dx_min=g.dx.min(), dx_max=g.dx.max(),
                        eps_at_dx_min=g.eps_pre.iloc[0] if len(g) else math.nan))
    return pd.DataFrame(out)


def cost_to_reach(s: pd.DataFrame, targets=TARGETS) -> pd.DataFrame:
    """Wall seconds each combination needs to reach each target eps_pre at theta 30 and the last
    output time (:func:`~harness.studies.common.seconds_to_reach`)."""
    t1 = s.t.max()
    return pd.DataFrame([dict(label=label, **seconds_to_reach(g, "eps_pre", targets))
                         for label, g in s[(s.theta == THETA) & (s.t == t1)].groupby(
                             "label", sort=False)])


def report(data: StudyData) -> list[str]:
    s = summarise(data.rows)
    files = []
    lines = [[x.label, f"{x.theta:g}", f"{x.dx:g}", f"{x.t:g}",
              fmt_e(x.eps_pre) + (f" ± {fmt_e(x.eps_pre_std, 1)} (n={x.n_seeds - x.n_failed})"
                                  if x.n_seeds > 1 else ""),
              "" if pd.isna(x.energy_rel) else f"{x.energy_rel:.5f}", f"{x.wall_s:.3g}",
              int(x.n_points)] for x in s.itertuples()]
    files += write_table(data.out, "wall", s, markdown(
        ["method treatment, layout", "theta", "dx", "t (s)", "eps_pre", "E/E0", "wall s",
         "points"], lines) + "\neps_pre [E24] over the error region [E31]; E/E0: the fluid's "
        "energy over its initial value at t; wall s: the solver's wall-clock seconds to t (set-up, "
        "neighbour search, stepping; not the error evaluation), mean over seeds, cases run two "
        "at a time, each code path run once untimed first in its process.\n",
        "wall: eps_pre by method, wall treatment, layout, dx and theta")
    o = orders(s)
    files += write_table(data.out, "orders", o, markdown(
        ["method treatment, layout", "t (s)", "observed order", "levels", "dx range"],
        [[x.label, f"{x.t:g}", f"{x.order:.2f}", x.n_levels, f"{x.dx_min:g}-{x.dx_max:g}"]
         for x in o.itertuples()]) + f"\nLeast-squares slope of log eps_pre against log dx at "
        f"theta {THETA:g} (mean over seeds per level).\n", "wall: observed orders")
    c = cost_to_reach(s)
    cols = [k for k in c.columns if k.startswith("wall_s_to_")]
    ranked = c.sort_values(cols[0], na_position="last")

    files += write_table(data.out, "cost", ranked, markdown(
        ["method treatment, layout"] + [f"wall s to eps_pre {k[10:]}" for k in cols],
        [[x["label"]] + [cost_cell(x, k) for k in cols] for x in ranked.to_dict("records")])
        + f"\ntheta {THETA:g}, t = {s.t.max():g} s: wall seconds interpolated log-log between "
        "the two levels that bracket the target (never extrapolated; <=: the coarsest level "
        "already reaches it), cases run two at a time.\n",
        "wall: the accuracy-cost plane, seconds to reach a given error")
    files += _figures(s, data.out)
    files += _maps(data)
    return files


def _figures(s: pd.DataFrame, out) -> list[str]:
    plt = style.pyplot()
    t1 = s.t.max()
    sel = s[(s.theta == THETA) & (s.t == t1)]
    files = []
    for x_col, name, xlabel in (("dx", "wall_eps_dx", "dx (m)"),
                                ("wall_s", "wall_accuracy_cost", "wall-clock seconds")):
        fig, ax = plt.subplots(figsize=(7.5, 5.2))
        for (label, m, d, lay), g in sel.groupby(["label", "method", "delta", "layout"],
                                                 sort=False):
            g = g.sort_values("dx")
            st = line_styles(m)
            ls = ":" if lay == "fitted" else dash(d)
            tr = g.treatment.iloc[0]
            mk = {"mirror": "o", "dummy": "s", "staircase": "^", "conformal": "v"}.get(tr, "x")
            ax.loglog(g[x_col], g.eps_pre, ls, color=st.get("color"), marker=mk, ms=4,
                      label=label)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"eps_pre at t = {t1:g} s")
        ax.set_title(f"wall at {THETA:g} degrees: " + ("error against dx" if x_col == "dx"
                                                       else "error against cost"))
        if x_col == "wall_s":
            for tgt in TARGETS:
                ax.axhline(tgt, color="0.6", lw=0.7, ls="--")
        ax.legend(fontsize=6, ncol=2)
        files += [p.name for p in style.save(fig, out / name, ("png", "svg"))]
    mids = s[s.theta != THETA].dx.unique()
    if len(mids):
        th = s[np.isclose(s.dx, mids[0]) & (s.t == t1)]
        fig, ax = plt.subplots(figsize=(7.5, 5.2))
        for (label, m, d, lay), g in th.groupby(["label", "method", "delta", "layout"],
                                                sort=False):
            g = g.sort_values("theta")
            ax.semilogy(g.theta, g.eps_pre, ":" if lay == "fitted" else dash(d),
                        color=line_styles(m).get("color"), marker="o", ms=4, label=label)
        ax.set_xlabel("wall angle theta (degrees)")
        ax.set_ylabel(f"eps_pre at t = {t1:g} s, dx = {mids[0]:g} m")
        ax.set_title("wall: error against the wall's angle to the lattice")
        ax.legend(fontsize=6, ncol=2)
        files += [p.name for p in style.save(fig, out / "wall_eps_theta", ("png", "svg"))]
    return files


def _maps(data: StudyData) -> list[str]:
    r = data.rows
    keep = by_scheme(r[(r.status == "done") & (r.layout == "regular") & (r.theta == THETA)])
    cases = []
    for (m, tr), g in keep.groupby(["method", "treatment"], sort=False):
        finest = g[g.dx == g.dx.min()]
        key = finest.case.iloc[0]
        if data.store.npz_path(key).exists():
            cases.append((f"{m} {tr}, dx {finest.dx.iloc[0]:g}", data.store.arrays(key)))
    if not cases:
        return []
    plt = style.pyplot()
    n = len(cases)
    ncol = min(n, 3)
    nrow = int(math.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.8 * nrow), squeeze=False)
    vmax = max(float(np.max(np.abs(a["err"]))) for _, a in cases)
    for ax, (title, a) in zip(axes.ravel(), cases):
        sc = ax.scatter(a["x"], a["y"], c=a["err"], s=2, cmap="RdBu_r", vmin=-vmax, vmax=vmax)
        ax.set_aspect("equal")
        ax.set_title(title, fontsize=9)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8, label="p' - p'_exact (Pa)")
    fig.suptitle(f"wall at {THETA:g} degrees: pressure error near the wall at "
                 f"t = {float(cases[0][1]['t'][0]):.3g} s, finest level, cut layout / grid")
    return [p.name for p in style.save(fig, data.out / "wall_error_maps", ("png",))]


STUDY = Study("wall", "the Gaussian pulse beside a rigid wall at an angle: methods x wall "
              "treatments x layouts against dx and theta, accuracy against cost", cases, report)

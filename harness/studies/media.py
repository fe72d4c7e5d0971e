"""media: a plane pulse crossing an interface between two fluids [E45]-[E51]: every method x
momentum form x layout against dx for each contrast and interface angle, the measured
reflection and transmission coefficients and arrival positions against the exact ones, the
spurious interface pressure, orders and the accuracy-cost plane (docs/usage.md).

A method joins by supporting material regions: the study asks each method's ``check``
whether it runs the problem, and iterates the momentum forms of those that declare
``media_option`` (the option and its choices).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from methods import get_method
from problems import get_problem

from ..analysis.fits import loglog_slope
from ..output import style
from ..output.tables import fmt_e, layout_label, markdown, write_table
from ..study.spec import CaseSpec, Study, StudyData
from .common import (best_forms, by_scheme, cost_cell, dash, form_levels, is_grid, line_styles,
                     media_choices, practice_cfl, runs_problem, seconds_to_reach,
                     solver_seconds)

#: (contrast, interface angle phi, incidence) -> levels. Oblique incidence (the problem runs
#: it below the critical angle) is not studied: at 20 degrees a signal the arrival bound [E61]
#: misses reached its error region and fdtd's error stalled near 3e-3 (issue 33 removed the
#: provisional rows; the closing note of issue 19 has the measurements)
PROBLEMS = {("moderate", 0.0, 0.0): (0.24, 0.12, 0.06, 0.03),
            ("moderate", 30.0, 0.0): (0.24, 0.12, 0.06, 0.03),
            ("air-water", 0.0, 0.0): (0.24, 0.12, 0.06), ("air-water", 30.0, 0.0): (0.24, 0.12, 0.06)}
#: the problems' grouping columns
G = ["contrast", "phi", "incidence"]
#: the grid's extra levels (cheap: its orders and the cost plane below the particles' reach)
GRID_FINER = {"moderate": (0.015, 0.0075), "air-water": (0.03, 0.015)}
#: seeds of the perturbed layouts; the finest particle level of each problem runs seed 0 only
#: (it costs as much as all the coarser levels and seeds together)
SEEDS = (0, 1, 2)
DELTAS = (0.05, 0.10)
#: as the cylinder study: each family at its own Courant number (of the faster medium) ...
CFL = {"particle": 0.3, "grid": 0.5}
#: ... except the particles at the air-water contrast, where the number-density form is
#: unstable above C ~ 0.15-0.2 (the stability block measures it): the light particles beside
#: the heavy ones are far stiffer than either medium [E52]
STRESS_CFL = {("air-water", "particle"): 0.1}
#: the stability block: particle methods x forms x Courant numbers, both contrasts, phi 0
STABILITY = dict(dx=0.24, cfl=(0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.6))
PROFILE_DX = 0.06
QUICK = dict(problems={("moderate", 0.0, 0.0): (0.48, 0.32), ("air-water", 30.0, 0.0): (0.48,)},
             seeds=(0,), deltas=(0.10,), stability=dict(dx=0.48, cfl=(0.05, 0.3)), finer={})
TARGETS = (1e-2, 3e-3)


def cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    q = QUICK if quick else dict(problems=PROBLEMS, seeds=SEEDS, deltas=DELTAS,
                                 stability=STABILITY, finer=GRID_FINER)
    out = []
    for (contrast, phi, inc), levels in q["problems"].items():
        params = {"contrast": contrast, "phi": phi, "incidence": inc}
        pb = get_problem("interface", **params)
        for m in methods:
            if not runs_problem(m, pb):
                continue  # a method without material regions
            cls = get_method(m)
            cfl = STRESS_CFL.get((contrast, cls.family), CFL[cls.family])
            finer = q["finer"].get(contrast, ()) if cls.family == "grid" else ()
            for disc, form in _forms(m) + _best_forms(m):
                for dx in form_levels(m, disc, levels + finer):
                    seeds = q["seeds"] if dx != levels[-1] else q["seeds"][:1]
                    lays = [("regular", 0.0, 0)]
                    if "perturbed" in cls.layouts:
                        lays += [("perturbed", d, s) for d in q["deltas"] for s in seeds]
                    for lay, d, s in lays:  # best practice where declared, else cfl
                        out.append(_case(params, m, form, "dx", dict(
                            disc, dx=dx, layout=lay, delta=d, seed=s,
                            **practice_cfl(m, pb, cfl, **disc))))
    st = q["stability"]
    for contrast in ("moderate", "air-water"):
        params = {"contrast": contrast, "phi": 0.0, "incidence": 0.0}
        pb = get_problem("interface", **params)
        for m in methods:
            cls = get_method(m)
            if cls.family != "particle" or not runs_problem(m, pb):
                continue
            for disc, form in _forms(m):
                for cfl in st["cfl"]:
                    out.append(_case(params, m, form, "stability", dict(
                        disc, dx=st["dx"], layout="regular", delta=0.0, seed=0, cfl=cfl)))
    return out


def _forms(method: str) -> list[tuple[dict, str]]:
    """The method's forms across media (:func:`media_choices`) as discretisation options and
    tags."""
    option, forms = media_choices(method)
    return [({option: f} if option else {}, f) for f in forms]


def _best_forms(method: str) -> list[tuple[dict, str]]:
    """The method's best forms (``best_forms``, e.g. fourth-order FDTD), each on the
    baseline of its media forms."""
    base = _forms(method)[0]
    return [(dict(base[0], **o), base[1]) for o in best_forms(method)]


def _case(params: dict, method: str, form: str, block: str, disc: dict) -> CaseSpec:
    return CaseSpec("interface", method, disc, problem_params=params,
                    tags={**params, "form": form, "block": block}, capture="interface")


def _label(row) -> str:
    if is_grid(row):
        return f"{row.method}, grid"
    return f"{row.method} {row.form}, {layout_label(row.delta)}"


def measured(data: StudyData) -> pd.DataFrame:
    """Per case and output time: R and T measured as the signed peak of p' over A on the
    medium-1 and medium-2 sides, the same from the exact field at the same points, the
    arrival offsets (the p'^2-weighted mean position against the exact one, over c) and the
    largest error within two smoothing lengths of the interface, from the stored captures."""
    r = data.rows[data.rows.status == "done"].drop_duplicates(["case", "t"])
    out = []
    problems = {}  # one per parameter set: a problem's set-up bounds its error region
    for x in r.itertuples():
        if not data.store.npz_path(x.case).exists():
            continue
        a = data.store.arrays(x.case)
        params = (x.contrast, x.phi, x.incidence)
        if params not in problems:
            problems[params] = get_problem("interface", contrast=x.contrast, phi=x.phi,
                                           incidence=x.incidence)
        pb = problems[params]
        i = int(np.argmin([abs(a[f"t_{k}"][0] - x.t_actual) for k in range(len(pb.output_times))]))
        pk = a[f"peaks_{i}"]
        out.append(dict(case=x.case, t=x.t, R=pk[0, 0] / pb.A, R_sampled=pk[1, 0] / pb.A,
                        T=pk[2, 0] / pb.A, T_sampled=pk[3, 0] / pb.A, R_exact=pb.R,
                        T_exact=pb.T, R_arrival_s=(pk[0, 1] - pk[1, 1]) / pb.c1,
                        T_arrival_s=(pk[2, 1] - pk[3, 1]) / pb.c2,
                        interface_error=float(a[f"interface_error_{i}"][0]) / pb.A))
    return pd.DataFrame(out)


def summarise(data: StudyData) -> pd.DataFrame:
    r = by_scheme(data.rows[data.rows.block == "dx"], families=("grid",))
    r["wall_s"] = solver_seconds(r)
    m = measured(data)
    if len(m):
        r = r.merge(m, on=["case", "t"], how="left")
    for c in ("R", "T", "R_exact", "T_exact", "R_arrival_s", "T_arrival_s", "interface_error",
              "energy_rel"):
        if c not in r:
            r[c] = np.nan
    r["R_rel"] = r.R / r.R_exact - 1
    r["T_rel"] = r["T"] / r.T_exact - 1
    keys = G + ["method", "method_class", "form", "layout", "delta", "dx", "t"]
    g = r.groupby(keys, sort=False)
    out = g.agg(n_seeds=("seed", "size"), n_failed=("eps_pre", lambda s: int(s.isna().sum())),
                eps_pre=("eps_pre", "mean"),
                eps_pre_std=("eps_pre", lambda s: float(s.std(ddof=1)) if s.notna().sum() > 1
                             else np.nan),
                R=("R", "mean"), T=("T", "mean"), R_exact=("R_exact", "first"),
                T_exact=("T_exact", "first"), R_rel=("R_rel", "mean"), T_rel=("T_rel", "mean"),
                R_arrival_s=("R_arrival_s", "mean"), T_arrival_s=("T_arrival_s", "mean"),
                interface_error=("interface_error", "mean"), energy_rel=("energy_rel", "mean"),
                wall_s=("wall_s", "mean"), n_points=("n_points", "mean"),
                error=("error", lambda s: next((e for e in s if isinstance(e, str) and e), ""))
                ).reset_index()
    out.insert(5, "label", [_label(x) for x in out.itertuples()])
    return out


def orders(s: pd.DataFrame) -> pd.DataFrame:
    out = []
    last = s[s.t == s.groupby(G).t.transform("max")]
    for (c, phi, inc, label), g in last.groupby(G + ["label"], sort=False):
        g = g.dropna(subset=["eps_pre"]).sort_values("dx")
        out.append(dict(contrast=c, phi=phi, incidence=inc, label=label, n_levels=len(g),
                        order=loglog_slope(g.dx, g.eps_pre) if len(g) > 1 else math.nan,
                        dx_min=g.dx.min() if len(g) else math.nan,
                        dx_max=g.dx.max() if len(g) else math.nan))
    return pd.DataFrame(out)


def cost_to_reach(s: pd.DataFrame, targets=TARGETS) -> pd.DataFrame:
    """Seconds to reach each target eps_pre at the last output time, and to get R and T both
    within 1 % (the coarsest level from which every finer one is within 1 %)."""
    last = s[s.t == s.groupby(G).t.transform("max")]
    out = []
    for (c, phi, inc, label), g in last.groupby(G + ["label"], sort=False):
        row = dict(contrast=c, phi=phi, incidence=inc, label=label,
                   **seconds_to_reach(g, "eps_pre", targets))
        g = g.sort_values("dx")
        ok = (g.R_rel.abs() <= 0.01) & (g.T_rel.abs() <= 0.01)
        # the coarsest dx from which every finer level keeps R and T within 1 %
        good = np.cumprod(ok.to_numpy()).astype(bool)  # g runs fine to coarse
        row["dx_RT_1pc"] = float(g.dx[good].max()) if good.any() else math.nan
        row["wall_s_RT_1pc"] = float(g.wall_s[good].iloc[-1]) if good.any() else math.nan
        out.append(row)
    return pd.DataFrame(out)


def report(data: StudyData) -> list[str]:
    s = summarise(data)
    files = []
    lines = [[x.contrast, f"{x.phi:g}", f"{x.incidence:g}", x.label, f"{x.dx:g}", f"{x.t:g}",
              fmt_e(x.eps_pre, 3) + (f" ± {fmt_e(x.eps_pre_std, 1)} (n={x.n_seeds - x.n_failed})"
                                     if x.n_seeds > 1 else ""),
              f"{x.R:.4f} ({100 * x.R_rel:+.2f} %)", f"{x.T:.4f} ({100 * x.T_rel:+.2f} %)",
              fmt_e(x.R_arrival_s, 2), fmt_e(x.T_arrival_s, 2), fmt_e(x.interface_error, 2),
              "" if pd.isna(x.energy_rel) else f"{x.energy_rel:.4f}", f"{x.wall_s:.3g}",
              x.error[:60]] for x in s.itertuples()]
    files += write_table(data.out, "media", s, markdown(
        ["contrast", "phi", "incidence", "method form, layout", "dx", "t (s)", "eps_pre",
         "R (vs exact)", "T (vs exact)", "R arrival (s)", "T arrival (s)", "interface error", "E/E0", "wall s",
         "failure"], lines)
        + "\neps_pre [E24] over the error region [E49]/[E61]; R, T: the signed peak of p' on "
        "the medium-1 side (where the incident pulse has left) and the medium-2 side over the "
        "incident amplitude (in brackets: against the exact R, T [E46]/[E60]; meaningful at the "
        "second output time, when the pulses are apart); arrival: the p'^2-weighted mean "
        "position minus the exact one at the same points, over the side's sound speed; "
        "interface error: max |p' - p'_exact| within two smoothing lengths (FDTD: two cells) of "
        "the interface where no exact pulse is (blank while one is), over A; mean over "
        "seeds.\n",
        "media: two fluids, errors and the measured R and T")
    o = orders(s)
    files += write_table(data.out, "orders", o, markdown(
        ["contrast", "phi", "incidence", "method form, layout", "observed order", "levels",
         "dx range"],
        [[x.contrast, f"{x.phi:g}", f"{x.incidence:g}", x.label, f"{x.order:.2f}", x.n_levels,
          f"{x.dx_min:g}-{x.dx_max:g}"] for x in o.itertuples()])
        + "\nLeast-squares slope of log eps_pre against log dx at the last output time.\n",
        "media: observed orders")
    c = cost_to_reach(s)
    cols = [k for k in c.columns if k.startswith("wall_s_to_")]

    files += write_table(data.out, "cost", c, markdown(
        ["contrast", "phi", "incidence", "method form, layout"]
        + [f"wall s to eps_pre {k[10:]}" for k in cols]
        + ["R, T within 1 % from dx", "its wall s"],
        [[x["contrast"], f"{x['phi']:g}", f"{x['incidence']:g}", x["label"]]
         + [cost_cell(x, k) for k in cols]
         + ["never" if pd.isna(x["dx_RT_1pc"]) else f"{x['dx_RT_1pc']:g}",
            "" if pd.isna(x["wall_s_RT_1pc"]) else f"{x['wall_s_RT_1pc']:.3g}"]
         for x in c.to_dict("records")])
        + "\nThe last output time; seconds interpolated log-log between bracketing levels (never "
        "extrapolated); R, T within 1 %: the coarsest dx from which every finer level has both "
        "within 1 % of the exact, and that level's seconds; cases run two at a time.\n",
        "media: the accuracy-cost plane")
    sp = spurious(s)
    files += write_table(data.out, "spurious", sp, markdown(
        ["contrast", "phi", "incidence", "method", "layout", "dx", "baseline form",
         "its interface error",
         "form", "its interface error", "ratio"],
        [[x.contrast, f"{x.phi:g}", f"{x.incidence:g}", x.method, x.layout, f"{x.dx:g}",
          x.baseline,
          fmt_e(x.baseline_error, 3), x.form, fmt_e(x.interface_error, 3),
          "" if pd.isna(x.ratio) else f"{x.ratio:.3g}"] for x in sp.itertuples()])
        + "\nThe spurious interface pressure: max |p' - p'_exact| within two smoothing lengths "
        "of the interface over A, at the last output time (the pulses are clear of the "
        "interface), mean over seeds; each method's other forms against its baseline, the first "
        "of its `media_option` (the standard weights m_j/rho_j^2).\n",
        "media: the spurious interface pressure, form against form")
    st = stability(data)
    files += write_table(data.out, "stability", st, markdown(
        ["contrast", "method form", "C", "steps", "outcome", "E/E0 at the end", "eps_pre"],
        [[x.contrast, x.label, f"{x.cfl:g}", x.steps, x.outcome,
          "" if pd.isna(x.energy_rel) else f"{x.energy_rel:.4g}", fmt_e(x.eps_pre, 3)]
         for x in st.itertuples()])
        + f"\nRegular lattice, phi 0, dx {STABILITY['dx']:g} m (quick: its own), to the last "
        "output time; C of the faster medium; E/E0 the acoustic energy of the per-particle "
        "media [E51] (the standard forms do not conserve it across the jump); a divergence "
        "is recorded with its step and time.\n", "media: stability of the particle forms")
    files += _figures(s, data.out)
    files += _profiles(data)
    return files


def spurious(s: pd.DataFrame) -> pd.DataFrame:
    """Per method with several media forms: each form's interface error at the last output
    time against its baseline form's (the first of its ``media_option``), level by level."""
    last = s[s.t == s.groupby(G).t.transform("max")].copy()
    last["layout_name"] = [layout_label(d) for d in last.delta]
    out = []
    keys = G + ["method", "method_class", "layout_name", "dx"]
    for (c, phi, inc, m, cls, lay, dx), g in last.groupby(keys, sort=False):
        forms = media_choices(cls)[1]
        if len(forms) < 2:
            continue
        err = dict(zip(g.form, g.interface_error))
        base = forms[0]
        for f in forms[1:]:
            if base in err and f in err:
                out.append(dict(contrast=c, phi=phi, incidence=inc, method=m, layout=lay, dx=dx,
                                baseline=base,
                                baseline_error=err[base], form=f, interface_error=err[f],
                                ratio=err[f] / err[base] if err[base] > 0 else math.nan))
    return pd.DataFrame(out, columns=G + ["method", "layout", "dx", "baseline",
                                      "baseline_error", "form", "interface_error", "ratio"])


def stability(data: StudyData) -> pd.DataFrame:
    """The stability block at the last output time: outcome, energy and error per form and C."""
    r = data.rows[data.rows.block == "stability"]
    r = r.sort_values("t").groupby("case", sort=False).tail(1)
    r = r.sort_values(["contrast", "method", "form", "cfl"], ascending=[False, True, True, True])
    out = [dict(contrast=x.contrast, label=f"{x.method} {x.form}", cfl=x.cfl,
                steps=int(x.steps) if pd.notna(x.steps) else "",
                outcome="stable" if x.status == "done" else str(x.error)[:70],
                energy_rel=x.energy_rel, eps_pre=x.eps_pre) for x in r.itertuples()]
    return pd.DataFrame(out, columns=["contrast", "label", "cfl", "steps", "outcome",
                                      "energy_rel", "eps_pre"])


def _figures(s: pd.DataFrame, out) -> list[str]:
    plt = style.pyplot()
    files = []
    last = s[s.t == s.groupby(G).t.transform("max")]
    groups = list(last.groupby(G, sort=False))
    for name, ycols, xcol, ylabel in (
            ("media_eps_dx", ["eps_pre"], "dx", "eps_pre at the last output time"),
            ("media_accuracy_cost", ["eps_pre"], "wall_s", "eps_pre at the last output time"),
            ("media_RT_dx", ["R_rel", "T_rel"], "dx", "measured / exact - 1")):
        fig, axes = plt.subplots(1, len(groups), figsize=(5.0 * len(groups), 4.2), squeeze=False)
        for ax, ((contrast, phi, inc), g) in zip(axes[0], groups):
            for (label, m, d), h in g.groupby(["label", "method", "delta"], sort=False):
                h = h.sort_values(xcol)
                for col, mk in zip(ycols, ("o", "s")):
                    y = h[col].abs() if col.endswith("_rel") else h[col]
                    ax.loglog(h[xcol], y, dash(d), color=line_styles(m).get("color"), marker=mk,
                              ms=3, label=f"{label}" + (f" ({col[0]})" if len(ycols) > 1 else ""))
            ax.set_title(f"{contrast}, phi {phi:g}" + (f", incidence {inc:g}" if inc else ""),
                         fontsize=9)
            ax.set_xlabel("dx (m)" if xcol == "dx" else "wall-clock seconds")
            if name == "media_RT_dx":
                ax.axhline(0.01, color="0.6", lw=0.7, ls="--")
        axes[0, 0].set_ylabel(ylabel if name != "media_RT_dx" else "|measured / exact - 1| of R, T")
        axes[0, 0].legend(fontsize=5, ncol=2)
        files += [p.name for p in style.save(fig, out / name, ("png", "svg"))]
    return files


def _profiles(data: StudyData) -> list[str]:
    """p' along the interface normal at both output times, moderate contrast, phi 0, regular
    layouts at PROFILE_DX (the quick variant: its finest level): the spurious interface
    pressure in view."""
    r = data.rows
    r = by_scheme(r[(r.status == "done") & (r.block == "dx") & (r.contrast == "moderate")
                    & (r.phi == 0.0) & (r.incidence == 0.0) & (r.layout == "regular")],
                  families=("grid",))
    if not len(r):
        return []
    dx = PROFILE_DX if np.isclose(r.dx, PROFILE_DX).any() else r.dx.min()
    r = r[np.isclose(r.dx, dx)].drop_duplicates("case")
    plt = style.pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    drawn = False
    for x in r.itertuples():
        if not data.store.npz_path(x.case).exists():
            continue
        a = data.store.arrays(x.case)
        for i, ax in enumerate(axes):
            if f"line_xi_{i}" not in a:
                continue
            if not drawn:
                ax.plot(a[f"line_xi_{i}"], a[f"line_exact_{i}"], "k-", lw=1.5, alpha=0.6,
                        label="exact")
            ax.plot(a[f"line_xi_{i}"], a[f"line_p_{i}"], ".-", ms=2, lw=0.8,
                    color=line_styles(x.method).get("color"),
                    ls="--" if x.form == "number-density" else "-", label=_label(x))
            ax.set_title(f"t = {a[f't_{i}'][0]:.4g} s", fontsize=9)
        drawn = True
    for ax in axes:
        ax.axvline(0.0, color="0.5", lw=0.6)
        ax.set_ylabel("p' (Pa)")
    axes[-1].set_xlabel("distance from the interface along its normal (m)")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"media: p' across the interface, moderate contrast, phi 0, dx {dx:g} m")
    return [p.name for p in style.save(fig, data.out / "media_profiles", ("png", "svg"))]


STUDY = Study("media", "a plane pulse crossing an interface between two fluids: methods x "
              "momentum forms x layouts against dx, measured R and T, accuracy against cost",
              cases, report)

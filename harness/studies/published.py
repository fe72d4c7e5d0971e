"""published: the published study's tables beside ours, in each candidate norm [E29]
(``results/published/``; docs/published.md says what each table shows and why).

Its own cases are the sensitivity runs: the Gaussian pulse's unknown published parameters
(h/dx, the domain's half-width) varied around ours, regular lattice, seed 0. Everything else
it reads from the committed records of the studies beside it in the same results tree
(:data:`READS`): table9, taguchi and the three sweeps. A missing sibling study is named in
``summary.md`` and its comparison left out; nothing is recomputed.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from .. import published as pub
from ..analysis import anova_table
from ..analysis.design import L27Design, anova
from ..analysis.fits import loglog_slope
from ..output.records import atomic_write_text
from ..output.tables import fmt_e, layout_label, markdown, write_table
from ..study.report import load_rows
from ..study.spec import CaseSpec, Study, StudyData
from ..study.store import CaseStore
from .common import PUBLISHED_FORMS, by_scheme, forms_of, gaussian_case, is_grid

#: the studies whose records the comparison reads, from the same results tree
READS = ("table9", "taguchi", "sweep-cfl", "sweep-ratio", "sweep-dx")
#: the norms compared: eps_pre [E24] and the two candidates [E29]
NORMS = ("eps_pre", "eps_pre_l2n", "eps_pre_dom")
#: our schemes beside each published method of Table 9
OURS_FOR = {"sph_corrective": ("cspm", "csph", "sph"), "fdtd": ("fdtd",)}
TIMES = {"t0": 0.02, "t1": 0.04}
#: sensitivity levels (ours: h/dx 1.44, half-width 16 m, from table9)
RATIOS, HALF_WIDTHS = (1.2, 1.6, 2.0), (10.0, 12.0, 14.0)
DEFAULT_RATIO, DEFAULT_HALF_WIDTH = 1.44, 16.0


def _schemes(methods: tuple[str, ...]) -> list[tuple[str, dict]]:
    """(method, options) of sph, the published form of csph, and fdtd, as far as registered."""
    out = [("sph", {})] if "sph" in methods else []
    out += [(m, dict(o)) for m, o in PUBLISHED_FORMS.items() if m in methods]
    return out


def cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    """h/dx of the particle schemes and the domain half-width of every scheme, at table9's dx."""
    dxs, ratios, widths = ((0.24,), (1.2, 2.0), (10.0,)) if quick else ((0.12, 0.06), RATIOS,
                                                                         HALF_WIDTHS)
    particles = _schemes(methods)
    # fdtd, and its best forms as extra rows beside the published FDTD
    grids = [("fdtd", o) for o in forms_of("fdtd", published=False)] if "fdtd" in methods else []
    out = [gaussian_case(m, dx, h_ratio=q, **o) for dx in dxs for m, o in particles for q in ratios]
    for dx in dxs:
        for m, o in particles + grids:
            for w in widths:
                c = gaussian_case(m, dx, **o)
                out.append(CaseSpec(c.problem, c.method, c.disc, problem_params={"half_width": w}))
    return out


def sibling_rows(data: StudyData, name: str) -> pd.DataFrame | None:
    """The record rows of the study ``name`` beside this one, with their cases' problem
    parameters (None if it is not there)."""
    src = data.out.parent / name
    try:
        meta = json.loads((src / "meta.json").read_text())
    except (OSError, ValueError):
        return None
    store = CaseStore(src / meta["store"])
    return _with_params(load_rows(meta, store), store)


def _ratio(ours: float, published: float) -> float:
    return ours / published if published and math.isfinite(ours) else math.nan


def table9_side(t9: pd.DataFrame) -> pd.DataFrame:
    """Published Table 9 beside ours: one row per published cell x our scheme x norm (our
    value: the mean over seeds)."""
    rows = []
    r = by_scheme(t9)
    for p in pub.table9().itertuples():
        t, d = TIMES[p.time], p.perturbation_pct / 100
        for scheme in OURS_FOR[p.method]:
            sel = r[(r.method == scheme) & (np.isclose(r.t, t)) & (np.isclose(r.dx, p.dx))
                    & (np.isclose(r.delta, d))]
            for norm in NORMS:
                ours = float(sel[norm].mean()) if len(sel) else math.nan
                rows.append(dict(time=p.time, t=t, dx=p.dx, perturbation_pct=p.perturbation_pct,
                                 published_method=p.method, published=p.eps_pre, scheme=scheme,
                                 norm=norm, ours=ours, n_seeds=int(sel[norm].notna().sum()),
                                 ratio=_ratio(ours, p.eps_pre)))
    return pd.DataFrame(rows)


def _table9_md(side: pd.DataFrame) -> str:
    cols = [(dx, pct) for dx in (0.12, 0.06) for pct in (0, 5, 10)]
    header = ["scheme", "time"] + [f"dx {dx:g}, {layout_label(pct / 100)}" for dx, pct in cols]
    parts = []
    for norm in NORMS:
        s = side[side.norm == norm]
        lines = []
        for pm, schemes in OURS_FOR.items():
            for time in TIMES:
                cells = [f"published {pm}", time]
                for dx, pct in cols:
                    c = s[(s.published_method == pm) & (s.time == time) & (s.dx == dx)
                          & (s.perturbation_pct == pct)]
                    cells.append(fmt_e(c.published.iloc[0], 2) if len(c) else "n/a")
                lines.append(cells)
                for scheme in schemes:
                    cells = [scheme, time]
                    for dx, pct in cols:
                        c = s[(s.published_method == pm) & (s.scheme == scheme) & (s.time == time)
                              & (s.dx == dx) & (s.perturbation_pct == pct)]
                        cells.append(f"{fmt_e(c.ours.iloc[0], 2)} ({c.ratio.iloc[0]:.3g}x)"
                                     if len(c) and math.isfinite(c.ours.iloc[0]) else "n/a")
                    lines.append(cells)
        parts.append(f"### {norm}\n\n" + markdown(header, lines))
    return ("Ours (ratio ours / published) beside the published Table 9, in each norm; ours are "
            "the mean over seeds (5 on perturbed layouts). n/a: no published value (FDTD has no "
            "perturbed layout).\n\n" + "\n".join(parts))


def trend(side: pd.DataFrame) -> pd.DataFrame:
    """The perturbation trend: each layout's value over the regular one, per scheme x time x
    dx, published and ours (one norm suffices: every layout of a dx has the same N)."""
    s = side[side.norm == "eps_pre"]
    out = []
    keys = [("published " + pm, g.drop_duplicates(["time", "dx", "perturbation_pct"]), "published")
            for pm, g in s.groupby("published_method", sort=False)]
    keys += [(sc, g, "ours") for sc, g in s.groupby("scheme", sort=False)]
    for label, g, col in keys:
        for (time, dx), h in g.groupby(["time", "dx"], sort=False):
            v = h.set_index("perturbation_pct")[col]
            if 5 not in v.index:
                continue
            out.append(dict(source=label, time=time, dx=dx, over_regular_5=v[5] / v[0],
                            over_regular_10=v[10] / v[0]))
    return pd.DataFrame(out)


def taguchi_side(tg: pd.DataFrame) -> pd.DataFrame:
    """Published Table 4 beside our 27 runs, in each norm."""
    r = tg.sort_values("run", kind="stable").reset_index(drop=True)
    p = pub.taguchi_runs().set_index("run").eps_pre
    out = r[["run", "A", "B", "C", "dx", "h", "dt", *NORMS]].copy()
    out.insert(7, "published", [p[k] for k in out.run])
    for norm in NORMS:
        out[f"ratio_{norm}"] = out[norm] / out["published"]
    return out


def anova_side(tg_side: pd.DataFrame) -> pd.DataFrame:
    """The ANOVA of each of our norms (F share, p-value) beside the published Table 5."""
    p = pub.taguchi_anova().set_index("source")
    out = pd.DataFrame({"source": ["A", "B", "C", "AB", "AC", "BC"]})
    out["published_f_share_pct"] = [p.loc[s, "f_share_pct"] for s in out.source]
    out["published_F"] = [p.loc[s, "F"] for s in out.source]
    for norm in NORMS:
        tab = anova(tg_side[norm].to_numpy(), L27Design()).set_index("source")
        out[f"{norm}_f_share_pct"] = [tab.loc[s, "f_share_pct"] for s in out.source]
        out[f"{norm}_p_value"] = [tab.loc[s, "p_value"] for s in out.source]
    return out


def sweeps_side(rows: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """Each published sweep statement beside our range over the same parameter range."""
    out = []
    for h in pub.sweep_headlines().itertuples():
        r = rows.get(h.sweep)
        if r is None:
            continue
        r = r[r.method == "sph"]  # the published sweeps are of sph (rbffd sweeps C beside it)
        sel = r[(r[h.x] >= h.x_min - 1e-12) & (r[h.x] <= h.x_max + 1e-12) & (r.status == "done")]
        for norm in NORMS:
            v = sel[[h.x, norm]].dropna().sort_values(h.x)
            out.append(dict(sweep=h.sweep, x=h.x, x_min=h.x_min, x_max=h.x_max,
                            published_min=h.eps_min, published_max=h.eps_max,
                            published_argmin=h.argmin, norm=norm, n_runs=len(v),
                            ours_min=float(v[norm].min()), ours_max=float(v[norm].max()),
                            ours_argmin=float(v[h.x].iloc[int(np.argmin(v[norm].to_numpy()))]),
                            ours_loglog_slope=(loglog_slope(v[h.x], v[norm]) if h.x == "dx"
                                               else math.nan),
                            quote=h.quote))
    return pd.DataFrame(out)


def sensitivity(own: pd.DataFrame, t9: pd.DataFrame | None) -> pd.DataFrame:
    """Our regular-lattice Table 9 cells against h/dx and the domain half-width, each norm, with
    the ratio to the published value (table9's records give h/dx 1.44, half-width 16 m)."""
    parts = [by_scheme(own)]
    if t9 is not None:
        base = by_scheme(t9)
        keep = base.method.isin(["sph", "cspm"]) | np.array([is_grid(x) for x in base.itertuples()],
                                                            bool)
        parts.append(base[(base.delta == 0) & keep])
    r = pd.concat(parts, ignore_index=True)
    r["half_width"] = [_half_width(x) for x in r.case_params]
    pt = pub.table9()
    pt = pt[pt.perturbation_pct == 0]
    out = []
    for x in r.itertuples():
        time = next((k for k, v in TIMES.items() if abs(v - x.t) < 1e-9), None)
        pm = "fdtd" if is_grid(x) else "sph_corrective"
        p = pt[(pt.method == pm) & (pt.time == time) & np.isclose(pt.dx, x.dx)]
        for norm in NORMS:
            v = getattr(x, norm)
            out.append(dict(scheme=x.method, time=time, dx=x.dx,
                            h_ratio=math.nan if is_grid(x) else x.h_ratio,
                            half_width=x.half_width, norm=norm, ours=v,
                            published=p.eps_pre.iloc[0] if len(p) else math.nan,
                            ratio=_ratio(v, p.eps_pre.iloc[0]) if len(p) else math.nan))
    out = pd.DataFrame(out)
    return out.sort_values(["norm", "scheme", "time", "dx", "half_width", "h_ratio"],
                           kind="stable").reset_index(drop=True)


def _half_width(params: str) -> float:
    return float(json.loads(params).get("half_width", DEFAULT_HALF_WIDTH))


def _with_params(rows: pd.DataFrame, store: CaseStore) -> pd.DataFrame:
    """The rows with their cases' problem parameters (``case_params``, JSON)."""
    params = {}
    for key in pd.unique(rows["case"]):
        rec = store.load(key)
        params[key] = json.dumps(rec["spec"].get("problem_params", {}), sort_keys=True)
    rows = rows.copy()
    rows["case_params"] = [params[k] for k in rows["case"]]
    return rows


def _sensitivity_md(s: pd.DataFrame) -> str:
    lines = []
    for (norm, scheme, time, dx), g in s.groupby(["norm", "scheme", "time", "dx"], sort=False):
        by_q = g[np.isclose(g.half_width, DEFAULT_HALF_WIDTH)].dropna(subset=["h_ratio"])
        by_w = g[g.h_ratio.isna() | np.isclose(g.h_ratio, DEFAULT_RATIO)]
        q = ", ".join(f"{x.h_ratio:g}: {x.ratio:.3g}x" for x in by_q.itertuples())
        w = ", ".join(f"{x.half_width:g} m: {x.ratio:.3g}x" for x in by_w.itertuples())
        lines.append([norm, scheme, time, f"{dx:g}", q or "n/a", w])
    return ("Ratio ours / published on the regular lattice against the two published parameters "
            "that were not recoverable: h/dx (half-width 16 m) and the domain's half-width "
            f"(h/dx {DEFAULT_RATIO:g}); ours are h/dx {DEFAULT_RATIO:g}, 16 m. At t1 = 0.04 s the "
            "pulse's front (c0 t + 3b = 15.1 m) has crossed the edges of the smaller domains, "
            "whose reflections then count in every norm.\n\n"
            + markdown(["norm", "scheme", "time", "dx", "ratio by h/dx", "ratio by half-width"],
                       lines))


def fdtd_agreement(side: pd.DataFrame) -> pd.DataFrame:
    """Per norm, the FDTD ratios ours / published over Table 9's cells, and whether every cell
    is within 1.5x; the same for each particle scheme."""
    out = []
    for (norm, scheme), g in side.groupby(["norm", "scheme"], sort=False):
        rr = g.ratio.dropna()
        out.append(dict(norm=norm, scheme=scheme, n_cells=len(rr), ratio_min=rr.min(),
                        ratio_max=rr.max(), within_1_5=bool(len(rr) and (rr.max() <= 1.5)
                                                            and (rr.min() >= 1 / 1.5))))
    return pd.DataFrame(out)


def report(data: StudyData) -> list[str]:
    files, notes = [], []
    own = _with_params(data.rows, data.store)
    sib = {name: sibling_rows(data, name) for name in READS}
    missing = [n for n, r in sib.items() if r is None]
    if missing:
        notes.append(f"Not compared (no committed study beside this one): {', '.join(missing)}.")
    t9, tg = sib["table9"], sib["taguchi"]
    lines = []
    if t9 is not None:
        side = table9_side(t9)
        files += write_table(data.out, "table9", side, _table9_md(side),
                             "Table 9: published and ours")
        tr = trend(side)
        md = markdown(["source", "time", "dx", "5% / regular", "10% / regular"],
                      [[x.source, x.time, f"{x.dx:g}", f"{x.over_regular_5:.3f}",
                        f"{x.over_regular_10:.3f}"] for x in tr.itertuples()])
        files += write_table(data.out, "trend", tr, md + "\nThe same in every norm (the "
                             "layouts of a dx have the same N).\n",
                             "Table 9: the perturbation trend, published and ours")
        agree = fdtd_agreement(side)
        files += write_table(data.out, "agreement", agree, markdown(
            ["norm", "scheme", "cells", "ratio min", "ratio max", "all within 1.5x"],
            [[x.norm, x.scheme, x.n_cells, f"{x.ratio_min:.3g}", f"{x.ratio_max:.3g}",
              "yes" if x.within_1_5 else "no"] for x in agree.itertuples()]),
            "Table 9: ratio ours / published over the cells, per norm and scheme")
        for x in agree[agree.scheme == "fdtd"].itertuples():
            lines.append(f"- FDTD, {x.norm}: ours / published {x.ratio_min:.3g}-"
                         f"{x.ratio_max:.3g}x over {x.n_cells} cells"
                         f"{' (all within 1.5x)' if x.within_1_5 else ''}.")
    if tg is not None and len(tg) == 27 and tg[list(NORMS)].notna().all().all():
        ts = taguchi_side(tg)
        md = markdown(["run", "A", "B", "C", "published", *NORMS, *(f"ratio {n}" for n in NORMS)],
                      [[x.run, x.A + 1, x.B + 1, x.C + 1, fmt_e(x.published, 3),
                        *(fmt_e(getattr(x, n), 3) for n in NORMS),
                        *(f"{getattr(x, 'ratio_' + n):.3g}" for n in NORMS)]
                       for x in ts.itertuples()])
        files += write_table(data.out, "taguchi", ts, md, "Taguchi L27: published Table 4 and ours")
        an = anova_side(ts)
        sig = lambda p: "*" if p < anova_table.ALPHA else ""  # noqa: E731
        md = markdown(["source", "published F share %"] + [f"{n} F share % (p)" for n in NORMS],
                      [[x.source, f"{x.published_f_share_pct:.2f}"]
                       + [f"{getattr(x, n + '_f_share_pct'):.2f} ({getattr(x, n + '_p_value'):.2g})"
                          f"{sig(getattr(x, n + '_p_value'))}" for n in NORMS]
                       for x in an.itertuples()])
        files += write_table(data.out, "anova", an, md + "\n*: significant at the 5 % level. "
                             "F share: 100 F / sum F over the six sources, the published "
                             "tables' percent contribution [E27].\n",
                             "Taguchi ANOVA: published Table 5 and ours, per norm")
    elif tg is not None:
        notes.append("Taguchi: not all 27 runs have finite errors; no ANOVA side by side.")
    sw = sweeps_side({k: v for k, v in sib.items() if k.startswith("sweep-") and v is not None})
    if len(sw):
        md = markdown(["sweep", "range", "published", "norm", "ours min-max", "ours argmin",
                       "ours log-log slope"],
                      [[x.sweep, f"{x.x} {x.x_min:g}-{x.x_max:g}",
                        x.quote, x.norm, f"{fmt_e(x.ours_min, 2)} - {fmt_e(x.ours_max, 2)}",
                        f"{x.ours_argmin:g}", "" if math.isnan(x.ours_loglog_slope)
                        else f"{x.ours_loglog_slope:.2f}"] for x in sw.itertuples()])
        files += write_table(data.out, "sweeps", sw, md, "Sweeps: the published statements and "
                             "ours over the same ranges")
    sens = sensitivity(own, t9)
    files += write_table(data.out, "sensitivity", sens, _sensitivity_md(sens),
                         "Table 9 against the unknown published parameters")
    atomic_write_text(data.out / "summary.md", "# The published study side by side\n\n"
                      + "\n".join(lines + notes) + "\n")
    return files + ["summary.md"]


STUDY = Study("published", "the published tables beside ours in each candidate norm, with the "
              "sensitivity to the unknown published parameters", cases, report, reads=READS)

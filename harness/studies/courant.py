"""courant: each scheme's best-practice Courant number per problem family (docs/usage.md).

Every method x scheme (its default and best forms) x wall treatment or media form x layout
(regular, perturbed with seed 0: 5 % and 10 % on the Gaussian, 10 % elsewhere; fitted beside
walls) runs at two dx levels over a
grid of Courant numbers on each family's problem. A scheme's best-practice C on a family is
the largest C, to two digits, at which every one of its cases is stable to the problem's last
output time and its error there is at most 1 % above the case's error at the smallest C the
suite runs (:data:`C_REF`); a larger C that is more accurate (Yee) qualifies. Between the
last grid C that qualifies and the next, stable one that does not, the largest ratio of the
cases is interpolated linearly to 1.01 (rounded down to 0.01); a divergence ends the search
at the last stable grid C. Each method declares the values in ``best_cfl.json`` beside its
module; the study also runs the declared C and reports whether it qualifies.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from methods import get_method, resolve_discretisation
from problems import get_problem

from ..output import style
from ..output.tables import fmt_e, markdown, write_table
from ..study.spec import CaseSpec, Study, StudyData
from .common import (by_scheme, forms_of, layout_name, line_styles, media_choices, runs_problem,
                     wall_layouts)

#: family -> (problem, parameters): the problem each family's Courant numbers are measured on
FAMILIES = {"free": ("gaussian", {}), "rigid": ("wall", {"theta": 30.0}),
            "media": ("interface", {"contrast": "moderate", "phi": 0.0}),
            "media-stiff": ("interface", {"contrast": "air-water", "phi": 0.0})}
#: two levels per cost family: the particles' cheap half of their studies' range, the grids'
#: levels where fourth-order FDTD meets the verdict's targets (its space error falls faster
#: than its time error, so a finer level would be stricter)
LEVELS = {"particle": (0.24, 0.12), "grid": (0.12, 0.06)}
#: the perturbed layouts (seed 0): both on the Gaussian, only the stronger one elsewhere (cut
#: for the 2-core budget; the 5 % layout is not measured there)
DELTAS = {"free": (0.05, 0.10)}
OTHER_DELTAS = (0.10,)
#: the smallest Courant number the suite runs (the published protocol's), the error reference
C_REF = 0.1
#: the grid of C: every 0.1 to 0.5, then every 0.2 (cut for the 2-core budget; the
#: interpolation between grid points is conservative where the error grows convexly in C)
C_GRID = (0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 0.9)
#: the largest C tried for a method without a hard limit
C_MAX = 1.0
#: a case qualifies while its error is at most this times its error at C_REF
RATIO = 1.01
QUICK = dict(families=("free",), levels={"particle": (0.48,), "grid": (0.24,)},
             deltas=(0.10,), cs=(0.1, 0.5))


def floor2(c: float) -> float:
    """c rounded down to two decimals (a bound, never above c)."""
    return math.floor(c * 100 + 1e-9) / 100


def c_grid(method: str, problem, options: dict, quick: bool,
           declared: float | None) -> list[tuple[float, bool]]:
    """(C, on the grid): :data:`C_GRID` up to the scheme's hard limit (rounded down to 0.01;
    also run) or C_MAX, and its declared best-practice C (off the grid unless on it: the
    measurement never reads the declaration, which only gets verified)."""
    cls = get_method(method)
    disc = resolve_discretisation(problem, method=cls, dx=0.1, cfl=C_REF, **options)
    limit = cls.cfl_limit(disc)
    top = C_MAX if limit is None else floor2(limit)
    cs = {round(float(c), 2) for c in (*(QUICK["cs"] if quick else C_GRID), top)
          if c <= top + 1e-12}
    extra = {round(float(declared), 2)} - cs if declared is not None and declared <= top else set()
    return [(c, c in cs) for c in sorted(cs | extra)]


def _variants(method: str, family: str, problem) -> list[tuple[str, dict]]:
    """(tag, options) of the family's choice a method makes: its wall treatments beside
    walls, its media forms across media, else its defaults."""
    cls = get_method(method)
    if family == "rigid" and hasattr(cls, "wall_option"):
        option, choices = cls.wall_option
        return [(c, {option: c}) for c in choices]
    if family.startswith("media"):
        option, choices = media_choices(method)
        return [(c, {option: c} if option else {}) for c in choices]
    return [("", {})]


def cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    q = QUICK if quick else dict(families=tuple(FAMILIES), levels=LEVELS, deltas=None)
    out = []
    for family in q["families"]:
        name, params = FAMILIES[family]
        pb = get_problem(name, **params)
        for m in methods:
            cls = get_method(m)
            for form in forms_of(m, published=False):
                for tag, opt in _variants(m, family, pb):
                    opts = {**form, **opt}
                    if not runs_problem(m, pb, **opts):
                        continue
                    deltas = q["deltas"] or DELTAS.get(family, OTHER_DELTAS)
                    lays = (wall_layouts(m, (0,), deltas) if family == "rigid" else
                            [("regular", 0.0, 0)] + ([("perturbed", d, 0) for d in deltas]
                                                     if "perturbed" in cls.layouts else []))
                    declared = cls.best_cfl(pb, resolve_discretisation(
                        pb, method=cls, dx=0.1, cfl=C_REF, **opts))
                    for c, on_grid in c_grid(m, pb, opts, quick, declared):
                        for dx in q["levels"][cls.family]:
                            for lay, d, s in lays:
                                out.append(CaseSpec(name, m, {
                                    "dx": dx, "layout": lay, "delta": d, "seed": s, "cfl": c,
                                    **opts}, problem_params=params,
                                    tags={"family": family, "variant": tag,
                                          "declared": declared, "on_grid": on_grid}))
    return out


def series(rows: pd.DataFrame) -> pd.DataFrame:
    """The last output time of each case, with its scheme, its error (eps_pre) and the ratio
    to the same series' error at C_REF (series: family, scheme, variant, layout, dx)."""
    r = by_scheme(rows)
    r = r[r.t == r.groupby("case").t.transform("max")].copy()
    r["variant"] = r.variant.fillna("").astype(str)
    r["cfl"] = r.cfl.round(2)
    r["stable"] = (r.status == "done") & np.isfinite(r.eps_pre)
    r["layout_label"] = [layout_name(lay, d) for lay, d in zip(r.layout, r.delta)]
    ref = r[(r.cfl == C_REF) & r.stable].set_index(SERIES).eps_pre
    r["ratio"] = [e / ref.get(tuple(k), math.nan) for e, k in zip(r.eps_pre, r[SERIES].values)]
    return r.sort_values(SERIES + ["cfl"]).reset_index(drop=True)


#: what tells a scheme's series apart
SERIES = ["family", "method", "variant", "layout_label", "dx"]


def best_c(g: pd.DataFrame) -> dict:
    """The best-practice C of one scheme on one family from its series ``g`` (module doc):
    ``c_stable``, the largest grid C with every series stable up to it; ``c_best``; ``found``,
    how. A series unstable even at C_REF has no reference: it is left out and counted."""
    g = g[g.on_grid.astype(bool)]
    ref_ok = g[g.cfl == C_REF].set_index(SERIES[2:]).stable
    keep = [bool(ref_ok.get(tuple(k), False)) for k in g[SERIES[2:]].values]
    dead = int((~ref_ok).sum())
    by_c = (g[keep].groupby("cfl").agg(stable=("stable", "all"), ratio=("ratio", "max"))
            .sort_index())
    unstable = by_c.index[~by_c.stable.to_numpy(bool)]
    below = by_c.index[by_c.index < (unstable.min() if len(unstable) else math.inf)]
    c_stable = float(below.max()) if len(below) else math.nan
    c_best = math.nan
    found, last = "no series stable at C 0.1", None
    for c, x in by_c.iterrows():
        if not x.stable:
            found = f"diverges at C {c:g}"
            break
        if x.ratio > RATIO:
            c0, r0 = last  # C_REF's ratio is 1, so a C above the 1 % has one before it
            c_best = floor2(c0 + (RATIO - r0) / (x.ratio - r0) * (c - c0))
            found = f"1 % between C {c0:g} and {c:g}"
            break
        last, c_best, found = (c, x.ratio), c, "every C tried qualifies"
    return {"c_stable": c_stable, "c_best": c_best, "found": found,
            "n_series": int(sum(keep) and g[keep].groupby(SERIES[2:]).ngroups),
            "n_unstable_at_ref": dead}


def best_table(r: pd.DataFrame) -> pd.DataFrame:
    """Per family x scheme: :func:`best_c`, the declared C (the cases' ``declared`` tag) and
    whether every case at it qualifies (stable, ratio <= RATIO)."""
    out = []
    for (family, scheme), g in r.groupby(["family", "method"], sort=False):
        dec = pd.to_numeric(g.get("declared"), errors="coerce").dropna()
        dec = float(dec.iloc[0]) if len(dec) else math.nan
        at = g[np.isclose(g.cfl, dec)] if math.isfinite(dec) else g.iloc[:0]
        live = set(map(tuple, g[(g.cfl == C_REF) & g.stable][SERIES[2:]].values))
        at = at[[tuple(k) in live for k in at[SERIES[2:]].values]]  # as best_c: live series
        out.append({"family": family, "scheme": scheme, **best_c(g), "declared": dec,
                    "declared_qualifies": (bool(at.stable.all() and (at.ratio <= RATIO).all())
                                           if len(at) else None),
                    "declared_max_ratio": float(at.ratio.max()) if len(at) else math.nan})
    return pd.DataFrame(out)


def figure(r: pd.DataFrame, best: pd.DataFrame, out) -> list:
    """One panel per family: each scheme's largest error ratio against C (x: a divergence),
    the 1 % line and the scheme's best-practice C (dotted)."""
    plt = style.pyplot()
    fams = list(dict.fromkeys(r.family))
    fig, axes = plt.subplots(1, len(fams), figsize=(4.2 * len(fams), 3.8), squeeze=False,
                             constrained_layout=True)
    for ax, fam in zip(axes[0], fams):
        for scheme, g in r[r.family == fam].groupby("method", sort=False):
            m = g.groupby("cfl").agg(ratio=("ratio", "max"), stable=("stable", "all"))
            st = line_styles(scheme)
            ok = m.stable.to_numpy()
            ax.plot(m.index[ok], m.ratio[ok], label=scheme, ms=3, **st)
            if (~ok).any():
                ax.plot(m.index[~ok], np.full((~ok).sum(), 1.5), "x", color=st.get("color"))
            b = best[(best.family == fam) & (best.scheme == scheme)].c_best
            if len(b) and math.isfinite(b.iloc[0]):
                ax.axvline(b.iloc[0], color=st.get("color"), lw=0.6, ls=":")
        ax.axhline(RATIO, color="k", lw=0.7, ls="--")
        ax.set_yscale("log")
        ax.set_xlabel("Courant number C")
        ax.set_title(f"{fam}: {FAMILIES[fam][0]} {FAMILIES[fam][1] or ''}", fontsize=8)
    axes[0, 0].set_ylabel("largest error / error at C 0.1 (x: diverged)")
    axes[0, -1].legend(fontsize=7)
    return style.save(fig, out / "courant_ratio")


def report(data: StudyData) -> list[str]:
    r = series(data.rows)
    cols = SERIES + ["cfl", "status", "eps_pre", "ratio"]
    files = write_table(data.out, "courant", r[cols], markdown(
        ["family", "scheme", "variant", "layout", "dx", "C", "status", "eps_pre", "ratio"],
        [[x.family, x.method, x.variant, x.layout_label, f"{x.dx:g}", f"{x.cfl:g}", x.status,
          fmt_e(x.eps_pre, 4), "" if pd.isna(x.ratio) else f"{x.ratio:.4f}"]
         for x in r.itertuples()]), "every case at its last output time")
    best = best_table(r)
    files += write_table(data.out, "best", best, markdown(
        ["family", "scheme", "largest stable C", "best-practice C", "found", "series",
         "unstable at C 0.1", "declared", "declared qualifies (largest ratio)"],
        [[x.family, x.scheme, f"{x.c_stable:g}", f"{x.c_best:g}", x.found, x.n_series,
          x.n_unstable_at_ref, "" if pd.isna(x.declared) else f"{x.declared:g}",
          "" if x.declared_qualifies is None else
          f"{'yes' if x.declared_qualifies else 'no'} ({x.declared_max_ratio:.4f})"]
         for x in best.itertuples()]), "best-practice Courant numbers")
    return files + [p.name for p in figure(r, best, data.out)]


STUDY = Study("courant", "each scheme's best-practice Courant number per problem family: every "
              "method x form x layout at two levels over a grid of C", cases, report)

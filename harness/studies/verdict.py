"""The verdict, best against best: per problem, each method family's cheapest variant to reach
each accuracy target, from the committed studies' rows (``harness verdict``; docs/usage.md).

A family is a registered method (sph, csph, fdtd, rbffd); its variants are its schemes (e.g.
fdtd4), wall treatments or media forms and layouts. At each target a family's best variant is
the one whose solver seconds to reach it (:func:`.common.seconds_to_reach`: log-log between
the bracketing levels, never extrapolated) are least; the winner is the cheapest family and
its factor the next family's seconds over its own. A family that reaches the target at none
of its levels gets the level it would need, extrapolated from its most accurate variant's
observed order (marked so).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from methods import get_method

from ..analysis.fits import loglog_slope
from ..output import style
from ..output.tables import markdown, write_table
from .common import by_scheme, layout_name, line_styles, seconds_to_reach, solver_seconds

#: the field problems' targets of eps_rel, and the cylinders' of the probe error (peak units)
FIELD_TARGETS = (0.1, 0.03, 0.01, 0.003)
PROBE_TARGETS = (1e-2, 3e-3, 1e-3)


@dataclass(frozen=True)
class Entry:
    """One problem of the verdict: the study whose rows hold it, the rows' filter, the error
    measure and its targets, and the columns (besides scheme and layout) naming a variant."""

    label: str
    study: str
    where: dict = field(default_factory=dict)
    metric: str = "eps_rel"
    targets: tuple[float, ...] = FIELD_TARGETS
    variant: tuple[str, ...] = ()


ENTRIES = (
    Entry("gaussian", "cputime"),
    Entry("wall 30 deg", "wall", {"block": "dx", "theta": 30.0}, variant=("treatment",)),
    Entry("cylinder", "cylinder", {"block": "dx"}, "probe_rms", PROBE_TARGETS, ("treatment",)),
    Entry("fluid-cylinder", "fluid-cylinder", {"block": "dx"}, "probe_rms", PROBE_TARGETS,
          ("treatment",)),
    Entry("media moderate aligned", "media",
          {"block": "dx", "contrast": "moderate", "phi": 0.0, "incidence": 0.0},
          variant=("form",)),
    Entry("media moderate 30 deg", "media",
          {"block": "dx", "contrast": "moderate", "phi": 30.0, "incidence": 0.0},
          variant=("form",)),
    Entry("media air-water", "media",
          {"block": "dx", "contrast": "air-water", "phi": 0.0, "incidence": 0.0},
          variant=("form",)),
)


def levels(rows: pd.DataFrame, e: Entry) -> pd.DataFrame:
    """One row per family x variant x dx at the entry's last output time: the error measure
    and solver seconds, means over seeds (NaN where a seed diverged or failed)."""
    r = rows
    for k, v in e.where.items():
        if k not in r:
            raise ValueError(f"{e.study}: its rows have no column {k!r} (entry {e.label!r})")
        r = r[r[k] == v]
    if e.metric not in r:
        raise ValueError(f"{e.study}: its rows have no {e.metric!r}; regenerate them with "
                         f"harness report results/{e.study}")
    r = r[r.t == r.t.max()]
    r = by_scheme(r).rename(columns={"method": "scheme", "method_class": "family"})
    grid = {m for m in r.family.unique() if get_method(m).family == "grid"}
    r["layout_label"] = [layout_name(lay, d, fam in grid)
                         for lay, d, fam in zip(r.layout, r.delta, r.family)]
    r["seconds"] = solver_seconds(r)
    r["err"] = r[e.metric].where(r.status == "done")
    keys = ["family", "scheme", *e.variant, "layout_label", "dx"]
    g = r.groupby(keys, dropna=False, sort=False).agg(
        err=("err", lambda s: s.mean(skipna=False)), seconds=("seconds", "mean"),
        n_points=("n_points", "mean"), cfl=("cfl", "first")).reset_index()
    g["variant"] = [" ".join(str(x) for x in t if str(x) not in ("", "nan"))
                    for t in zip(g.scheme, *(g[c] for c in e.variant), g.layout_label)]
    return g


def _extrapolated_dx(g: pd.DataFrame, target: float) -> tuple[float, str, float]:
    """(dx, variant, order): the level a family would need for ``target``, from the variant
    most accurate at its finest level and its order over its levels (NaN if under two)."""
    fine = g.dropna(subset=["err"]).sort_values("dx")
    if fine.empty:
        return math.nan, "", math.nan
    best = fine.groupby("variant").apply(lambda v: v.sort_values("dx").err.iloc[0],
                                         include_groups=False).idxmin()
    v = fine[fine.variant == best].sort_values("dx")
    if len(v) < 2:
        return math.nan, best, math.nan
    p = loglog_slope(v.dx.to_numpy(), v.err.to_numpy())
    if not p > 0:
        return math.nan, best, p
    return float(v.dx.iloc[0] * (target / v.err.iloc[0]) ** (1.0 / p)), best, p


def verdict(rows: pd.DataFrame, e: Entry) -> pd.DataFrame:
    """Per target x family: the best variant and its seconds (or the extrapolated level), the
    winner and its factor over the next family."""
    g = levels(rows, e)
    out = []
    for tgt in e.targets:
        key = f"wall_s_to_{tgt:g}"
        fams = []
        for fam, gf in g.groupby("family", sort=False):
            costs = []
            for var, gv in gf.groupby("variant", sort=False):
                s = seconds_to_reach(gv.rename(columns={"err": "e", "seconds": "wall_s"}),
                                     "e", [tgt])
                if math.isfinite(s[key]):
                    costs.append((s[key], var, s[f"bound_{tgt:g}"], gv.cfl.iloc[0]))
            row = {"problem": e.label, "metric": e.metric, "target": tgt, "family": fam}
            if costs:
                sec, var, bound, cfl = min(costs)
                row.update(seconds=sec, variant=var, upper_bound=bound, cfl=cfl, reached=True,
                           extrapolated_dx=math.nan, order=math.nan)
            else:
                dx, var, p = _extrapolated_dx(gf, tgt)
                row.update(seconds=math.nan, variant=var, upper_bound=False, cfl=math.nan,
                           reached=False, extrapolated_dx=dx, order=p)
            fams.append(row)
        reached = sorted((r for r in fams if r["reached"]), key=lambda r: r["seconds"])
        for r in fams:
            win = r["family"] == (reached[0]["family"] if reached else None)
            r["winner"] = reached[0]["family"] if reached else ""
            r["runner_up"] = reached[1]["family"] if win and len(reached) > 1 else ""
            r["factor"] = (reached[1]["seconds"] / reached[0]["seconds"]
                           if win and len(reached) > 1 else math.nan)
        out += fams
    return pd.DataFrame(out)


def load(results: Path, e: Entry) -> pd.DataFrame:
    path = Path(results) / e.study / "runs.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run harness study {e.study} (or harness "
                                f"report {path.parent})")
    return pd.read_csv(path, low_memory=False)


def one_line(v: pd.DataFrame) -> str:
    """The verdict on one problem in a line: per target, the winner, its seconds and its
    factor over the next family (or who reaches it alone, or nobody)."""
    parts = []
    for tgt, g in v.groupby("target", sort=False):
        w = g[g.family == g.winner]
        if w.empty:
            parts.append(f"{tgt:g}: no family")
            continue
        w = w.iloc[0]
        lead = f"{tgt:g}: {w.variant} {_sec(w)}"
        # an upper bound on the winner's seconds makes its factor a lower bound
        at_least = "at least " if w.upper_bound else ""
        parts.append(lead + (f", {at_least}{w.factor:.3g}x cheaper than {w.runner_up}"
                             if math.isfinite(w.factor) else ", the only family to reach it"))
    return "; ".join(parts)


def _sec(r) -> str:
    return ("<= " if r.upper_bound else "") + f"{r.seconds:.3g} s"


def table_md(v: pd.DataFrame) -> str:
    rows = []
    for x in v.itertuples():
        if x.reached:
            cell = _sec(x)
        elif math.isfinite(x.extrapolated_dx):
            cell = f"not reached (needs dx ~ {x.extrapolated_dx:.3g}, extrapolated at order {x.order:.2f})"
        else:
            cell = "not reached"
        rows.append([x.problem, x.metric, f"{x.target:g}", x.family, x.variant or "-", cell,
                     "" if pd.isna(x.cfl) else f"{x.cfl:.3g}",
                     "**winner**" + (f" ({x.factor:.3g}x)" if math.isfinite(x.factor) else "")
                     if x.family == x.winner else ""])
    return markdown(["problem", "measure", "target", "family", "best variant", "solver seconds",
                     "C", "verdict"], rows)


def figure(curves: dict[str, pd.DataFrame], entries, path: Path) -> list[Path]:
    """Small multiples: one accuracy-cost panel per problem, one curve per family (the lower
    envelope of its variants' levels), the targets dashed."""
    plt = style.pyplot()
    n = len(entries)
    cols = min(4, n)
    nrow = math.ceil(n / cols)
    fig, axes = plt.subplots(nrow, cols, figsize=(3.6 * cols, 3.2 * nrow), squeeze=False,
                             constrained_layout=True)
    for ax, e in zip(axes.ravel(), entries):
        g = curves[e.label].dropna(subset=["err"])
        for fam, gf in g.groupby("family", sort=False):
            front = pareto(gf)
            ax.plot(front.seconds, front.err, label=fam, ms=3, **line_styles(fam))
        for tgt in e.targets:
            ax.axhline(tgt, color="0.5", lw=0.6, ls="--")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(e.label, fontsize=9)
        ax.set_xlabel("solver seconds")
        ax.set_ylabel(e.metric)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    axes[0, 0].legend(fontsize=7)
    return style.save(fig, path, ("png", "svg"))


def pareto(g: pd.DataFrame) -> pd.DataFrame:
    """The points of g (seconds, err) no other point beats on both: a family at its best."""
    g = g.sort_values(["seconds", "err"])
    keep, best = [], math.inf
    for i, x in zip(g.index, g.err):
        if x < best:
            keep.append(i)
            best = x
    return g.loc[keep]


def write_verdict(results: Path, out: Path, entries=ENTRIES) -> list[str]:
    """verdict.csv/.md and verdict.png/.svg from the committed studies under ``results``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tables, curves, lines = [], {}, []
    for e in entries:
        rows = load(results, e)
        v = verdict(rows, e)
        tables.append(v)
        curves[e.label] = levels(rows, e)
        lines.append([e.label, e.metric, one_line(v)])
    v = pd.concat(tables, ignore_index=True)
    md = ("## The verdict per problem\n\n" + markdown(["problem", "measure", "verdict"], lines)
          + "\n\n## Every family at every target\n\n" + table_md(v))
    files = write_table(out, "verdict", v, md)
    return files + [p.name for p in figure(curves, entries, out / "verdict")]


__all__ = [
    "ENTRIES",
    "FIELD_TARGETS",
    "PROBE_TARGETS",
    "Entry",
    "levels",
    "one_line",
    "pareto",
    "verdict",
    "write_verdict",
]

"""cylinder: the CAA workshop's pulse scattered by a rigid cylinder [E38]-[E44]: every method x
wall treatment x layout at D/10, D/20, D/40 (grids two levels finer, cheap), the probe histories
against the exact ones, observed orders, the accuracy-cost plane (docs/usage.md).

Each method declares how it realises walls (``wall_option``) and its layouts; the study
iterates them. Each scheme runs at its declared best-practice Courant number for the
problem's family (``Method.best_cfl``, measured by the courant study; :data:`CFL` where it
declares none); a check block reruns the D/20 cases at C 0.1 to show what that choice costs
in accuracy.
The same study of another cylinder problem (the penetrable one: :mod:`.fluid_cylinder`) is a
:class:`Setup` naming its problem and the method option it iterates.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from methods import get_method
from problems import get_problem

from ..analysis.fits import loglog_slope
from ..output import style
from ..output.tables import fmt_e, layout_label, markdown, write_table
from ..study.spec import CaseSpec, Study, StudyData
from .common import (by_scheme, cost_cell, dash, draw_scored, form_levels, forms_of,
                     line_styles, media_choices, practice_cfl, runs_problem, seconds_to_reach,
                     solver_seconds, wall_label, wall_layouts)

LEVELS = {"particle": (0.1, 0.05, 0.025), "grid": (0.1, 0.05, 0.025, 0.0125, 0.00625)}
FIGURE_DX = 0.05  # D/20: the workshop figure and the maps
SEEDS = (0, 1, 2)
DELTAS = (0.05, 0.10)
#: each family's Courant number for a scheme that declares no best practice and no
#: ``default_cfl`` of its own; the check block measures the difference at C 0.1
CFL = {"particle": 0.3, "grid": 0.5}
CHECK_CFL = 0.1
QUICK = dict(levels={"particle": (0.2, 0.14), "grid": (0.2, 0.14, 0.1)}, figure_dx=0.14,
             seeds=(0,), deltas=(0.10,))
TARGETS = (1e-2, 3e-3, 1e-3)
METRIC = "probe_rms"
#: the exact histories' table: c0 t = 6, 6.5, ..., 10
TABLE_TAUS = tuple(6.0 + 0.5 * k for k in range(9))


@dataclass(frozen=True)
class Setup:
    """What a cylinder study runs: its problem, the method option whose choices it iterates
    (``wall_option`` or ``media_option``: the option's name and choices), its levels, seeds
    and perturbations, the check block's Courant number (None: no check block), and how its
    tables and figures are named."""

    problem: str = "cylinder"
    option: str = "wall_option"
    title: str = "cylinder"
    what: str = "treatment"
    exact_eqs: str = "[E38]-[E40]"
    levels: dict = field(default_factory=lambda: LEVELS)
    seeds: tuple = SEEDS
    deltas: tuple = DELTAS
    check_cfl: float | None = CHECK_CFL
    #: labels with these words draw dashed in the probe figure
    dashed: tuple = ("mirror", "staircase")
    #: option sets run beside each method's own forms: rbffd's degree 2 shows what its
    #: order buys at a curved wall
    extra_forms: dict = field(default_factory=lambda: {"rbffd": ({"degree": 2},)})
    #: levels beyond the family's for a method's default form on its unperturbed layouts
    #: (what fits the budget: rbffd at D/80, where its probe error crosses 1e-3)
    fine: dict = field(default_factory=lambda: {"rbffd": (0.0125,)})
    #: the probe whose error is split at the scattered wave's arrival (None: no split; a
    #: penetrable cylinder's transmitted wave has no such clean arrival)
    split_probe: str | None = "A"

    def choices(self, method: str) -> tuple[str | None, tuple] | None:
        """The method's option and the choices the study iterates, None if it has no place in
        the study (its check refuses the problem): beside walls its ``wall_option``; across
        media its ``media_option``, or one run without an option if it runs the problem's
        media all the same (FDTD's per-cell media)."""
        problem = get_problem(self.problem)
        if self.option == "wall_option":
            choice = getattr(get_method(method), "wall_option", None)
            if choice is None:
                return None
            # the treatments the method's check accepts here (not rbffd's mirror images of a
            # curved wall)
            ok = tuple(t for t in choice[1] if runs_problem(method, problem, **{choice[0]: t}))
            return (choice[0], ok) if ok else None
        if not runs_problem(method, problem):
            return None  # e.g. material regions beside walls
        return media_choices(method)

    def layouts(self, method: str, seeds, deltas) -> list[tuple[str, float, int]]:
        """Beside walls the wall layouts (cut, perturbed, fitted); without walls regular and
        perturbed."""
        if self.option == "wall_option":
            return wall_layouts(method, seeds, deltas)
        out = [("regular", 0.0, 0)]
        if "perturbed" in get_method(method).layouts:
            out += [("perturbed", d, s) for d in deltas for s in seeds]
        return out

    def label(self, row) -> str:
        if self.option == "wall_option":
            return wall_label(row)
        if row.treatment == "yee":
            return f"{row.method}, grid"
        return f"{row.method} {row.treatment}, {layout_label(row.delta)}"


RIGID = Setup()


def cases(quick: bool, methods: tuple[str, ...], setup: Setup = RIGID) -> list[CaseSpec]:
    """Every method x treatment x layout at each level of its family, to the last output
    time; the D/20 regular and fitted cases to every output time, keeping p' maps; a check
    block at C 0.1."""
    q = QUICK if quick else dict(levels=setup.levels, figure_dx=FIGURE_DX, seeds=setup.seeds,
                                 deltas=setup.deltas)
    # the maps need every output time; the other cases only the last (each time's exact
    # field costs a spectrum of tens of seconds per process: --quick maps the last time only)
    problem = get_problem(setup.problem)
    every = problem.output_times
    if quick:
        every = every[-1:]
    out = []
    for m in methods:
        cls = get_method(m)
        choices = setup.choices(m)
        if choices is None:
            continue  # a method without walls (media) has no place in this study
        option, treatments = choices
        # the extra forms (rbffd degree 2) in the full study only: --quick checks the plumbing
        extra = () if quick else setup.extra_forms.get(m, ())
        for form in forms_of(m, published=False) + [dict(f) for f in extra]:
            levels = form_levels(m, form, q["levels"][cls.family])
            for tr in treatments:
                opt = {option: tr, **form} if option else dict(form)
                cfl = practice_cfl(m, problem, CFL[cls.family], **opt)
                for dx in levels + (() if form or quick else setup.fine.get(m, ())):
                    if not runs_problem(m, problem, dx=dx, **opt):
                        continue  # refused at this level (rbffd's images of a small disc)
                    for lay, d, s in setup.layouts(m, q["seeds"], q["deltas"]):
                        if dx not in levels and lay == "perturbed":
                            continue
                        # maps and histories: each method's default form
                        keep = dx == q["figure_dx"] and lay != "perturbed" and not form
                        out.append(CaseSpec(setup.problem, m, {"dx": dx, "layout": lay,
                                                               "delta": d, "seed": s, **opt,
                                                               **cfl},
                                            times=every if keep else every[-1:],
                                            tags={"treatment": tr, "block": "dx"},
                                            capture="pressure_grid" if keep else ""))
                if setup.check_cfl is not None:
                    out.append(CaseSpec(setup.problem, m, {"dx": q["figure_dx"],
                                                           "layout": "regular", **opt,
                                                           "cfl": setup.check_cfl},
                                        times=every[-1:], tags={"treatment": tr, "block": "cfl"}))
    return out


def summarise(rows: pd.DataFrame, setup: Setup = RIGID) -> pd.DataFrame:
    """Mean (and sample std) over seeds per method x treatment x layout x dx x C x output time
    of the probe errors [E44], eps_pre, energy and wall seconds; failed seeds are counted."""
    keys = ["block", "method", "method_class", "treatment", "layout", "delta", "dx", "cfl", "t"]
    r = by_scheme(rows, shown=setup.option)  # the option: the treatment column
    for c in ("energy_rel", METRIC, "probe_max", "probe_rms_A", "probe_rms_B", "probe_rms_C"):
        if c not in r:
            r[c] = np.nan
    r["wall_s"] = solver_seconds(r)
    r["cfl"] = r["cfl"].round(6)
    g = r.groupby(keys, sort=False)
    out = g.agg(n_seeds=("seed", "size"), n_failed=("eps_pre", lambda s: int(s.isna().sum())),
                probe_rms=(METRIC, "mean"),
                probe_rms_std=(METRIC, lambda s: float(s.std(ddof=1)) if s.notna().sum() > 1
                               else np.nan),
                probe_max=("probe_max", "mean"), probe_rms_A=("probe_rms_A", "mean"),
                probe_rms_B=("probe_rms_B", "mean"), probe_rms_C=("probe_rms_C", "mean"),
                eps_pre=("eps_pre", "mean"), energy_rel=("energy_rel", "mean"),
                wall_s=("wall_s", "mean"), n_points=("n_points", "mean")).reset_index()
    out.insert(4, "label", [setup.label(x) for x in out.itertuples()])
    return out


def orders(s: pd.DataFrame) -> pd.DataFrame:
    """Least-squares orders in dx of the probe error and of eps_pre at the last time."""
    out = []
    last = s[(s.block == "dx") & (s.t == s.t.max())]
    for label, g in last.groupby("label", sort=False):
        g = g.sort_values("dx")
        row = dict(label=label, n_levels=len(g), dx_min=g.dx.min(), dx_max=g.dx.max())
        for col in (METRIC, "eps_pre"):
            ok = g.dropna(subset=[col])
            row[f"order_{col}"] = loglog_slope(ok.dx, ok[col]) if len(ok) > 1 else math.nan
        out.append(row)
    return pd.DataFrame(out)


def cost_to_reach(s: pd.DataFrame, targets=TARGETS) -> pd.DataFrame:
    """Wall seconds each combination needs to reach each target probe error
    (:func:`~harness.studies.common.seconds_to_reach`)."""
    last = s[(s.block == "dx") & (s.t == s.t.max())]
    return pd.DataFrame([dict(label=label, **seconds_to_reach(g, METRIC, targets))
                         for label, g in last.groupby("label", sort=False)])


def scattered_split(problem, probe: str = "A") -> float:
    """The time that splits a probe's window into the direct wave and the scattered one:
    midway between the direct pulse's arrival ``|S - P| / c0`` and the first scattered
    arrival, the shortest path from the source over the cylinder's wall to the probe (the
    pulse is below 1e-6 of its peak 0.96 m from its centre, b = 0.2: nothing the wall does
    reaches the probe before the split)."""
    sx, (px, py) = problem.source_x, problem.probes[probe]
    th = np.linspace(0.0, 2.0 * np.pi, 7201)
    wx, wy = problem.radius * np.cos(th), problem.radius * np.sin(th)
    via = np.min(np.hypot(wx - sx, wy) + np.hypot(px - wx, py - wy))
    return 0.5 * (math.hypot(px - sx, py) + via) / problem.medium.c0


def attribution(data: StudyData, problem, setup: Setup = RIGID, probe: str = "A"
                ) -> pd.DataFrame:
    """Where the probe error comes from: at one probe, the error's RMS over the part of the
    window before the scattered wave can arrive (:func:`scattered_split`: the direct wave,
    so the bulk's propagation alone) and over the part after it (the direct wave's tail and
    the scattered wave: the bulk and the wall closure), each over the exact history's peak;
    mean over seeds, from the stored histories."""
    t_split = scattered_split(problem, probe)
    r = by_scheme(data.rows, shown=setup.option)
    r = r[(r.status == "done") & (r.block == "dx")]
    r = r[r.t == r.t.max()].drop_duplicates("case")
    out = []
    for x in r.itertuples():
        if not data.store.npz_path(x.case).exists():
            continue
        a = data.store.arrays(x.case)
        k = list(a["probe_names"]).index(probe)
        err = (a["probe_p"][k] - a["probe_exact"][k]) / a["probe_peak"][k]
        before = a["probe_t"] < t_split
        out.append(dict(label=setup.label(x), dx=x.dx, seed=x.seed,
                        before=float(np.sqrt(np.mean(err[before] ** 2))),
                        after=float(np.sqrt(np.mean(err[~before] ** 2))),
                        whole=float(np.sqrt(np.mean(err**2)))))
    if not out:
        return pd.DataFrame(columns=["label", "dx", "before", "after", "whole", "n"])
    d = pd.DataFrame(out)
    return (d.groupby(["label", "dx"], sort=False)
            .agg(before=("before", "mean"), after=("after", "mean"), whole=("whole", "mean"),
                 n=("seed", "size")).reset_index())


def exact_probes(problem) -> pd.DataFrame:
    """The exact p' histories at the probes at c0 t = 6, 6.5, ..., 10."""
    c0 = problem.medium.c0
    t = np.array(TABLE_TAUS) / c0
    xy = np.array(list(problem.probes.values()))
    p = problem.exact_history(xy[:, 0], xy[:, 1], t)
    return pd.DataFrame({"c0_t": TABLE_TAUS, "t": t,
                         **{name: p[k] for k, name in enumerate(problem.probes)}})


def report(data: StudyData, setup: Setup = RIGID) -> list[str]:
    problem = get_problem(setup.problem)  # the cases run its defaults
    name, what = setup.title, setup.what
    files = []
    ex = exact_probes(problem)
    files += write_table(data.out, "exact_probes", ex, markdown(
        ["c0 t", "t (s)"] + list(problem.probes),
        [[f"{x.c0_t:g}", f"{x.t:.6g}"] + [f"{getattr(x, k):.12e}" for k in problem.probes]
         for x in ex.itertuples()]) + f"\nThe exact p' {setup.exact_eqs} at the probes (r = 5 m "
        "at 90, 135, 180 degrees), amplitude 1 Pa.\n", f"{name}: exact probe histories")
    s = summarise(data.rows, setup)
    last = s[s.t == s.t.max()]
    main = last[last.block == "dx"]
    lines = [[x.label, f"{x.dx:g}", f"{x.cfl:g}",
              fmt_e(x.probe_rms, 3) + (f" ± {fmt_e(x.probe_rms_std, 1)} (n={x.n_seeds - x.n_failed})"
                                       if x.n_seeds > 1 else ""),
              fmt_e(x.probe_max, 3), fmt_e(x.probe_rms_A, 2), fmt_e(x.probe_rms_B, 2),
              fmt_e(x.probe_rms_C, 2), fmt_e(x.eps_pre, 3),
              "" if pd.isna(x.energy_rel) else f"{x.energy_rel:.5f}", f"{x.wall_s:.3g}",
              int(x.n_points)] for x in main.itertuples()]
    files += write_table(data.out, name, s, markdown(
        [f"method {what}, layout", "dx", "C", "probe RMS", "probe max", "A", "B", "C rms",
         "eps_pre", "E/E0", "wall s", "points"], lines)
        + f"\nProbe errors [E44] over 6 <= c0 t <= 10 (RMS and max of each history over the "
        "exact history's peak; probe RMS and max: the largest over A, B, C), mean over seeds; "
        f"eps_pre [E24] over the error region [E43] at c0 t = {problem.taus[-1]:g}; E/E0: the "
        "fluid's energy over its initial value; wall s: the solver's wall-clock seconds (set-up, "
        "neighbour search, stepping, probe sampling; not the error evaluation), cases run two "
        "at a time, each code path run once untimed first in its process.\n",
        f"{name}: probe and field errors by method, "
        f"{'wall treatment' if what == 'treatment' else what}, layout and dx")
    o = orders(s)
    files += write_table(data.out, "orders", o, markdown(
        [f"method {what}, layout", "order (probe RMS)", "order (eps_pre)", "levels",
         "dx range"],
        [[x.label, f"{x.order_probe_rms:.2f}", f"{x.order_eps_pre:.2f}", x.n_levels,
          f"{x.dx_min:g}-{x.dx_max:g}"] for x in o.itertuples()])
        + "\nLeast-squares slopes of log error against log dx (mean over seeds per level).\n",
        f"{name}: observed orders")
    c = cost_to_reach(s)
    cols = [k for k in c.columns if k.startswith("wall_s_to_")]
    ranked = c.sort_values(cols[0], na_position="last")

    files += write_table(data.out, "cost", ranked, markdown(
        [f"method {what}, layout"] + [f"wall s to probe RMS {k[10:]}" for k in cols],
        [[x["label"]] + [cost_cell(x, k) for k in cols] for x in ranked.to_dict("records")])
        + "\nWall seconds to c0 t = 10 interpolated log-log between the two levels that bracket "
        "the target probe error (never extrapolated; <=: the coarsest level already reaches it), "
        "cases run two at a time.\n", f"{name}: the accuracy-cost plane, seconds to reach a "
        "given probe error")
    chk = _courant_check(last)
    if len(chk):
        files += write_table(data.out, "courant", chk, markdown(
            [f"method {what}", "dx", "C", "probe RMS", "eps_pre", "wall s"],
            [[f"{x.method} {x.treatment}", f"{x.dx:g}", f"{x.cfl:g}", fmt_e(x.probe_rms, 3),
              fmt_e(x.eps_pre, 3), f"{x.wall_s:.3g}"] for x in chk.itertuples()])
            + "\nThe regular (cut / grid) case of each method at the study's Courant number and "
            f"at C {setup.check_cfl:g}.\n", f"{name}: what each method's Courant number costs")
    at = attribution(data, problem, setup, setup.split_probe) if setup.split_probe else []
    if len(at):
        c0_split = scattered_split(problem, setup.split_probe) * problem.medium.c0
        files += write_table(data.out, "attribution", at, markdown(
            [f"method {what}, layout", "dx", f"before c0 t {c0_split:.2f}", "after", "whole",
             "seeds"],
            [[x.label, f"{x.dx:g}", fmt_e(x.before, 3), fmt_e(x.after, 3), fmt_e(x.whole, 3),
              x.n] for x in at.itertuples()])
            + f"\nWhere the error at probe {setup.split_probe} comes from: its RMS over the window's part before "
            f"c0 t = {c0_split:.2f}, midway between the direct pulse's arrival and the first "
            "scattered one (the direct wave only: the bulk's propagation), and over the part "
            "after it (the direct wave's tail and the scattered wave: the bulk and the wall), "
            "each over the exact history's peak, mean over seeds.\n",
            f"{name}: probe {setup.split_probe}'s error before and after the scattered wave "
            "arrives")
    files += _figures(main, data.out, name)
    files += _workshop_figure(data, problem, setup)
    files += _maps(data, problem, setup)
    return files


def _courant_check(last: pd.DataFrame) -> pd.DataFrame:
    chk = last[last.block == "cfl"]
    if not len(chk):
        return chk
    ref = last[(last.block == "dx") & (last.layout == "regular")
               & np.isin(last.dx, chk.dx.unique())]
    keys = ["method", "treatment", "dx", "cfl", "probe_rms", "eps_pre", "wall_s"]
    return pd.concat([ref[keys], chk[keys]]).sort_values(["method", "treatment", "cfl"])


def _figures(main: pd.DataFrame, out, title: str = "cylinder",
             extra: pd.DataFrame | None = None) -> list[str]:
    """The probe error against dx and against cost; ``extra``: outside points (label, dx,
    wall_s, probe_rms) drawn in the scored style."""
    plt = style.pyplot()
    files = []
    for x_col, name, xlabel in (("dx", f"{title}_error_dx", "dx (m)"),
                                ("wall_s", f"{title}_accuracy_cost", "wall-clock seconds")):
        fig, ax = plt.subplots(figsize=(7.5, 5.2))
        for (label, m, d, lay), g in main.groupby(["label", "method", "delta", "layout"],
                                                  sort=False):
            g = g.sort_values("dx")
            mk = {"mirror": "o", "dummy": "s", "staircase": "^", "conformal": "v",
                  "standard": "o", "number-density": "s", "divergence": "^",
                  "consistent": "D"}.get(g.treatment.iloc[0], "x")
            ax.loglog(g[x_col], g[METRIC], ":" if lay == "fitted" else dash(d),
                      color=line_styles(m).get("color"), marker=mk, ms=4, label=label)
        if extra is not None:
            draw_scored(ax, extra, x_col, METRIC, annotate_dx=x_col == "wall_s")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("probe error (RMS over 6 <= c0 t <= 10, / peak)")
        ax.set_title(f"{title}: " + ("probe error against dx" if x_col == "dx"
                                     else "probe error against cost"))
        if x_col == "wall_s":
            for tgt in TARGETS:
                ax.axhline(tgt, color="0.6", lw=0.7, ls="--")
        ax.legend(fontsize=6, ncol=2)
        files += [p.name for p in style.save(fig, out / name, ("png", "svg"))]
    return files


def scored_figures(rows: pd.DataFrame, extra: pd.DataFrame, out,
                   setup: Setup = RIGID) -> list:
    """The study's probe error against dx and against cost from its rows, with the outside
    points ``extra`` added (``harness score --study``), into ``out``."""
    s = summarise(rows, setup)
    main = s[(s.t == s.t.max()) & (s.block == "dx")]
    return [out / f for f in _figures(main, out, setup.title, extra)]


def _kept(data: StudyData, dx: float, setup: Setup = RIGID) -> list[tuple[str, dict]]:
    """(label, arrays) of the stored regular and fitted cases at dx, in case order."""
    r = by_scheme(data.rows, shown=setup.option)
    keep = r[(r.status == "done") & (r.block == "dx") & np.isclose(r.dx, dx)
             & (r.layout != "perturbed")].drop_duplicates("case")
    out = []
    for x in keep.itertuples():
        if data.store.npz_path(x.case).exists():
            out.append((setup.label(x), data.store.arrays(x.case)))
    return out


def _figure_dx(data: StudyData) -> float:
    return QUICK["figure_dx"] if data.quick else FIGURE_DX


def _workshop_figure(data: StudyData, problem, setup: Setup = RIGID) -> list[str]:
    """The workshop's figure: p' against c0 t at A, B, C, every method at D/20."""
    kept = _kept(data, _figure_dx(data), setup)
    if not kept:
        return []
    plt = style.pyplot()
    names = list(problem.probes)
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 8.5), sharex=True, squeeze=False)
    c0 = problem.medium.c0
    t = np.linspace(*problem.probe_window, 801)
    xy = np.array(list(problem.probes.values()))
    exact = problem.exact_history(xy[:, 0], xy[:, 1], t)
    for k, (ax, name) in enumerate(zip(axes[:, 0], names)):
        ax.plot(c0 * t, exact[k], "k-", lw=2.0, alpha=0.5, label="exact")
        for label, a in kept:
            m = label.split()[0]
            ls = ":" if "fitted" in label else ("--" if any(w in label for w in setup.dashed)
                                                else "-")
            ax.plot(c0 * a["probe_t"], a["probe_p"][k], ls, lw=0.9,
                    color=line_styles(m).get("color"), label=label)
        ax.set_ylabel(f"p' at {name}")
        ax.set_title(f"{name}: r = {problem.probe_radius:g} m, "
                     f"{math.degrees(math.atan2(xy[k, 1], xy[k, 0])):.0f} degrees", fontsize=9)
    axes[-1, 0].set_xlabel("c0 t (m)")
    axes[0, 0].legend(fontsize=6, ncol=3)
    fig.suptitle(f"{setup.title}: pressure histories at dx = {_figure_dx(data):g} m "
                 f"(D/{1 / _figure_dx(data):.0f})")
    return [p.name for p in style.save(fig, data.out / f"{setup.title}_probes",
                                       ("png", "svg"))]


def _maps(data: StudyData, problem, setup: Setup = RIGID) -> list[str]:
    """p' at c0 t = 6, 8, 10 of each method and treatment at D/20 (cut lattice / grid)."""
    kept = [(lab, a) for lab, a in _kept(data, _figure_dx(data), setup)
            if "fitted" not in lab and "map_0" in a]  # the forms that kept their maps
    if not kept:
        return []
    plt = style.pyplot()
    ntime = sum(1 for k in kept[0][1] if k.startswith("map_") and not k.startswith("map_axes"))
    fig, axes = plt.subplots(len(kept), ntime, figsize=(3.2 * ntime, 3.0 * len(kept)),
                             squeeze=False)
    c0 = problem.medium.c0
    for row, (label, a) in enumerate(kept):
        for i in range(ntime):
            grid = a[f"map_{i}"]
            x0, y0, s = a[f"map_axes_{i}"]
            ext = (x0 - s / 2, x0 + s * (grid.shape[1] - 0.5), y0 - s / 2,
                   y0 + s * (grid.shape[0] - 0.5))
            ax = axes[row, i]
            ax.imshow(grid, origin="lower", extent=ext, cmap="RdBu_r", vmin=-0.1, vmax=0.1)
            ax.set_title(f"{label}, c0 t = {c0 * a[f't_{i}'][0]:.3g}", fontsize=7)
            ax.set_xticks([])
            ax.set_yticks([])
    fig.suptitle(f"{setup.title}: p' (Pa; colour scale +-0.1)")
    return [p.name for p in style.save(fig, data.out / f"{setup.title}_maps", ("png",))]


STUDY = Study("cylinder", "the CAA workshop's pulse scattered by a rigid cylinder: methods x wall "
              "treatments x layouts against dx, probe histories, accuracy against cost", cases,
              report, scored_figures=scored_figures, scored_metric=METRIC)

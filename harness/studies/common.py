"""Case builders and figure helpers shared by the Gaussian-pulse studies."""
from __future__ import annotations

import math

import pandas as pd

from methods import get_method, resolve_discretisation

from ..output import style
from ..output.tables import layout_label
from ..study.spec import CaseSpec

DELTAS = (0.0, 0.05, 0.10)


def gaussian_case(method: str, dx: float, delta: float = 0.0, seed: int = 0, **disc) -> CaseSpec:
    """The Gaussian pulse [E21] on its defaults (h/dx 1.44, C 0.1, outputs t0 and t1)."""
    layout = "perturbed" if delta else "regular"
    return CaseSpec("gaussian", method, {"dx": dx, "layout": layout, "delta": delta, "seed": seed,
                                         **disc})


def layouts_for(method: str) -> tuple[float, ...]:
    """The perturbations a method is run on: every one if it supports perturbed layouts."""
    return DELTAS if "perturbed" in get_method(method).layouts else (0.0,)


def levels_for(method: str, levels: dict[str, tuple[float, ...]]) -> tuple[float, ...]:
    """A study's dx levels for a method, chosen by the method's cost family ("particle" or
    "grid": a grid method affords finer levels at the same cost)."""
    return levels[get_method(method).family]


#: the published study's corrective method, run beside the default forms where csph runs
PUBLISHED_FORMS = {"csph": {"correction": "cspm"}}


def best_forms(method: str) -> list[dict]:
    """The method's best forms (its ``best_forms``, e.g. fourth-order FDTD [E64]-[E66])."""
    return [dict(f) for f in getattr(get_method(method), "best_forms", ())]


def forms_of(method: str, published: bool = True) -> list[dict]:
    """The option sets a comparison runs of one method: its defaults, then (``published``) its
    published form (:data:`PUBLISHED_FORMS`), then its :func:`best_forms`."""
    out = [{}]
    if published and method in PUBLISHED_FORMS:
        out.append(dict(PUBLISHED_FORMS[method]))
    return out + best_forms(method)


def with_forms(methods: tuple[str, ...]) -> list[tuple[str, dict]]:
    """(method, options) of each method on its defaults, then the published and best forms
    (:func:`forms_of`) of the methods that have them."""
    return ([(m, {}) for m in methods]
            + [(m, o) for m in methods for o in forms_of(m)[1:]])


def form_levels(method: str, options: dict, levels: tuple[float, ...]) -> tuple[float, ...]:
    """A study's dx levels for the run of a method with ``options``: a run of a best form
    (options holding one of :func:`best_forms`, beside any others) skips the finest level of
    a series of three or more. That level costs eight to ten times all the coarser ones
    together (2D, dt ~ dx); the full studies keep three or more levels for the form's order
    fit (the quick ones two)."""
    best = any(all(options.get(k) == v for k, v in f.items()) for f in best_forms(method))
    if not best or len(levels) < 3:
        return tuple(levels)
    return tuple(dx for dx in levels if dx != min(levels))


def is_grid(row) -> bool:
    """Whether a (summary) row is of a grid method (its registered ``method_class`` where
    :func:`by_scheme` renamed the method to its scheme)."""
    return _family(getattr(row, "method_class", None) or row.method) == "grid"


def convergence_cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    """Every method (and published form) x layout over at least 4 dx levels from 0.24
    (seed 0); grids down to 0.015."""
    if quick:
        levels = {"particle": (0.48, 0.4, 0.32), "grid": (0.24, 0.12, 0.06)}
    else:
        levels = {"particle": (0.24, 0.12, 0.06, 0.04), "grid": (0.24, 0.12, 0.06, 0.03, 0.015)}
    return [gaussian_case(m, dx, delta, **opts) for m, opts in with_forms(methods)
            for delta in layouts_for(m) for dx in form_levels(m, opts, levels_for(m, levels))]


def wall_layouts(method: str, seeds, deltas) -> list[tuple[str, float, int]]:
    """(layout, delta, seed) a method runs beside walls: regular (the cut lattice or grid),
    each perturbation with each seed if it has perturbed layouts, fitted if it has it."""
    cls = get_method(method)
    out = [("regular", 0.0, 0)]
    if "perturbed" in cls.layouts:
        out += [("perturbed", d, s) for d in deltas for s in seeds]
    if "fitted" in cls.layouts:
        out.append(("fitted", 0.0, 0))
    return out


def layout_name(layout: str, delta: float, grid: bool = False) -> str:
    """A layout as tables name it: ``fitted``, ``grid`` (a grid method's regular lattice with
    ``grid``), ``regular``, or the perturbation (``5%``, ...)."""
    if layout == "fitted":
        return "fitted"
    return "grid" if grid else layout_label(delta)


def wall_label(row) -> str:
    """``method treatment, layout`` of a wall-study row (cut / grid / fitted / 5% ...)."""
    lay = {"regular": "grid" if is_grid(row) else "cut", "fitted": "fitted"}.get(
        row.layout, layout_label(row.delta))
    return f"{row.method} {row.treatment}, {lay}"


def solver_seconds(rows: pd.DataFrame) -> pd.Series:
    """A case's cost to a time: its solver's wall seconds (set-up, neighbour search, stepping,
    probe sampling), not the error evaluation (the exact solution's tables are not the
    method's cost)."""
    phases = ["wall_setup_s", "wall_neighbour_s", "wall_step_s", "wall_probe_s"]
    return rows.reindex(columns=phases).fillna(0.0).sum(axis=1)


def cost_cell(row: dict, key: str) -> str:
    """A :func:`seconds_to_reach` entry as a table cell: ``not reached``, ``<= s`` where the
    coarsest level already reaches the target (an upper bound), else the seconds."""
    if pd.isna(row[key]):
        return "not reached"
    return ("<= " if row[f"bound_{key[10:]}"] else "") + f"{row[key]:.3g}"


def seconds_to_reach(g: pd.DataFrame, metric: str, targets) -> dict:
    """Wall seconds one combination needs to reach each target of ``metric``, from its levels
    ``g`` (columns dx, metric, wall_s): log-log interpolation between the first level (coarse
    to fine) at or below the target and the level before it (NaN when no level reaches it;
    never extrapolated); where the coarsest level already reaches it, its seconds, an upper
    bound (``bound_<target>`` True). Keys ``wall_s_to_<target>`` and ``bound_<target>``."""
    g = g.dropna(subset=[metric]).sort_values("dx", ascending=False)
    e, w = g[metric].to_numpy(), g.wall_s.to_numpy()
    row = {}
    for tgt in targets:
        sec = math.nan
        row[f"bound_{tgt:g}"] = bool(len(g)) and bool(e[0] <= tgt)
        for k in range(len(g)):
            if e[k] <= tgt:
                if k == 0:
                    sec = w[0]
                else:  # the first level below the target and the one before it
                    f = (math.log(tgt) - math.log(e[k - 1])) / (math.log(e[k]) - math.log(e[k - 1]))
                    sec = math.exp(math.log(w[k - 1]) + f * (math.log(w[k]) - math.log(w[k - 1])))
                break
        row[f"wall_s_to_{tgt:g}"] = sec
    return row


def methods_in(rows: pd.DataFrame) -> list[str]:
    """The methods of a study's records, in case order."""
    return list(pd.unique(rows["method"]))


def scheme_of(row: dict) -> str:
    """The scheme a record row shows as: its method's ``scheme_label`` of the row's options
    (e.g. ``cspm`` for csph with ``correction = cspm``), else the method's name."""
    try:
        cls = get_method(row["method"])
    except ValueError:  # a record of a method no longer registered
        return row["method"]
    return cls.scheme({k: v for k, v in row.items() if isinstance(v, str) or pd.notna(v)})


def by_scheme(rows: pd.DataFrame, families: tuple[str, ...] | None = None,
              shown: str | None = None) -> pd.DataFrame:
    """The rows with ``method`` replaced by the scheme each ran (:func:`scheme_of`), so that
    a study's tables and figures show each form of a method as its own line; the registered
    method stays in ``method_class``. ``families``: rename only the rows of methods of these
    families (where a study shows the other methods' forms in a column of their own);
    ``shown``: the method attribute (``wall_option``, ``media_option``) naming the option a
    study shows in a column of its own, left out of the scheme (every family renamed)."""
    out = rows.copy()
    out.insert(out.columns.get_loc("method") + 1, "method_class", out["method"])
    if not len(rows):
        return out
    recs = rows.to_dict("records")
    if shown is not None:
        recs = [{k: v for k, v in r.items() if k != _shown_option(r["method"], shown)}
                for r in recs]
    out["method"] = [scheme_of(r) if families is None or _family(r["method"]) in families
                     else r["method"] for r in recs]
    return out


def _shown_option(method: str, shown: str) -> str | None:
    opt = _method_attr(method, shown)
    return opt[0] if opt else None


def _family(method: str) -> str | None:
    return _method_attr(method, "family")


def _method_attr(method: str, name: str):
    """The registered method's attribute ``name``; None for a record of a method no longer
    registered, or one without it."""
    try:
        return getattr(get_method(method), name, None)
    except ValueError:
        return None


def line_styles(method: str) -> dict:
    """The method's (or scheme's) own line style; one without gets matplotlib's cycle."""
    from methods import METHODS
    for cls in METHODS.values():
        if cls.name == method:
            return dict(cls.style)
        if method in getattr(cls, "scheme_styles", {}):
            return dict(cls.scheme_styles[method])
    return {}


def draw_scored(ax, points: pd.DataFrame, x: str, y: str, annotate_dx: bool = False) -> None:
    """Outside codes' points (``harness score``: columns label, dx and the ``x`` and ``y``
    columns) on a log-log axis, one line per label in the scored style; points without a
    value of x or y (no --dx given, no probes scored) are left out."""
    pts = points.dropna(subset=[x, y])
    for k, (label, g) in enumerate(pts.groupby("label", sort=False)):
        g = g.sort_values(x)
        ax.loglog(g[x], g[y], **style.scored_style(k), label=f"{label} (scored)")
        for row in (g.itertuples() if annotate_dx else ()):
            if pd.notna(row.dx):
                ax.annotate(f"{row.dx:g}", (getattr(row, x), getattr(row, y)), fontsize=7,
                            textcoords="offset points", xytext=(5, -9), color="k")


def dash(delta: float) -> str:
    return {0.0: "-", 0.05: "--", 0.10: ":"}.get(delta, "-.")


def runs_problem(method: str, problem, **options) -> bool:
    """Whether the method runs the problem at its default discretisation with ``options``
    (the method's check refuses what it cannot do, e.g. material regions beside walls, or
    mirror images of a curved wall)."""
    cls = get_method(method)
    try:
        cls.check(problem, resolve_discretisation(problem, method=cls, **options))
    except ValueError:
        return False
    return True


def own_cfl(method: str, fallback: float) -> dict:
    """A case's Courant number: none where the method declares its own (``default_cfl``,
    e.g. rbffd's fraction of its measured limit), else ``fallback``."""
    from methods.base import Method
    own = getattr(get_method(method), "default_cfl").__func__ is not Method.default_cfl.__func__
    return {} if own else {"cfl": fallback}


def practice_cfl(method: str, problem, fallback: float | None = None, **options) -> dict:
    """A comparison case's Courant number: the scheme's best practice on the problem's family
    where its method declares one (``Method.best_cfl``, measured by the courant study), else
    :func:`own_cfl` with ``fallback`` (none given: the problem's default, or the method's
    ``default_cfl``)."""
    cls = get_method(method)
    c = cls.best_cfl(problem, resolve_discretisation(problem, method=cls, **options))
    if c is not None:
        return {"cfl": c}
    return {} if fallback is None else own_cfl(method, fallback)


def media_choices(method: str) -> tuple[str | None, tuple]:
    """The method's option across media and its choices, baseline first (``media_option``);
    one untagged run ("yee") for a method that runs media without choices (FDTD)."""
    return getattr(get_method(method), "media_option", (None, ("yee",)))

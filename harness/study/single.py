"""One case run from the command line or from Python: plan it (every check before any work),
execute it (every method, records, metadata, figures)."""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from methods import METHODS, Discretisation, get_method, resolve_discretisation
from problems import PROBLEMS, Problem, get_problem
from problems.exceptions import UsageError

from ..output import plots
from ..output.fields_vtk import save_fields as save_vtk
from ..output.provenance import provenance
from ..analysis.candidate_norms import candidate_norms
from ..analysis.relative import relative_error
from ..output.records import write_csv, write_json
from ..output.tables import render
from .case import run_case
from .resources import available_memory, memory_estimate, point_count


def positive(name: str, value: float | None) -> None:
    """Refuse a value that is given but not positive and finite."""
    if value is not None and not (math.isfinite(value) and value > 0):
        raise UsageError(f"--{name} must be a positive finite number, got {value!r}")


def plan_times(problem: Problem, t_end: float | None, times: list[float] | None) -> list[float]:
    """Output times: explicit ones, else the problem's up to t_end (and t_end itself)."""
    if times:
        end = max(times) if t_end is None else t_end
        bad = [t for t in times if not (math.isfinite(t) and 0 < t <= end * (1 + 1e-12))]
        if bad:
            raise UsageError(f"--times must lie in (0, t_end = {end:g}] s; got {bad}")
        return sorted(set(times))
    if t_end is None:
        return list(problem.output_times)
    positive("t-end", t_end)
    out = [t for t in problem.output_times if t <= t_end]
    return sorted(set(out + [t_end]))


#: the top of the sweep-cfl study's range (docs/usage.md): sph ran stably on the plane wave up to
#: here; beyond it nothing of ours vouches for a run (free edges diverge below the lattice bound
#: of `harness dispersion`), so sph and csph warn and need --force
SWEEP_CFL_MAX = 0.925
#: refuse runs whose estimated peak memory exceeds this fraction of the available memory
MEMORY_FRACTION = 0.8
#: refuse runs of more time steps than this (a mistyped t_end or dt, not a real study: the
#: longest of the studies takes 90 000)
MAX_STEPS = 10**8


def check_resources(problem: Problem, names: list[str], disc: Discretisation) -> None:
    """Refuse a run that would not fit in memory, or whose lattice misses the error region."""
    n, have = point_count(problem, disc), available_memory()
    for m in names:
        need = memory_estimate(m, problem, disc)
        if need > MEMORY_FRACTION * have:
            raise UsageError(f"{m} at dx = {disc.dx:g} needs about {need / 2**30:.3g} GiB of memory "
                             f"({n:.3g} points); {have / 2**30:.3g} GiB are available (limit "
                             f"{MEMORY_FRACTION:.0%} of that): use a larger --dx (or a smaller --h)")
    xs, ys = problem.domain.lattice(disc.dx)
    inside = problem.error_region(*np.meshgrid(xs, ys, indexing="ij")).sum()
    if xs.size < 3 or ys.size < 3 or inside == 0:
        raise UsageError(f"--dx {disc.dx:g} is too coarse for {problem.name}: the lattice has "
                         f"{xs.size} x {ys.size} points, {inside} in the error region")


def courant_warnings(problem: Problem, names: list[str], disc: Discretisation,
                     force: bool) -> dict[str, str]:
    """Methods without a hard limit above the studied Courant range (the sweep-cfl study's top,
    or the scheme's best practice on the problem's family where the courant study vouches for
    more): refuse, or with --force warn and return the warning for the run record."""
    c = disc.cfl(problem.medium.c0)
    out = {}
    for m in names:
        cls = get_method(m)
        if cls.cfl_limit(disc) is not None:
            continue  # a hard limit: the method's own check refuses above it
        vouched = max(SWEEP_CFL_MAX, cls.best_cfl(problem, disc) or 0.0)
        if c > vouched * (1 + 1e-9):
            out[m] = (f"{m}: Courant number C = {c:.4g} is above {vouched:g}, the largest C the "
                      f"sweep-cfl and courant studies ran it stably at on a {problem.family} "
                      "problem; it may diverge")
    if out and not force:
        raise UsageError("; ".join(out.values()) + ". Rerun with --force to proceed")
    for w in out.values():
        print(f"harness: warning: {w}", file=sys.stderr)
    return out


def option_defaults() -> dict:
    """Every registered method's options with their defaults (first declaration wins)."""
    out: dict = {}
    for cls in METHODS.values():
        for f in cls.Options.specs():
            out.setdefault(f.name, f.default)
    return out


def check_options(options: dict) -> None:
    """Refuse option values outside the choices of the methods that declare them."""
    for cls in METHODS.values():
        for f in cls.Options.specs():
            choices = f.metadata.get("choices")
            v = options.get(f.name)
            if choices is not None and v is not None and v not in choices:
                raise UsageError(f"unknown --{f.name} {v!r}; valid choices: {', '.join(choices)}")


def plan_case(problem: str, methods: list[str], dx: float | None = None, h: float | None = None,
              h_ratio: float | None = None, dt: float | None = None, cfl: float | None = None,
              t_end: float | None = None, times: list[float] | None = None,
              layout: str | None = None, delta: float = 0.0, seed: int = 0,
              options: dict | None = None) -> tuple[Problem, list[str], Discretisation, list[float]]:
    """Validate every argument and build the case, before any work is done."""
    if problem not in PROBLEMS:
        raise UsageError(f"unknown problem {problem!r}; valid choices: {', '.join(PROBLEMS)}")
    names = [m.strip() for m in methods if m.strip()]
    unknown = [m for m in names if m not in METHODS]
    if unknown or not names:
        raise UsageError(f"unknown method(s) {', '.join(unknown) or '(none given)'}; "
                         f"valid choices: {', '.join(METHODS)}")
    for name, v in (("dx", dx), ("h", h), ("h-ratio", h_ratio), ("dt", dt), ("cfl", cfl)):
        positive(name, v)
    if h is not None and h_ratio is not None:
        raise UsageError("give --h or --h-ratio, not both")
    if dt is not None and cfl is not None:
        raise UsageError("give --dt or --cfl, not both")
    if not (0.0 <= delta < 0.5) or not math.isfinite(delta):
        raise UsageError(f"--delta must lie in [0, 0.5), got {delta}")
    opts = {**option_defaults(), **{k: v for k, v in (options or {}).items() if v is not None}}
    check_options(opts)
    pb = get_problem(problem)
    layout = layout or ("perturbed" if delta > 0 else "regular")
    if layout == "perturbed" and delta == 0:
        raise UsageError("--layout perturbed needs --delta > 0 (e.g. 0.05)")
    disc = resolve_discretisation(pb, dx=dx, h=h, h_ratio=h_ratio, dt=dt, cfl=cfl, layout=layout,
                                  delta=delta if layout == "perturbed" else 0.0, seed=seed, **opts)
    out_times = plan_times(pb, t_end, times)
    if not math.isfinite(disc.dt) or not math.isfinite(disc.h) or disc.dt <= 0 or disc.h <= 0:
        raise UsageError(f"the resolved discretisation is not usable: h = {disc.h!r}, "
                         f"dt = {disc.dt!r}")
    steps = max(out_times) / disc.dt
    if not steps <= MAX_STEPS:
        raise UsageError(f"t = {max(out_times):g} s at dt = {disc.dt:g} s would take {steps:.3g} "
                         f"time steps; at most {MAX_STEPS:.0e} (lower --t-end or raise --dt / --cfl)")
    for m in names:
        try:
            get_method(m).check(pb, disc)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    check_resources(pb, names, disc)
    return pb, names, disc, out_times


def summary(rows: list[dict]) -> str:
    """The printed table of a run: one line per method x output time."""
    cols = [("method", "{}"), ("layout", "{}"), ("t", "{:.4g}"), ("steps", "{}"),
            ("n_points", "{}"), ("eps_pre", "{:.4e}"), ("eps_rel", "{:.4e}"), ("eps_vel", "{:.4e}"),
            ("eps_rho", "{:.4e}"), ("eps_pre_max", "{:.4e}"), ("wall_s", "{:.3f}"),
            ("diverged", "{}")]
    return render([c for c, _ in cols], [[fmt.format(r.get(c, "")) for c, fmt in cols]
                                         for r in rows], "text")


def probe_rows(problem: Problem, histories: dict[str, dict]) -> list[dict]:
    """Tidy rows (method, probe, t, c0 t, p', exact p') of the recorded probe histories."""
    c0 = problem.medium.c0
    out = []
    for method, h in histories.items():
        for k, name in enumerate(h["probe_names"]):
            for t, p, e in zip(h["probe_t"], h["probe_p"][k], h["probe_exact"][k]):
                out.append({"method": method, "probe": str(name), "t": float(t),
                            "c0_t": float(c0 * t), "p": float(p), "p_exact": float(e)})
    return out


def execute(problem: Problem, names: list[str], disc: Discretisation, times: list[float],
            out: Path, stem: str = "runs", maps: bool = True,
            warnings: dict[str, str] | None = None,
            save_fields: Path | None = None) -> tuple[list[dict], bool]:
    """Run every method on one case; write ``<stem>.csv``, meta JSON and figures into out;
    with ``save_fields`` each method's fields at every output time as VTK files there."""
    prov = provenance()  # the code as it is when the run starts
    rows, fields, failed = [], {}, False
    saved: list[Path] = []
    histories: dict[str, dict] = {}
    for name in names:
        res = run_case(problem, name, disc, times, progress=True)
        if res.probes:
            histories[name] = res.probes
        if save_fields is not None and res.fields:
            saved += save_vtk(save_fields, problem, name, get_method(name).family, res.fields)
        for r in res.records:
            r.update(candidate_norms(r, problem), eps_rel=relative_error(r, problem))
            r["warning"] = (warnings or {}).get(name, "")
        rows.extend(res.records)
        failed |= any(r["diverged"] for r in res.records)
        if res.fields:
            fields[name] = res.fields[max(res.fields)]
    out.mkdir(parents=True, exist_ok=True)
    meta = "meta" if stem == "runs" else stem
    write_csv(out / f"{stem}.csv", rows)
    write_json(out / f"{meta}.json", {"command": sys.argv, "problem": problem.describe(),
                                      "methods": names, "discretisation": disc.as_dict(),
                                      "output_times": times, **prov})
    written = [f"{stem}.csv", f"{meta}.json"]
    if histories:
        prb = "probes" if stem == "runs" else f"{stem}_probes"
        write_csv(out / f"{prb}.csv", probe_rows(problem, histories))
        plots.probe_histories(problem, histories, out / prb)
        written += [f"{prb}.csv", f"{prb}.png"]
    if fields:
        prof = "profile_y0" if stem == "runs" else stem
        plots.profile_along_y(problem, fields, 0.0, out / prof)
        written.append(f"{prof}.png")
        if maps:
            plots.pressure_maps(problem, fields, out / "pressure_map")
            written.append("pressure_map.png")
    print(summary(rows))
    print(f"\nwrote {', '.join(str(out / w) for w in written)}")
    if saved:
        print(f"fields for ParaView: {', '.join(str(p) for p in saved if p.suffix == '.pvd')}")
    if failed:
        print("error: at least one run diverged (see the 'error' column of the CSV)", file=sys.stderr)
    return rows, failed



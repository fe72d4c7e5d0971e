"""Command line: ``harness run``, ``study``, ``report``, ``anova``, ``dispersion``, ``list`` (SPEC §9)."""
from __future__ import annotations

import argparse
import datetime as _dt
import math
import sys
from pathlib import Path

import numpy as np

from methods import METHODS, Discretisation, get_method, resolve_discretisation
from methods.sph.csph import CORRECTIONS
from methods.sph.kernels import KERNELS
from methods.sph.solver import CONTINUITY_FORMS
from problems import PROBLEMS, Problem, get_problem

from . import anova
from ..analysis import dispersion
from ..output import plots
from ..perf import bench
from ..study.case import run_case
from ..output.provenance import provenance
from ..study.resources import available_memory, memory_estimate, point_count
from ..output.records import write_csv, write_json

EXIT_USAGE = 2      # bad input, refused before any work
EXIT_DIVERGED = 3   # a run blew up
EXIT_INTERRUPTED = 130  # SIGINT / SIGTERM during a study (finished cases are stored)


class UsageError(ValueError):
    """Bad user input; the message names what is wrong and the valid choices."""


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def _positive(name: str, value: float | None) -> None:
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
    _positive("t-end", t_end)
    out = [t for t in problem.output_times if t <= t_end]
    return sorted(set(out + [t_end]))


#: the top of the sweep-cfl study's range (SPEC §8): sph ran stably on the plane wave up to
#: here; beyond it nothing of ours vouches for a run (free edges diverge below the lattice bound
#: of `harness dispersion`), so sph and csph warn and need --force
SWEEP_CFL_MAX = 0.925
#: refuse runs whose estimated peak memory exceeds this fraction of the available memory
MEMORY_FRACTION = 0.8
#: refuse runs of more time steps than this (a mistyped t_end or dt, not a real study: the
#: longest of SPEC §8 takes 90 000)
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
    """Methods without a hard limit above the studied Courant range: refuse, or with --force
    warn and return the warning for the run record."""
    c = disc.cfl(problem.medium.c0)
    out = {}
    for m in names:
        if get_method(m).cfl_limit(disc) is None and c > SWEEP_CFL_MAX:
            out[m] = (f"{m}: Courant number C = {c:.4g} is above {SWEEP_CFL_MAX}, the top of the "
                      "sweep-cfl study's stable range; it may diverge")
    if out and not force:
        raise UsageError("; ".join(out.values()) + ". Rerun with --force to proceed")
    for w in out.values():
        print(f"harness: warning: {w}", file=sys.stderr)
    return out


def build_case(args) -> tuple[Problem, list[str], Discretisation, list[float]]:
    """Validate every argument and build the case, before any work is done."""
    if args.problem not in PROBLEMS:
        raise UsageError(f"unknown problem {args.problem!r}; valid choices: {', '.join(PROBLEMS)}")
    names = [m.strip() for m in args.methods.split(",") if m.strip()]
    unknown = [m for m in names if m not in METHODS]
    if unknown or not names:
        raise UsageError(f"unknown method(s) {', '.join(unknown) or '(none given)'}; "
                         f"valid choices: {', '.join(METHODS)}")
    for name in ("dx", "h", "h_ratio", "dt", "cfl"):
        _positive(name.replace("_", "-"), getattr(args, name))
    if args.h is not None and args.h_ratio is not None:
        raise UsageError("give --h or --h-ratio, not both")
    if args.dt is not None and args.cfl is not None:
        raise UsageError("give --dt or --cfl, not both")
    if not (0.0 <= args.delta < 0.5) or not math.isfinite(args.delta):
        raise UsageError(f"--delta must lie in [0, 0.5), got {args.delta}")
    for opt, value, valid in (("kernel", args.kernel, KERNELS), ("continuity", args.continuity,
                              CONTINUITY_FORMS), ("correction", args.correction, CORRECTIONS)):
        if value not in valid:
            raise UsageError(f"unknown --{opt} {value!r}; valid choices: {', '.join(valid)}")
    problem = get_problem(args.problem)
    layout = args.layout or ("perturbed" if args.delta > 0 else "regular")
    if layout == "perturbed" and args.delta == 0:
        raise UsageError("--layout perturbed needs --delta > 0 (e.g. 0.05)")
    disc = resolve_discretisation(problem, dx=args.dx, h=args.h, h_ratio=args.h_ratio, dt=args.dt,
                                  cfl=args.cfl, layout=layout,
                                  delta=args.delta if layout == "perturbed" else 0.0,
                                  seed=args.seed, kernel=args.kernel, continuity=args.continuity,
                                  correction=args.correction, diffusion=args.diffusion)
    times = plan_times(problem, args.t_end, args.times)
    if not math.isfinite(disc.dt) or not math.isfinite(disc.h) or disc.dt <= 0 or disc.h <= 0:
        raise UsageError(f"the resolved discretisation is not usable: h = {disc.h!r}, "
                         f"dt = {disc.dt!r}")
    steps = max(times) / disc.dt
    if not steps <= MAX_STEPS:
        raise UsageError(f"t = {max(times):g} s at dt = {disc.dt:g} s would take {steps:.3g} time "
                         f"steps; at most {MAX_STEPS:.0e} (lower --t-end or raise --dt / --cfl)")
    for m in names:
        try:
            get_method(m).check(problem, disc)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    check_resources(problem, names, disc)
    return problem, names, disc, times


def _summary(rows: list[dict]) -> str:
    cols = [("method", "{}"), ("layout", "{}"), ("t", "{:.4g}"), ("steps", "{}"),
            ("n_points", "{}"), ("eps_pre", "{:.4e}"), ("eps_vel", "{:.4e}"),
            ("eps_rho", "{:.4e}"), ("eps_pre_max", "{:.4e}"), ("wall_s", "{:.3f}"),
            ("diverged", "{}")]
    table = [[c for c, _ in cols]] + [[fmt.format(r.get(c, "")) for c, fmt in cols] for r in rows]
    widths = [max(len(row[i]) for row in table) for i in range(len(cols))]
    lines = ["  ".join(v.rjust(w) for v, w in zip(row, widths)) for row in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def execute(problem: Problem, names: list[str], disc: Discretisation, times: list[float],
            out: Path, stem: str = "runs", maps: bool = True,
            warnings: dict[str, str] | None = None) -> tuple[list[dict], bool]:
    """Run every method on one case; write ``<stem>.csv``, meta JSON and figures into out."""
    prov = provenance()  # the code as it is when the run starts
    rows, fields, failed = [], {}, False
    for name in names:
        res = run_case(problem, name, disc, times, progress=True)
        for r in res.records:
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
    if fields:
        prof = "profile_y0" if stem == "runs" else stem
        plots.profile_along_y(problem, fields, 0.0, out / prof)
        written.append(f"{prof}.png")
        if maps:
            plots.pressure_maps(problem, fields, out / "pressure_map")
            written.append("pressure_map.png")
    print(_summary(rows))
    print(f"\nwrote {', '.join(str(out / w) for w in written)}")
    if failed:
        print("error: at least one run diverged (see the 'error' column of the CSV)", file=sys.stderr)
    return rows, failed


def cmd_run(args) -> int:
    problem, names, disc, times = build_case(args)
    warnings = courant_warnings(problem, names, disc, args.force)
    out = Path(args.out) if args.out else Path("results/runs") / _dt.datetime.now().strftime(
        f"%Y%m%d-%H%M%S-{problem.name}")
    _, failed = execute(problem, names, disc, times, out, warnings=warnings)
    return EXIT_DIVERGED if failed else 0


def cmd_validate(args) -> int:
    """The published validation case: plane wave on its defaults (dx 0.05, h 0.10, dt 5e-7,
    45 ms), standard SPH; writes plane-wave.csv/.json/.png into --out."""
    problem = get_problem("plane-wave")
    disc = resolve_discretisation(problem)
    _, failed = execute(problem, ["sph"], disc, list(problem.output_times), Path(args.out),
                        stem="plane-wave", maps=False)
    return EXIT_DIVERGED if failed else 0


def cmd_study(args) -> int:
    from ..study.runner import run_study
    from ..studies import get_study
    try:
        study = get_study(args.name)
        out = Path(args.out) if args.out else Path("results") / (study.name + ("-quick" if args.quick else ""))
        files, _ = run_study(study, out, quick=args.quick, resume=args.resume, jobs=args.jobs,
                             executor=args.executor, scheduler=args.scheduler,
                             store=Path(args.store) if args.store else None, only=args.only)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt:
        print("harness: interrupted; finished cases are stored, complete the study with "
              "--resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"wrote {', '.join(str(out / f) for f in files)}")
    return 0


def cmd_report(args) -> int:
    from ..study.runner import report_study
    try:
        files = report_study(Path(args.dir))
    except (FileNotFoundError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    print(f"wrote {', '.join(str(Path(args.dir) / f) for f in files)}")
    return 0


def cmd_list(args) -> int:
    print("problems:")
    for name, cls in PROBLEMS.items():
        print(f"  {name:12s} {(cls.__doc__ or '').strip().splitlines()[0]}")
    print("methods:")
    for name, cls in METHODS.items():
        print(f"  {name:12s} layouts: {', '.join(cls.layouts)}; {(cls.__doc__ or '').strip().splitlines()[0]}")
    return 0


def make_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="harness", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run one case with one or more methods")
    run.add_argument("--problem", default="gaussian", help=f"one of: {', '.join(PROBLEMS)}")
    run.add_argument("--methods", default="sph,fdtd", help=f"comma-separated, from: {', '.join(METHODS)}")
    run.add_argument("--dx", type=float, help="particle / cell spacing (m)")
    run.add_argument("--h", type=float, help="smoothing length (m)")
    run.add_argument("--h-ratio", type=float, help="smoothing length over spacing, h/dx")
    run.add_argument("--dt", type=float, help="time step (s)")
    run.add_argument("--cfl", type=float, help="Courant number c0 dt / dx")
    run.add_argument("--t-end", type=float, help="end time (s)")
    run.add_argument("--times", type=_floats, help="output times (s), comma-separated")
    run.add_argument("--layout", choices=("regular", "perturbed"))
    run.add_argument("--delta", type=float, default=0.0, help="perturbation, fraction of dx [S23]")
    run.add_argument("--seed", type=int, default=0, help="seed of the perturbed layout")
    run.add_argument("--kernel", default="cubic", help="SPH kernel")
    run.add_argument("--continuity", default="rho", help="SPH continuity form: rho or rho0")
    run.add_argument("--correction", default="consistent",
                     help="csph form: consistent (both operators corrected, stabilised by "
                     "density diffusion), gradient or divergence (adjoint pairs)")
    run.add_argument("--diffusion", type=float,
                     help="csph consistent form: delta of the density diffusion (default 0.1)")
    run.add_argument("--out", help="output folder (default: results/runs/<timestamp>-<problem>)")
    run.add_argument("--force", action="store_true",
                     help=f"run sph/csph above C = {SWEEP_CFL_MAX} (recorded as a warning)")
    run.set_defaults(func=cmd_run)
    val = sub.add_parser("validate", help="the published plane-wave validation case (sph)")
    val.add_argument("--out", default="results/validation")
    val.set_defaults(func=cmd_validate)
    from ..study.executors import EXECUTORS
    from ..studies import STUDIES
    st = sub.add_parser("study", help="run a named study (SPEC §8)")
    st.add_argument("name", help=f"one of: {', '.join(STUDIES)}")
    st.add_argument("--quick", action="store_true", help="the small variant (CI)")
    st.add_argument("--out", help="output folder (default: results/<name>[-quick])")
    st.add_argument("--resume", action="store_true",
                    help="reuse every finished case in the store instead of recomputing it")
    st.add_argument("--jobs", type=int, default=1, help="cases run at once (default 1)")
    st.add_argument("--executor", default="local", help=f"one of: {', '.join(EXECUTORS)}")
    st.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.1:8786")
    st.add_argument("--store", help="case store folder (default OUT/cases); studies sharing a "
                    "store share their identical cases")
    st.add_argument("--only", type=lambda s: tuple(m for m in s.split(",") if m), default=(),
                    help="refresh only these methods' cases (comma-separated); the others keep "
                    "the records of the study's last run in --out")
    st.set_defaults(func=cmd_study)
    rep = sub.add_parser("report", help="rebuild a study's tables and figures from its records")
    rep.add_argument("dir", help="a study's output folder")
    rep.set_defaults(func=cmd_report)
    anova.add_parser(sub)
    dispersion.add_parser(sub)
    bench.add_parser(sub)
    ls = sub.add_parser("list", help="list problems and methods")
    ls.set_defaults(func=cmd_list)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    try:
        return args.func(args)
    except UsageError as exc:
        print(f"harness: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())

"""``harness run``: one case, every listed method, against the exact solution."""
from __future__ import annotations

import datetime as _dt
from pathlib import Path

from methods import METHODS
from problems import PROBLEMS

from ..output.fields_vtk import require_meshio
from ..study.single import SWEEP_CFL_MAX, courant_warnings, execute, plan_case
from .common import EXIT_DIVERGED, floats


def add_method_options(parser) -> None:
    """One ``--flag`` per option name over every registered method (their own dataclasses)."""
    seen = set()
    for cls in METHODS.values():
        for f in cls.Options.specs():
            if f.name in seen:
                continue
            seen.add(f.name)
            choices = f.metadata.get("choices")
            help_ = f.metadata.get("help", "")
            if choices:
                help_ += f" (one of: {', '.join(choices)}; default {f.default})"
            parser.add_argument("--" + f.name.replace("_", "-"), dest=f.name,
                                type=f.metadata.get("type", str), default=None, help=help_)


def method_options(args) -> dict:
    return {f.name: getattr(args, f.name, None) for cls in METHODS.values()
            for f in cls.Options.specs()}


def cmd_run(args) -> int:
    problem, names, disc, times = plan_case(
        args.problem, args.methods.split(","), dx=args.dx, h=args.h, h_ratio=args.h_ratio,
        dt=args.dt, cfl=args.cfl, t_end=args.t_end, times=args.times, layout=args.layout,
        delta=args.delta, seed=args.seed, options=method_options(args))
    if args.save_fields:
        require_meshio()  # refused before any work, naming the extra
    warnings = courant_warnings(problem, names, disc, args.force)
    out = Path(args.out) if args.out else Path("results/runs") / _dt.datetime.now().strftime(
        f"%Y%m%d-%H%M%S-{problem.name}")
    _, failed = execute(problem, names, disc, times, out, warnings=warnings,
                        save_fields=Path(args.save_fields) if args.save_fields else None)
    return EXIT_DIVERGED if failed else 0


def add_parser(sub) -> None:
    run = sub.add_parser("run", help="run one case with one or more methods")
    run.add_argument("--problem", default="gaussian", help=f"one of: {', '.join(PROBLEMS)}")
    run.add_argument("--methods", default="sph,fdtd", help=f"comma-separated, from: {', '.join(METHODS)}")
    run.add_argument("--dx", type=float, help="particle / cell spacing (m)")
    run.add_argument("--h", type=float, help="smoothing length (m)")
    run.add_argument("--h-ratio", type=float, help="smoothing length over spacing, h/dx")
    run.add_argument("--dt", type=float, help="time step (s)")
    run.add_argument("--cfl", type=float, help="Courant number c0 dt / dx")
    run.add_argument("--t-end", type=float, help="end time (s)")
    run.add_argument("--times", type=floats, help="output times (s), comma-separated")
    run.add_argument("--layout", choices=("regular", "perturbed"))
    run.add_argument("--delta", type=float, default=0.0, help="perturbation, fraction of dx")
    run.add_argument("--seed", type=int, default=0, help="seed of the perturbed layout")
    run.add_argument("--save-fields", metavar="DIR",
                     help="also write each method's fields at the output times as VTK files "
                          "(.vtu + .pvd time series, for ParaView; needs the extra 'vtk')")
    add_method_options(run)
    run.add_argument("--out", help="output folder (default: results/runs/<timestamp>-<problem>)")
    run.add_argument("--force", action="store_true",
                     help=f"run methods without a hard Courant limit above C = {SWEEP_CFL_MAX} "
                     "(recorded as a warning)")
    run.set_defaults(func=cmd_run)

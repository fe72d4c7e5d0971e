"""``harness validate``: the published plane-wave validation case (standard SPH)."""
from __future__ import annotations

from pathlib import Path

from methods import resolve_discretisation
from problems import get_problem

from ..study.single import execute
from .common import EXIT_DIVERGED


def cmd_validate(args) -> int:
    """Plane wave on its defaults (dx 0.05, h 0.10, dt 5e-7, 45 ms), standard SPH; writes
    plane-wave.csv/.json/.png into --out."""
    problem = get_problem("plane-wave")
    disc = resolve_discretisation(problem)
    _, failed = execute(problem, ["sph"], disc, list(problem.output_times), Path(args.out),
                        stem="plane-wave", maps=False)
    return EXIT_DIVERGED if failed else 0


def add_parser(sub) -> None:
    val = sub.add_parser("validate", help="the published plane-wave validation case (sph)")
    val.add_argument("--out", default="results/validation")
    val.set_defaults(func=cmd_validate)

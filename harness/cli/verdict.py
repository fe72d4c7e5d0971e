"""``harness verdict [--results DIR] [--out DIR]``: the verdict per problem, best against best."""
from __future__ import annotations

from pathlib import Path

from problems.exceptions import UsageError

from ..studies.verdict import write_verdict


def cmd_verdict(args) -> int:
    try:
        files = write_verdict(Path(args.results), Path(args.out))
    except (FileNotFoundError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    print("wrote " + ", ".join(str(Path(args.out) / f) for f in files))
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("verdict", help="per problem, each method family's cheapest variant to "
                       "each accuracy target, the winner and its factor (from the studies' rows)")
    p.add_argument("--results", default="results",
                   help="the results tree whose studies' runs.csv it reads (default: results)")
    p.add_argument("--out", default="results/verdict", help="output folder")
    p.set_defaults(func=cmd_verdict)

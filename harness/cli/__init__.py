"""Command line: one module per subcommand, argument handling only."""
from __future__ import annotations

import argparse
import sys

from problems.exceptions import UsageError

from . import anova, bench, dispersion, exact, list as list_cmd, plot_cost, report, run, study
from . import score, validate, verdict
from . import store as store_cmd
from .common import EXIT_DIVERGED, EXIT_INTERRUPTED, EXIT_USAGE

SUBCOMMANDS = (run, validate, study, report, plot_cost, anova, dispersion, bench, list_cmd,
               store_cmd, exact, score, verdict)


def make_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="harness", description="Benchmark SPH against FDTD for "
                                 "2D linear acoustics: run cases, studies, analyses.")
    sub = ap.add_subparsers(dest="command", required=True)
    for module in SUBCOMMANDS:
        module.add_parser(sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    try:
        return args.func(args)
    except UsageError as exc:
        print(f"harness: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


__all__ = ["main", "make_parser", "UsageError", "EXIT_USAGE", "EXIT_DIVERGED", "EXIT_INTERRUPTED"]

if __name__ == "__main__":
    sys.exit(main())

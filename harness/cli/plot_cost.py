"""``harness plot-cost DIR... --out PATH``: the accuracy-cost figure from studies' records."""
from __future__ import annotations

import sys
from pathlib import Path

from problems.exceptions import UsageError

from ..studies.cost import cost_figure, load_costs


def cmd_plot_cost(args) -> int:
    try:
        costs = load_costs([Path(d) for d in args.dirs])
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    if costs.empty:
        raise UsageError("no finished cases in " + ", ".join(args.dirs))
    shared = int((costs["concurrency"] > 1).sum())
    if shared:
        print(f"harness: warning: {shared} of {len(costs)} points were timed with other cases "
              "running beside them; their seconds are not comparable (use the cputime study's "
              "serial records)", file=sys.stderr)
    out = Path(args.out)
    files = cost_figure(costs, out)
    costs.to_csv(out.with_suffix(".csv"), index=False)
    print(f"wrote {', '.join(str(f) for f in files)}, {out.with_suffix('.csv')}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("plot-cost", help="eps_pre against wall-clock seconds from studies' "
                       "records (the accuracy-cost plane)")
    p.add_argument("dirs", nargs="+", metavar="DIR", help="study output folders (runs.csv)")
    p.add_argument("--out", default="results/cost/accuracy_cost",
                   help="figure path without extension (PNG and SVG, and a .csv of the points)")
    p.set_defaults(func=cmd_plot_cost)

"""``harness score``: another code's fields or probe histories scored by the suite's own norms,
appended to a scores file, and optionally drawn on a study's accuracy-cost and
error-against-dx figures (docs/usage.md)."""
from __future__ import annotations

import sys
from pathlib import Path

from problems.exceptions import UsageError

from ..analysis.outside import read_fields, read_probes
from ..output.tables import fmt_e, render
from ..studies.scored import check_joinable, inside, open_study, results_tree
from ..study.score import OutsideRun, add_scores, read_scores, score_rows, scored_points
from ..study.single import positive
from .exact import build_problem

DEFAULT_CSV = "scores.csv"


def cmd_score(args) -> int:
    problem, params = build_problem(args.problem, args.param)
    for name in ("seconds", "dx", "dt"):
        positive(name, getattr(args, name))
    if not (args.fields or args.probes):
        raise UsageError("nothing to score: give --fields FILE (x, y, t, p [u, v, rho]) and/or "
                         "--probes FILE (probe, t, p)")
    if not args.label.strip():
        raise UsageError("--label must name the run (it is the method column of the row)")
    out_csv = Path(args.out_csv)
    read_scores(out_csv)  # a file that is not a scores file is refused now, not after the work
    fig = None
    if args.study:
        fig = open_study(Path(args.study), problem)
        if args.out is None:
            raise UsageError("--study needs --out DIR: the redrawn figures never go into the "
                             "study's folder")
        if args.seconds is None:
            raise UsageError("--study draws the accuracy-cost figure: give the solver's "
                             "seconds (--seconds)")
        tree = results_tree(fig.folder)
        for what, path in (("--out", Path(args.out)), ("--out-csv", out_csv)):
            if inside(path, tree):
                raise UsageError(f"{what} {path} lies in {tree}, the results of the study: "
                                 "write the scores and figures elsewhere")
    elif args.out is not None:
        raise UsageError("--out is where --study's figures go; give --study DIR too")
    fields = read_fields(Path(args.fields), problem, args.dt, args.dx) if args.fields else None
    probes = read_probes(Path(args.probes), problem) if args.probes else None
    if fig is not None:
        check_joinable(fig, fields, probes)
    outside = fields or probes
    if fields and probes:
        fields.probes = probes.probes
        fields.warnings += probes.warnings
    for w in outside.warnings:
        print(f"harness: warning: {w}", file=sys.stderr)
    sources = "; ".join(f"{k}={v}" for k, v in (("fields", args.fields), ("probes", args.probes))
                        if v)
    run = OutsideRun(args.label.strip(), args.seconds, args.dx, args.dt, sources)
    rows = score_rows(problem, params, outside, run)
    _print(rows)
    scores, replaced = add_scores(out_csv, rows)
    note = f", {replaced} earlier row(s) of the same run replaced" if replaced else ""
    print(f"wrote {out_csv} ({len(scores)} rows{note})")
    if fig is not None:
        files = fig.draw(scored_points(scores, problem, params), Path(args.out))
        print(f"wrote {', '.join(str(f) for f in files)}")
    return 0


def _print(rows: list[dict]) -> None:
    cols = ["t", "n_error_points", "eps_pre", "eps_vel", "eps_rho", "eps_pre_max"]
    if any("probe_rms" in r for r in rows):
        cols += ["probe_rms", "probe_max"]
    body = [[f"{r['t']:.6g}", r["n_error_points"]]
            + [fmt_e(r.get(c), 4) for c in cols[2:]] for r in rows]
    print(render(cols, body, "text"))


def add_parser(sub) -> None:
    sc = sub.add_parser("score", help="score another code's fields or probe histories with "
                        "the suite's norms, beside a study's methods")
    sc.add_argument("--problem", required=True, help="the problem the run solved (harness list)")
    sc.add_argument("--param", action="append", metavar="NAME=VALUE",
                    help="a problem parameter (repeatable), as harness exact takes them")
    sc.add_argument("--fields", metavar="FILE", help="CSV or .npz with columns x, y, t, p and "
                    "optionally u, v, rho (and t_p, t_u, t_v, t_rho); t: output times")
    sc.add_argument("--probes", metavar="FILE", help="CSV or .npz with columns probe, t, p: "
                    "the p' histories at the problem's probes over its probe window")
    sc.add_argument("--label", required=True, help="the run's name in the row and figures")
    sc.add_argument("--seconds", type=float,
                    help="the solver's wall-clock seconds to the last time (for the cost plane)")
    sc.add_argument("--dx", type=float, help="the run's resolution in m (error against dx)")
    sc.add_argument("--dt", type=float, help="the run's time step in s: fields may then hold "
                    "sample times t_F within one step of their output time")
    sc.add_argument("--out-csv", default=DEFAULT_CSV, metavar="FILE",
                    help=f"scores file the rows are appended to (default {DEFAULT_CSV}; a row "
                    "of the same problem, label, dx and t is replaced)")
    sc.add_argument("--study", metavar="DIR", help="a study's output folder (e.g. "
                    "results/cputime): redraw its accuracy-cost and error-against-dx figures "
                    "with the scores file's points of this problem")
    sc.add_argument("--out", metavar="DIR", help="folder for the redrawn figures (with --study)")
    sc.set_defaults(func=cmd_score)

"""``harness anova FILE.csv --response COLUMN [--scale S] [--out DIR]``: the ANOVA [E27] of
27 L27 responses, printed and written as ``anova.csv`` and ``anova.md``."""
from __future__ import annotations

import math
from pathlib import Path

from problems.exceptions import UsageError

from ..analysis.anova_table import COLUMNS, markdown, significant, text_table
from ..analysis.design import anova, read_responses
from ..output.records import atomic_write_text


def add_parser(subparsers) -> None:
    """Register the ``anova`` subcommand."""
    p = subparsers.add_parser("anova", help="ANOVA of the 27 responses of an L27 study ([E27])")
    p.add_argument("file", help="CSV with 27 rows in L27 run order, or with a 'run' column 1..27")
    p.add_argument("--response", required=True, help="the column to analyse, e.g. eps_pre")
    p.add_argument("--scale", type=float, default=1.0,
                   help="multiply the response by this (e.g. 1e-3 for values in units of 1e-3)")
    p.add_argument("--out", default=".", help="folder for anova.csv and anova.md (default: .)")
    p.set_defaults(func=cmd_anova)


def cmd_anova(args) -> int:
    """Validate everything, then print the table and write anova.csv and anova.md."""
    if not (math.isfinite(args.scale) and args.scale > 0):
        raise UsageError(f"--scale must be a positive finite number, got {args.scale!r}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a folder")
    try:
        y = read_responses(args.file, args.response) * args.scale
        table = anova(y)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    title = f"{args.response} from {args.file}" + (f" (x {args.scale:g})" if args.scale != 1 else "")
    csv_text = table[COLUMNS].to_csv(index=False, float_format="%.10g")
    md_text = markdown(table, title)
    print(f"ANOVA of {title}\n{text_table(table)}")
    sig = significant(table)
    print(f"\nsignificant at the 5 % level: {', '.join(sig) if sig else 'none'}")
    atomic_write_text(out / "anova.csv", csv_text)
    atomic_write_text(out / "anova.md", md_text)
    print(f"wrote {out / 'anova.csv'}, {out / 'anova.md'}")
    return 0

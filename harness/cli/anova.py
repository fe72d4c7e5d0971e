"""``harness anova FILE.csv --response COLUMN [--scale S] [--out DIR]``: the SPEC §8 ANOVA of
27 L27 responses, printed and written as ``anova.csv`` and ``anova.md``."""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from ..analysis.design import anova, read_responses
from ..output.records import atomic_write_text

COLUMNS = ["source", "sum_sq", "dof", "mean_sq", "F", "p_value", "contribution_pct", "f_share_pct"]
ALPHA = 0.05
PCT_NOTE = ("contribution_pct is the standard percent contribution, 100 SS / SS_T (sums to 100 "
            "with Error); f_share_pct is 100 F / (sum of F over A, B, C, AB, AC, BC), the "
            "quantity the published tables list as percent contribution.")


def add_parser(subparsers) -> None:
    """Register the ``anova`` subcommand."""
    p = subparsers.add_parser("anova", help="ANOVA of the 27 responses of an L27 study (SPEC §8)")
    p.add_argument("file", help="CSV with 27 rows in L27 run order, or with a 'run' column 1..27")
    p.add_argument("--response", required=True, help="the column to analyse, e.g. eps_pre")
    p.add_argument("--scale", type=float, default=1.0,
                   help="multiply the response by this (e.g. 1e-3 for values in units of 1e-3)")
    p.add_argument("--out", default=".", help="folder for anova.csv and anova.md (default: .)")
    p.set_defaults(func=cmd_anova)


def _cells(df: pd.DataFrame) -> list[list[str]]:
    def fmt(v) -> str:
        if isinstance(v, str):
            return v
        if pd.isna(v):
            return ""
        return str(int(v)) if float(v).is_integer() and abs(v) < 1e6 else f"{v:.4g}"
    return [COLUMNS] + [[fmt(v) for v in row] for row in df[COLUMNS].itertuples(index=False)]


def text_table(df: pd.DataFrame) -> str:
    """The ANOVA table as aligned plain text."""
    cells = _cells(df)
    widths = [max(len(r[i]) for r in cells) for i in range(len(COLUMNS))]
    lines = ["  ".join(v.ljust(w) if i == 0 else v.rjust(w) for i, (v, w) in
                       enumerate(zip(r, widths))) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def significant(df: pd.DataFrame, alpha: float = ALPHA) -> list[str]:
    """Sources with p < alpha."""
    return df.loc[df["p_value"] < alpha, "source"].tolist()


def markdown(df: pd.DataFrame, title: str) -> str:
    """The ANOVA table in Markdown, with the significant sources and a note on the percents."""
    cells = _cells(df)
    rows = ["| " + " | ".join(r) + " |" for r in cells]
    rows.insert(1, "|" + "|".join(["---"] + ["---:"] * (len(COLUMNS) - 1)) + "|")
    sig = significant(df)
    return "\n".join([f"# ANOVA of {title}", "", *rows, "",
                      f"Significant at the 5 % level (p < {ALPHA}): "
                      f"{', '.join(sig) if sig else 'none'}.", "", PCT_NOTE, ""])


def cmd_anova(args) -> int:
    """Validate everything, then print the table and write anova.csv and anova.md."""
    from harness.cli import UsageError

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

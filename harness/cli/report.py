"""``harness report DIR``: rebuild a study's tables and figures from its stored records."""
from __future__ import annotations

from pathlib import Path

from problems.exceptions import UsageError

from ..studies import STUDIES
from ..study.report import report_study


def cmd_report(args) -> int:
    try:
        files = report_study(Path(args.dir), STUDIES)
    except (FileNotFoundError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    print(f"wrote {', '.join(str(Path(args.dir) / f) for f in files)}")
    return 0


def add_parser(sub) -> None:
    rep = sub.add_parser("report", help="rebuild a study's tables and figures from its records")
    rep.add_argument("dir", help="a study's output folder")
    rep.set_defaults(func=cmd_report)

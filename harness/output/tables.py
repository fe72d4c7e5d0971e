"""Small table helpers for study reports: Markdown rendering and least-squares log-log fits."""
from __future__ import annotations

import math
from collections.abc import Sequence

import pandas as pd

from .records import atomic_write_text, write_csv


def fmt_e(v: float, digits: int = 4) -> str:
    return "nan" if v is None or not math.isfinite(v) else f"{v:.{digits}e}"


def render(header: Sequence[str], rows: Sequence[Sequence[str]], style: str = "markdown",
           align: Sequence[str] | None = None) -> str:
    """A table of preformatted cells: ``style`` "markdown" (GitHub-flavoured; ``align`` gives
    each column's ``---`` / ``---:`` rule) or "text" (columns padded; ``align`` "l" / "r" per
    column, right by default); the one renderer of every table the suite prints or writes."""
    cells = [[str(c) for c in header]] + [[str(c) for c in r] for r in rows]
    if style == "markdown":
        rule = list(align) if align else ["---"] * len(header)
        lines = ["| " + " | ".join(r) + " |" for r in cells]
        lines.insert(1, "|" + "|".join(rule) + "|")
        return "\n".join(lines) + "\n"
    if style != "text":
        raise ValueError(f"unknown table style {style!r}; valid choices: markdown, text")
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    al = list(align) if align else ["r"] * len(header)
    lines = ["  ".join(v.ljust(w) if a == "l" else v.rjust(w) for v, w, a in zip(r, widths, al))
             for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def markdown(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table of preformatted cells."""
    return render(header, rows, "markdown")


def write_table(out, stem: str, df: pd.DataFrame, md: str, title: str = "") -> list[str]:
    """``<stem>.csv`` (tidy, full precision) and ``<stem>.md`` (formatted for reading)."""
    write_csv(out / f"{stem}.csv", df)
    atomic_write_text(out / f"{stem}.md", (f"## {title}\n\n" if title else "") + md)
    return [f"{stem}.csv", f"{stem}.md"]


def layout_label(delta: float) -> str:
    return "regular" if delta == 0 else f"{100 * delta:g}%"

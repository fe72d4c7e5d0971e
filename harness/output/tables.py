"""Small table helpers for study reports: Markdown rendering and least-squares log-log fits."""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from .records import atomic_write_text, write_csv


def fmt_e(v: float, digits: int = 4) -> str:
    return "nan" if v is None or not math.isfinite(v) else f"{v:.{digits}e}"


def markdown(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table of preformatted cells."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_table(out, stem: str, df: pd.DataFrame, md: str, title: str = "") -> list[str]:
    """``<stem>.csv`` (tidy, full precision) and ``<stem>.md`` (formatted for reading)."""
    write_csv(out / f"{stem}.csv", df)
    atomic_write_text(out / f"{stem}.md", (f"## {title}\n\n" if title else "") + md)
    return [f"{stem}.csv", f"{stem}.md"]


def loglog_slope(x, y) -> float:
    """Least-squares slope of log y against log x over the finite, positive points (nan if < 2)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if ok.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])


def layout_label(delta: float) -> str:
    return "regular" if delta == 0 else f"{100 * delta:g}%"

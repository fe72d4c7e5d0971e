"""The ANOVA table of an L27 study as the suite writes it: columns, formatting, significance."""
from __future__ import annotations

import pandas as pd

from ..output.tables import render

COLUMNS = ["source", "sum_sq", "dof", "mean_sq", "F", "p_value", "contribution_pct", "f_share_pct"]
ALPHA = 0.05
PCT_NOTE = ("contribution_pct is the standard percent contribution, 100 SS / SS_T (sums to 100 "
            "with Error); f_share_pct is 100 F / (sum of F over A, B, C, AB, AC, BC), the "
            "quantity the published tables list as percent contribution.")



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
    return render(cells[0], cells[1:], "text", ["l"] + ["r"] * (len(COLUMNS) - 1))


def significant(df: pd.DataFrame, alpha: float = ALPHA) -> list[str]:
    """Sources with p < alpha."""
    return df.loc[df["p_value"] < alpha, "source"].tolist()


def markdown(df: pd.DataFrame, title: str) -> str:
    """The ANOVA table in Markdown, with the significant sources and a note on the percents."""
    cells = _cells(df)
    rows = render(cells[0], cells[1:], "markdown", ["---"] + ["---:"] * (len(COLUMNS) - 1))
    sig = significant(df)
    return "\n".join([f"# ANOVA of {title}", "", rows.rstrip("\n"), "",
                      f"Significant at the 5 % level (p < {ALPHA}): "
                      f"{', '.join(sig) if sig else 'none'}.", "", PCT_NOTE, ""])

"""The one figure style of the suite: matplotlib set up once (Agg, stable SVG ids, a
colour-blind-safe cycle), log axes with readable ticks, maps cropped to where the field is."""
from __future__ import annotations

from pathlib import Path

import numpy as np

#: Okabe & Ito (2008), distinguishable under the common colour-vision deficiencies; "C0", "C1",
#: ... in a method's ``style`` index this cycle
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
#: diverging colour map for signed fields (blue-white-red, perceptually uniform)
DIVERGING = "RdBu_r"
#: sequential colour map for error magnitudes
SEQUENTIAL = "viridis"
#: markers of outside codes' points (``harness score``), one per label, drawn black and large:
#: never a method's style, so a reader tells them from the suite's own at a glance
SCORED_MARKERS = ("*", "P", "X", "h", "D", "p")


def scored_style(k: int) -> dict:
    """matplotlib style of the k-th outside code in a figure."""
    return {"color": "k", "marker": SCORED_MARKERS[k % len(SCORED_MARKERS)], "ms": 11,
            "mec": "k", "mfc": "#F0E442", "lw": 1.4, "ls": "-", "zorder": 5}


def pyplot():
    """matplotlib.pyplot with the suite's settings (imported lazily: runs need no display)."""
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams.update({
        "svg.hashsalt": "sph-acoustics-bench",  # stable SVG ids: same data, same bytes
        "axes.prop_cycle": matplotlib.cycler(color=list(PALETTE)),
        "figure.dpi": 100, "savefig.dpi": 130, "font.size": 9, "legend.fontsize": 7,
        "axes.titlesize": 9, "axes.labelsize": 9,
    })
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: Path, formats=("png",)) -> list[Path]:
    """Write the figure in each format (no creation date: the same data give the same bytes),
    every log axis with :func:`log_ticks` first."""
    for ax in fig.axes:
        log_ticks(ax)
    out = []
    for ext in formats:
        p = Path(path).with_suffix("." + ext)
        p.parent.mkdir(parents=True, exist_ok=True)
        meta = {"Date": None} if ext in ("svg", "pdf") else {}
        fig.savefig(p, bbox_inches="tight", metadata=meta)
        out.append(p)
    pyplot().close(fig)
    return out


def log_ticks(ax, axis: str = "both") -> None:
    """Readable ticks on log axes: decades labelled as powers of ten when the range spans more
    than a decade and a half and holds two of them, else 1-2-5 ticks labelled plainly; minor
    ticks never labelled (their labels are what overlap)."""
    from matplotlib import ticker

    for name in ("x", "y") if axis == "both" else (axis,):
        a = getattr(ax, f"{name}axis")
        if a.get_scale() != "log":
            continue
        lo, hi = sorted(getattr(ax, f"get_{name}lim")())
        decades = np.floor(np.log10(hi)) - np.ceil(np.log10(lo)) + 1 if lo > 0 else 2
        if lo <= 0 or (np.log10(hi / lo) > 1.5 and decades >= 2):
            a.set_major_locator(ticker.LogLocator(base=10, numticks=8))
            a.set_major_formatter(ticker.LogFormatterSciNotation(base=10))
        else:
            a.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0), numticks=12))
            a.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        a.set_minor_formatter(ticker.NullFormatter())


def field_extent(x: np.ndarray, y: np.ndarray, values: np.ndarray, fraction: float = 1e-3,
                 margin: float = 0.1) -> tuple[float, float, float, float]:
    """The box (x0, x1, y0, y1) holding every point where |value| exceeds ``fraction`` of the
    largest, widened by ``margin`` of its size: a map shows the field, not the empty domain."""
    v = np.abs(np.asarray(values, float))
    vmax = np.nanmax(v) if v.size else 0.0
    keep = v > fraction * vmax if vmax > 0 else np.ones(v.shape, bool)
    x0, x1, y0, y1 = x[keep].min(), x[keep].max(), y[keep].min(), y[keep].max()
    w, h = max(x1 - x0, 1e-12), max(y1 - y0, 1e-12)
    return x0 - margin * w, x1 + margin * w, y0 - margin * h, y1 + margin * h

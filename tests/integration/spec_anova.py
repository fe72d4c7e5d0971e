"""The L27 design and its ANOVA computed by hand from [E27] (docs/equations.md), in exact rational arithmetic.

Independent of :mod:`harness.analysis.design` (no import from it): the orthogonal array from
the (alpha, beta, gamma) table, ``CF = (sum Y)^2 / 27``, ``SS_k = sum_l K_kl^2 / 9 - CF``, the
factor/interaction/error columns, ``SS_T = sum (Y - mean)^2``, MS, F, p, both percentages.
``Fraction`` keeps the sums of squares exact, so nothing is lost to the cancellation in
``sum K^2 / 9 - CF`` however small a source is.
"""
from __future__ import annotations

from fractions import Fraction

from scipy import stats

#: column k (1..13): level (alpha a + beta b + gamma c) mod 3, a = r // 9, b = (r // 3) % 3, c = r % 3
COEFFS = {1: (1, 0, 0), 2: (0, 1, 0), 3: (1, 1, 0), 4: (2, 1, 0), 5: (0, 0, 1), 6: (1, 0, 1),
          7: (2, 0, 1), 8: (0, 1, 1), 9: (1, 1, 1), 10: (2, 1, 1), 11: (0, 2, 1), 12: (1, 2, 1),
          13: (2, 2, 1)}
SOURCES = {"A": (1,), "B": (2,), "C": (5,), "AB": (3, 4), "AC": (6, 7), "BC": (8, 11),
           "Error": (9, 10, 12, 13)}


def level(k: int, run: int) -> int:
    """Level (0, 1, 2) of column k in run r = 0..26."""
    a, b, c = run // 9, (run // 3) % 3, run % 3
    al, be, ga = COEFFS[k]
    return (al * a + be * b + ga * c) % 3


def anova(y) -> dict[str, dict]:
    """source -> {sum_sq, dof, mean_sq, F, p_value, contribution_pct, f_share_pct} (floats;
    None where the table has no entry). ``y``: 27 numbers in run order; decimal strings or
    floats (a float is taken at its exact binary value)."""
    y = [Fraction(v) for v in y]
    assert len(y) == 27
    cf = sum(y) ** 2 / 27
    ss = {k: sum(sum(y[r] for r in range(27) if level(k, r) == lv) ** 2 for lv in range(3)) / 9 - cf
          for k in COEFFS}
    mean = sum(y) / 27
    ss_t = sum((v - mean) ** 2 for v in y)
    assert sum(ss.values()) == ss_t  # [E27]: the 13 columns' SS add up to the total, exactly
    rows = {src: {"sum_sq": sum(ss[k] for k in cols), "dof": 2 * len(cols)}
            for src, cols in SOURCES.items()}
    ms_err = rows["Error"]["sum_sq"] / 8
    for src, r in rows.items():
        r["mean_sq"] = r["sum_sq"] / r["dof"]
        r["F"] = r["mean_sq"] / ms_err if src != "Error" else None
    f_sum = sum(r["F"] for s, r in rows.items() if s != "Error")
    out = {}
    for src, r in rows.items():
        F = r["F"]
        out[src] = {"sum_sq": float(r["sum_sq"]), "dof": r["dof"], "mean_sq": float(r["mean_sq"]),
                    "F": None if F is None else float(F),
                    "p_value": None if F is None else float(stats.f.sf(float(F), r["dof"], 8)),
                    "contribution_pct": float(100 * r["sum_sq"] / ss_t),
                    "f_share_pct": None if F is None else float(100 * F / f_sum)}
    out["Total"] = {"sum_sq": float(ss_t), "dof": 26, "mean_sq": None, "F": None,
                    "p_value": None, "contribution_pct": 100.0, "f_share_pct": None}
    return out

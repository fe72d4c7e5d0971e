"""The Taguchi study's L27(3^13) design and its ANOVA ([E27]). Pure statistics."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np
import pandas as pd
from scipy import stats

N_RUNS, N_COLS, N_LEVELS = 27, 13, 3

# (alpha, beta, gamma) of columns 1..13: level = (alpha a + beta b + gamma c) mod 3 ([E27]).
GENERATORS = ((1, 0, 0), (0, 1, 0), (1, 1, 0), (2, 1, 0), (0, 0, 1), (1, 0, 1), (2, 0, 1),
              (0, 1, 1), (1, 1, 1), (2, 1, 1), (0, 2, 1), (1, 2, 1), (2, 2, 1))
SOURCES = ("A", "B", "C", "AB", "AC", "BC")  # the effects; "Error" and "Total" follow them


def l27_array() -> np.ndarray:
    """The 27 x 13 array of levels 0..2, generated from the rule of [E27] (run r = 9a + 3b + c)."""
    r = np.arange(N_RUNS)
    abc = np.stack([r // 9, (r // 3) % 3, r % 3], axis=1)
    return (abc @ np.array(GENERATORS).T) % N_LEVELS


def _frozen(d: Mapping) -> Mapping:
    return MappingProxyType(dict(d))


@dataclass(frozen=True, eq=False)
class L27Design:
    """An L27(3^13) design: level array, sources -> 1-based columns, and factor levels.

    Defaults are the Taguchi study [E27] (plane wave): A = dx, B = h, C = dt.
    """

    array: np.ndarray = field(default_factory=l27_array)
    columns: Mapping[str, tuple[int, ...]] = field(default_factory=lambda: {
        "A": (1,), "B": (2,), "C": (5,), "AB": (3, 4), "AC": (6, 7), "BC": (8, 11),
        "Error": (9, 10, 12, 13)})
    levels: Mapping[str, tuple[float, float, float]] = field(default_factory=lambda: {
        "A": (0.07, 0.06, 0.05), "B": (0.06, 0.08, 0.10), "C": (5e-5, 5e-6, 5e-7)})
    names: Mapping[str, str] = field(default_factory=lambda: {"A": "dx", "B": "h", "C": "dt"})

    def __post_init__(self) -> None:
        arr = np.array(self.array, dtype=int)
        if arr.shape != (N_RUNS, N_COLS) or not np.isin(arr, range(N_LEVELS)).all():
            raise ValueError("the design array must be 27 x 13 with levels 0, 1, 2")
        used = sorted(c for cols in self.columns.values() for c in cols)
        if used != list(range(1, N_COLS + 1)) or set(self.columns) != {*SOURCES, "Error"}:
            raise ValueError(f"columns must assign 1..13 once each to {', '.join(SOURCES)}, Error")
        for f in ("A", "B", "C"):
            if len(self.columns[f]) != 1 or len(self.levels.get(f, ())) != N_LEVELS:
                raise ValueError(f"factor {f} needs one column and three levels")
        arr.setflags(write=False)
        object.__setattr__(self, "array", arr)
        for name in ("columns", "levels", "names"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    def factor_levels(self, factor: str) -> np.ndarray:
        """Level index (0..2) of a main factor in each of the 27 runs."""
        if factor not in self.levels:
            raise ValueError(f"unknown factor {factor!r}; valid choices: {', '.join(self.levels)}")
        return self.array[:, self.columns[factor][0] - 1]

    def runs(self) -> pd.DataFrame:
        """The 27 runs: run (1..27), level indices A, B, C and the factor values (dx, h, dt)."""
        df = pd.DataFrame({"run": np.arange(1, N_RUNS + 1)})
        for f in self.levels:
            df[f] = self.factor_levels(f)
        for f, vals in self.levels.items():
            df[self.names.get(f, f)] = np.asarray(vals, dtype=float)[df[f]]
        return df


def _check_y(y) -> np.ndarray:
    try:
        arr = np.asarray(y, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError("the response must be 27 numbers, one per L27 run") from None
    if arr.size != N_RUNS or not np.isfinite(arr).all():
        raise ValueError(f"the response must be 27 finite numbers (one per L27 run), "
                         f"got {arr.size} value(s), {int((~np.isfinite(arr)).sum())} not finite")
    return arr


def column_ss(y, design: L27Design = L27Design()) -> np.ndarray:
    """SS_k = sum_l K_kl^2 / 9 - CF of each of the 13 columns ([E27]).

    Computed on y - mean(y): the same sums of squares, without cancellation (CF is then ~0).
    """
    y = _check_y(y)
    y = y - y.mean()
    cf = y.sum() ** 2 / N_RUNS
    k = np.stack([np.bincount(design.array[:, j], weights=y, minlength=N_LEVELS)
                  for j in range(N_COLS)])
    return (k**2).sum(axis=1) / (N_RUNS // N_LEVELS) - cf


def anova(y, design: L27Design = L27Design()) -> pd.DataFrame:
    """ANOVA of a response over the 27 runs ([E27]).

    Rows A, B, C, AB, AC, BC, Error, Total. A factor's SS is its column's (2 dof), an
    interaction's the sum of its two columns (4 dof), Error pools columns 9, 10, 12, 13 (8 dof).
    ``MS = SS/dof``, ``F = MS/MS_error``, ``p_value = P(F(dof, 8) > F)``.

    Two "percent" columns:
      * ``contribution_pct`` = 100 SS / SS_T, the standard percent contribution (sums to 100
        with Error);
      * ``f_share_pct`` = 100 F / (sum of F over the six sources), what the published tables
        list as "percent contribution".
    """
    y = _check_y(y)
    ss_col = column_ss(y, design)
    rows = []
    for src in (*SOURCES, "Error"):
        cols = design.columns[src]
        rows.append({"source": src, "sum_sq": ss_col[[c - 1 for c in cols]].sum(),
                     "dof": (N_LEVELS - 1) * len(cols)})
    ss_t = float(((y - y.mean()) ** 2).sum())
    rows.append({"source": "Total", "sum_sq": ss_t, "dof": N_RUNS - 1})
    df = pd.DataFrame(rows)
    df["mean_sq"] = df["sum_sq"] / df["dof"]
    df.loc[df["source"] == "Total", "mean_sq"] = np.nan
    eff = df["source"].isin(SOURCES)
    ms_err = df.loc[df["source"] == "Error", "mean_sq"].item()
    err_dof = df.loc[df["source"] == "Error", "dof"].item()
    with np.errstate(divide="ignore", invalid="ignore"):
        df["F"] = np.where(eff, df["mean_sq"] / ms_err, np.nan)
        df["p_value"] = np.where(eff, stats.f.sf(df["F"], df["dof"], err_dof), np.nan)
        df["contribution_pct"] = 100.0 * df["sum_sq"] / ss_t
        df["f_share_pct"] = np.where(eff, 100.0 * df["F"] / df.loc[eff, "F"].sum(), np.nan)
    return df


def two_way_means(y, design: L27Design = L27Design(), f1: str = "A",
                  f2: str = "B") -> pd.DataFrame:
    """3 x 3 table of mean Y per level pair: index = f1 values, columns = f2 values ([E27])."""
    y = _check_y(y)
    l1, l2 = design.factor_levels(f1), design.factor_levels(f2)
    if f1 == f2:
        raise ValueError("two_way_means needs two different factors")
    sums = np.zeros((N_LEVELS, N_LEVELS))
    counts = np.zeros((N_LEVELS, N_LEVELS))
    np.add.at(sums, (l1, l2), y)
    np.add.at(counts, (l1, l2), 1)
    return pd.DataFrame(sums / counts,
                        index=pd.Index(design.levels[f1], name=design.names.get(f1, f1)),
                        columns=pd.Index(design.levels[f2], name=design.names.get(f2, f2)))


def optimum(y, design: L27Design = L27Design(), f1: str = "A",
            f2: str = "B") -> tuple[float, float, float]:
    """(f1 value, f2 value, mean Y) of the level pair with the smallest mean (smaller is better)."""
    table = two_way_means(y, design, f1, f2)
    i, j = np.unravel_index(np.argmin(table.to_numpy()), table.shape)
    return float(table.index[i]), float(table.columns[j]), float(table.iat[i, j])


def read_responses(path: str | Path, response: str) -> np.ndarray:
    """The named response of the 27 runs from a CSV ('#' lines are comments), in L27 run order.

    Rows are taken in run order, or sorted by a ``run`` column (1..27, each once) if present.
    """
    path = Path(path)
    try:
        df = pd.read_csv(path, comment="#")
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ValueError(f"{path}: cannot read as CSV ({exc})") from None
    if response not in df.columns:
        raise ValueError(f"{path}: no column {response!r}; available columns: "
                         f"{', '.join(map(str, df.columns)) or '(none)'}")
    if len(df) != N_RUNS:
        raise ValueError(f"{path}: expected 27 data rows (one per L27 run), found {len(df)}")
    if "run" in df.columns:
        run = pd.to_numeric(df["run"], errors="coerce")
        if run.isna().any() or (run != run.round()).any():
            raise ValueError(f"{path}: column 'run' must hold the integers 1..27")
        bad = sorted(set(run[(run < 1) | (run > N_RUNS)].astype(int)))
        dup = sorted(set(run[run.duplicated()].astype(int)))
        if bad or dup:
            raise ValueError(f"{path}: column 'run' must hold 1..27 once each; "
                             f"out of range: {bad or 'none'}, duplicated: {dup or 'none'}")
        df = df.assign(run=run.astype(int)).sort_values("run", kind="stable")
    y = pd.to_numeric(df[response], errors="coerce").to_numpy(dtype=float)
    if not np.isfinite(y).all():
        where = (df["run"] if "run" in df.columns else pd.Series(np.arange(1, N_RUNS + 1)))
        bad_runs = where.to_numpy()[~np.isfinite(y)].tolist()
        raise ValueError(f"{path}: column {response!r} must hold 27 finite numbers; "
                         f"missing or not a finite number in run(s) {bad_runs}")
    return y

"""An outside code's run scored by the suite's own norms (``harness score``, docs/usage.md):
eps_pre, eps_vel, eps_rho and their max variants [E24] by :func:`error_norms`, the probe
errors [E44] by :func:`probe_errors`, as rows in the columns of a study's ``runs.csv``, kept in
the user's own scores file (one row per output time, as a study's records)."""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from problems import Problem
from problems.exceptions import UsageError

from .. import __version__
from ..analysis.candidate_norms import COLUMNS as CANDIDATE_COLUMNS
from ..analysis.candidate_norms import candidate_norms
from ..analysis.norms import error_norms, probe_errors
from ..analysis.relative import relative_error
from ..analysis.outside import Outside
from ..output.records import write_csv
from .case import EPS_KEYS

#: what identifies a row of a scores file: scoring the same again replaces it
ROW_KEY = ("problem", "problem_params", "method", "dx", "t")
#: the columns a scores file must have to be added to (and its points drawn from)
SCORE_COLUMNS = ROW_KEY + ("case", "status", "wall_s", "eps_pre")
#: the keys each field's norms fill, dropped when the outside run does not give that field
FIELD_KEYS = {"u": ("eps_vel", "eps_vel_max"), "rho": ("eps_rho", "eps_rho_max")}


@dataclass(frozen=True)
class OutsideRun:
    """What the user states of the run: its label (the ``method`` column), the solver's
    wall-clock seconds to the last time, and its resolution: dx (m) and dt (s), if known."""

    label: str
    seconds: float | None = None
    dx: float | None = None
    dt: float | None = None
    sources: str = ""


def problem_params(problem: Problem, params: dict) -> str:
    """The parameters given for the problem, as the canonical JSON a scores file keeps."""
    return json.dumps(dict(sorted(params.items())), sort_keys=True)


def _nan(v: float | None) -> float:
    return math.nan if v is None else float(v)


def _base_row(problem: Problem, params: str, run: OutsideRun) -> dict:
    """The columns a study's rows have before the norms, filled with what is known."""
    dx, dt = _nan(run.dx), _nan(run.dt)
    ident = json.dumps([problem.name, params, run.label, run.dx])
    key = hashlib.sha256(ident.encode()).hexdigest()[:20]
    return {"case": f"score-{key}", "status": "done", "problem": problem.name,
            "problem_params": params, "method": run.label, "layout": "", "delta": math.nan,
            "seed": math.nan, "dx": dx, "h": math.nan, "h_ratio": math.nan, "dt": dt,
            "cfl": problem.max_sound_speed * dt / dx}


def _cost(run: OutsideRun) -> dict:
    # the outside code's seconds cannot be split by phase: all of them are booked as stepping,
    # so the figures read them as they read a suite case's solver seconds
    s = _nan(run.seconds)
    return {"wall_s": s, "cpu_s": math.nan, "wall_setup_s": 0.0 if run.seconds else math.nan,
            "wall_neighbour_s": 0.0 if run.seconds else math.nan, "wall_step_s": s,
            "steps": math.nan}


def score_rows(problem: Problem, params: dict, outside: Outside, run: OutsideRun) -> list[dict]:
    """One row per output time of the outside fields (their norms over the problem's error
    region), the probe errors on the rows at or after the probe window's end (on a row of its
    own at the last output time when no fields are there), in the columns of ``runs.csv``."""
    pjson = problem_params(problem, params)
    base = _base_row(problem, pjson, run)
    rows = []
    for t in sorted(outside.fields):
        f = outside.fields[t]
        norms = error_norms(problem, f)
        for name, keys in FIELD_KEYS.items():
            if name not in outside.given:
                norms.update({k: math.nan for k in keys})
        row = {**base, "t": t, "t_actual": f.p.t, "n_points": int(f.p.x.size), **norms,
               "diverged": False, "error": ""}
        row["eps_rel"] = relative_error(row, problem)
        rows.append(row)
    if outside.probes is not None:
        scores, _ = probe_errors(problem, outside.probes, 1.0)
        end = problem.probe_window[1]
        after = [r for r in rows if r["t"] >= end * (1 - 1e-12)]
        if not after:
            last = float(problem.output_times[-1])
            after = [{**base, "t": last, "t_actual": math.nan, "n_points": 0,
                      "n_error_points": 0, **{k: math.nan for k in EPS_KEYS},
                      "diverged": False, "error": ""}]
            rows.append(after[0])
        for r in after:
            r.update(scores)
    for r in rows:
        r.update(_cost(run))
        if run.dx and r["n_error_points"]:
            r.update(candidate_norms(r, problem))
        else:
            r.update({k: math.nan for k in CANDIDATE_COLUMNS})
        r.update(code_version=f"harness score {__version__}", numba_threads=math.nan,
                 concurrency=math.nan, scored_from=run.sources)
    return rows


def read_scores(path: Path) -> pd.DataFrame:
    """A scores file (empty when it does not exist yet); one that is not a scores file is
    refused, before any work."""
    path = Path(path)
    if not path.exists():
        return pd.DataFrame(columns=list(SCORE_COLUMNS))
    try:
        df = pd.read_csv(path, dtype={"problem_params": str, "method": str})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, OSError) as exc:
        raise UsageError(f"--out-csv {path}: not a readable CSV ({exc})") from None
    missing = [c for c in SCORE_COLUMNS if c not in df.columns]
    if missing:
        raise UsageError(f"--out-csv {path} is not a scores file of harness score (it lacks "
                         f"{', '.join(missing)}); name a new file or one it wrote")
    return df


def _keys(df: pd.DataFrame) -> list[str]:
    # repr keeps every digit of dx and t, and makes NaN (no dx given) equal to NaN
    return [repr((r.problem, str(r.problem_params), str(r.method), float(r.dx), float(r.t)))
            for r in df[list(ROW_KEY)].itertuples(index=False)]


def add_scores(path: Path, rows: list[dict]) -> tuple[pd.DataFrame, int]:
    """Append the rows to the scores file, replacing the rows of the same problem, parameters,
    label, dx and time; returns the file's rows and how many were replaced."""
    old = read_scores(path)
    new = pd.DataFrame(rows)
    new["problem_params"] = new["problem_params"].astype(str)
    if len(old):
        old["problem_params"] = old["problem_params"].fillna("{}").astype(str)
        clash = np.isin(_keys(old), _keys(new))
        replaced = int(clash.sum())
        old = old[~clash]
        df = pd.concat([old, new], ignore_index=True) if len(old) else new
    else:
        df, replaced = new, 0
    write_csv(Path(path), df)
    return df, replaced


def scored_points(scores: pd.DataFrame, problem: Problem, params: dict) -> pd.DataFrame:
    """The points a figure draws from a scores file: its rows of this problem and parameters,
    as label, dx, t, wall_s, eps_pre, probe_rms."""
    pjson = problem_params(problem, params)
    s = scores[(scores["problem"] == problem.name)
               & (scores["problem_params"].fillna("{}").astype(str) == pjson)]
    out = pd.DataFrame({"label": s["method"].astype(str), "problem": s["problem"],
                        "dx": s["dx"].astype(float), "t": s["t"].astype(float),
                        "wall_s": s["wall_s"].astype(float),
                        "eps_pre": s["eps_pre"].astype(float)})
    out["probe_rms"] = s["probe_rms"].astype(float) if "probe_rms" in s else np.nan
    return out.reset_index(drop=True)

"""``harness exact``: a problem's exact p', u, v, rho' at given points and times, as CSV, so
that other codes can be scored against the suite's reference solutions."""
from __future__ import annotations

import dataclasses
import io
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from problems import PROBLEMS, Problem
from problems.exceptions import UsageError

from .common import floats


def parse_points(text: str) -> tuple[np.ndarray, np.ndarray]:
    """``x,y;x,y;...`` or the path of a CSV file with columns x and y (or two unnamed ones)."""
    path = Path(text)
    if path.is_file():
        df = pd.read_csv(path)
        if {"x", "y"} <= set(df.columns):
            x, y = df["x"], df["y"]
        elif df.shape[1] == 2:
            df = pd.read_csv(path, header=None)
            x, y = df[0], df[1]
        else:
            raise UsageError(f"--points file {text}: needs columns x and y (found "
                             f"{', '.join(map(str, df.columns))})")
        try:
            x, y = np.asarray(x, float), np.asarray(y, float)
        except ValueError:
            raise UsageError(f"--points file {text}: x and y must be numbers") from None
    else:
        try:
            pairs = [tuple(float(v) for v in p.split(",")) for p in text.split(";") if p.strip()]
        except ValueError:
            raise UsageError(f"--points: not a file and not 'x,y;x,y;...': {text!r}") from None
        if not pairs or any(len(p) != 2 for p in pairs):
            raise UsageError(f"--points: expected 'x,y;x,y;...' (or a CSV file), got {text!r}")
        x, y = (np.array(v, float) for v in zip(*pairs))
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise UsageError("--points must be finite numbers")
    return x, y


def parse_params(cls: type, items: list[str]) -> dict:
    """``name=value`` pairs for the problem's dataclass fields; unknown names list the valid
    ones."""
    valid = {f.name: f for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else {}
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or name not in valid:
            raise UsageError(f"--param {item!r}: expected name=value with a name of "
                             f"{cls.name}'s parameters: {', '.join(valid) or '(none)'}")
        default = valid[name].default
        try:
            out[name] = type(default)(value) if isinstance(default, (int, float, str)) else float(value)
        except ValueError:
            raise UsageError(f"--param {name}: {value!r} is not a {type(default).__name__}") from None
    return out


def exact_table(problem, x: np.ndarray, y: np.ndarray, times: list[float]) -> pd.DataFrame:
    """One row per point and time: t, x, y, p, u, v, rho, and whether the point is in the
    problem's error region then (where the suite scores its own runs)."""
    parts = []
    for t in times:
        e = problem.exact(x, y, t)
        parts.append(pd.DataFrame({"t": t, "x": x, "y": y, "p": e.p, "u": e.u, "v": e.v,
                                   "rho": e.rho,
                                   "in_error_region": problem.error_region(x, y, t)}))
    return pd.concat(parts, ignore_index=True)


def build_problem(name: str, items: list[str] | None) -> tuple[Problem, dict]:
    """The problem ``--problem NAME --param k=v ...`` names, and the parameters given."""
    if name not in PROBLEMS:
        raise UsageError(f"unknown problem {name!r}; valid choices: {', '.join(PROBLEMS)}")
    cls = PROBLEMS.get(name)
    params = parse_params(cls, items)
    try:
        return cls(**params), params
    except (TypeError, ValueError) as exc:
        raise UsageError(f"{name}: {exc}") from None


def cmd_exact(args) -> int:
    problem, _ = build_problem(args.problem, args.param)
    x, y = parse_points(args.points)
    times = args.times if args.times else list(problem.output_times)
    if any(not (math.isfinite(t) and t >= 0) for t in times):
        raise UsageError(f"--times must be finite and >= 0, got {times}")
    df = exact_table(problem, x, y, times)
    buf = io.StringIO()
    df.to_csv(buf, index=False)  # shortest round-trip repr: every digit of float64
    if args.out in (None, "-"):
        sys.stdout.write(buf.getvalue())
    else:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(buf.getvalue())
        print(f"wrote {args.out} ({len(df)} rows)")
    return 0


def add_parser(sub) -> None:
    ex = sub.add_parser("exact", help="a problem's exact solution at given points and times, as "
                        "CSV (to score other codes)")
    ex.add_argument("--problem", required=True, help=f"one of: {', '.join(PROBLEMS)}")
    ex.add_argument("--points", required=True,
                    help="'x,y;x,y;...' (m) or a CSV file with columns x and y")
    ex.add_argument("--times", type=floats,
                    help="times (s), comma-separated (default: the problem's output times)")
    ex.add_argument("--param", action="append", metavar="NAME=VALUE",
                    help="a problem parameter (repeatable), e.g. --param theta=15")
    ex.add_argument("--out", help="CSV file to write (default: standard output)")
    ex.set_defaults(func=cmd_exact)

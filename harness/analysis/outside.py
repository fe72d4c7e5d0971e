"""Another code's output as the suite's types (``harness score``, docs/usage.md): field
snapshots (columns ``x, y, t, p`` and optionally ``u, v, rho``) and probe histories
(``probe, t, p``) read from CSV or ``.npz``, checked against a problem before any exact solution
is evaluated, and returned as :class:`~methods.base.Fields` per output time and one
:class:`~methods.base.ProbeSeries`, which the suite's own norms then score.

A fields row is one point at one output time ``t``. In a CSV a field's cell may be left empty
where that field is not sampled (staggered grids: p' at cell centres, u and v on faces); a
column ``t_p``, ``t_u``, ``t_v`` or ``t_rho`` gives the time the field's values hold when it is
not the output time itself (a step that does not land on it, a leapfrog's velocities half a
step off), within one time step ``dt`` of it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from methods.base import Fields, ProbeSeries, Samples
from problems import Problem
from problems.exceptions import UsageError

FIELDS = ("p", "u", "v", "rho")
SAMPLE_TIMES = tuple(f"t_{f}" for f in FIELDS)
FIELD_COLUMNS = ("x", "y", "t") + FIELDS + SAMPLE_TIMES
PROBE_COLUMNS = ("probe", "t", "p")
#: a ``t`` within this relative distance of an output time names it: times printed with six
#: significant digits or more are matched, and the exact solution is then taken at the output
#: time itself, not at its rounded print
TIME_MATCH = 1e-5
#: a field with fewer points than this in the error region at one time is not scored: an RMS
#: over a handful of points says nothing about the field
MIN_REGION_POINTS = 25
#: points this far (relative to the domain's size) outside the domain or inside a solid are
#: round-off in the writer's coordinates, not misplaced points
GEOMETRY_TOL = 1e-9


@dataclass
class Table:
    """A read table: each column's values (float, or str for probe names), which cells hold a
    value (False: an empty CSV cell), and the CSV line of each row for messages."""

    path: Path
    values: dict[str, np.ndarray]
    present: dict[str, np.ndarray]
    lines: np.ndarray
    kind: str  # "CSV" or "npz"

    @property
    def columns(self) -> list[str]:
        return list(self.values)

    def __len__(self) -> int:
        return self.lines.size


@dataclass
class Outside:
    """An outside run checked against its problem: the fields at each output time it gives
    (``given``: the fields it has, in order), the probe histories, and warnings to print."""

    fields: dict[float, Fields] = field(default_factory=dict)
    given: tuple[str, ...] = ()
    probes: ProbeSeries | None = None
    warnings: list[str] = field(default_factory=list)


def _refuse(problem: Problem, path: Path, text: str) -> UsageError:
    return UsageError(f"{problem.name}: {path}: {text}")


def read_table(path: Path, problem: Problem, text_columns: tuple[str, ...] = ()) -> Table:
    """A CSV or ``.npz`` file as columns; ``text_columns`` are read as text (probe names), every
    other column as numbers. A cell that is not a number is refused, naming its line."""
    path = Path(path)
    if not path.is_file():
        raise _refuse(problem, path, "no such file")
    if path.suffix.lower() == ".npz":
        return _read_npz(path, problem, text_columns)
    try:
        # only an empty cell is missing: "nan" or "NA" written out stays text, to be refused
        df = pd.read_csv(path, keep_default_na=False, na_values=[""],
                         dtype={c: str for c in text_columns}, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise _refuse(problem, path, f"not a readable CSV ({exc})") from None
    df.columns = [str(c).strip() for c in df.columns]
    values, present = {}, {}
    for c in df.columns:
        s = df[c]
        present[c] = s.notna().to_numpy()
        if c in text_columns:
            values[c] = s.fillna("").astype(str).str.strip().to_numpy()
            continue
        num = pd.to_numeric(s, errors="coerce").to_numpy(dtype=float)
        bad = present[c] & ~np.isfinite(num)
        if bad.any():
            k = int(np.argmax(bad))
            raise _refuse(problem, path, f"column {c}, line {k + 2}: {s.iloc[k]!r} is not a finite "
                          f"number ({int(bad.sum())} such cells; NaN and infinite values are "
                          "refused: leave a cell empty where a field is not sampled)")
        values[c] = num
    return Table(path, values, present, np.arange(len(df)) + 2, "CSV")


def _read_npz(path: Path, problem: Problem, text_columns: tuple[str, ...]) -> Table:
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise _refuse(problem, path, f"not a readable .npz ({exc})") from None
    sizes = {k: a.size for k, a in arrays.items()}
    if any(a.ndim != 1 for a in arrays.values()) or len(set(sizes.values())) > 1:
        raise _refuse(problem, path, "every array must be one-dimensional and of one length "
                      f"(one entry per row); found sizes {sizes}")
    values, present = {}, {}
    for k, a in arrays.items():
        present[k] = np.ones(a.size, dtype=bool)  # an array has no empty cells
        if k in text_columns:
            values[k] = a.astype(str)
            continue
        if not (np.issubdtype(a.dtype, np.number) and not np.iscomplexobj(a)):
            raise _refuse(problem, path, f"array {k} holds {a.dtype}, not real numbers")
        v = a.astype(float)
        bad = ~np.isfinite(v)
        if bad.any():
            raise _refuse(problem, path, f"array {k}: {int(bad.sum())} NaN or infinite values "
                          f"(first at row {int(np.argmax(bad))}); they are refused")
        values[k] = v
    n = next(iter(sizes.values()), 0)
    return Table(path, values, present, np.arange(n), "npz")


def _where(t: Table, rows: np.ndarray) -> str:
    """The first offending row, as the user finds it in the file."""
    k = int(np.flatnonzero(rows)[0])
    return f"{'line' if t.kind == 'CSV' else 'row'} {int(t.lines[k])}"


def _require(problem: Problem, t: Table, need: tuple[str, ...], full: tuple[str, ...],
             what: str, optional: tuple[str, ...] = ()) -> None:
    """Refuse a table without every column of ``need``, or with an empty cell in a column of
    ``full``."""
    missing = [c for c in need if c not in t.values]
    if missing:
        opt = f" (and optionally {', '.join(optional)})" if optional else ""
        raise _refuse(problem, t.path, f"missing column(s) {', '.join(missing)}: {what} need "
                      f"columns {', '.join(need)}{opt}; found {', '.join(t.columns) or 'none'}")
    if not len(t):
        raise _refuse(problem, t.path, "no rows")
    for c in full:
        if not t.present[c].all():
            raise _refuse(problem, t.path, f"column {c} is empty at {_where(t, ~t.present[c])}; "
                          f"{what} need a {c} on every row")


def _check_places(problem: Problem, t: Table, x: np.ndarray, y: np.ndarray, what: str,
                  dx: float | None = None) -> None:
    """Refuse points outside the domain (by more than half a cell ``dx``: a cell-centred
    grid's outer faces lie there) or inside a solid, naming the first and the count."""
    d = problem.domain
    tol = GEOMETRY_TOL * max(d.xmax - d.xmin, d.ymax - d.ymin)
    margin = tol + (0.5 * dx * (1 + GEOMETRY_TOL) if dx else 0.0)
    out = ((x < d.xmin - margin) | (x > d.xmax + margin) | (y < d.ymin - margin)
           | (y > d.ymax + margin))
    if out.any():
        k = int(np.argmax(out))
        cells = f" by more than half a cell (--dx {dx:g})" if dx else ""
        raise _refuse(problem, t.path, f"{int(out.sum())} {what} outside the domain "
                      f"[{d.xmin:g}, {d.xmax:g}] x [{d.ymin:g}, {d.ymax:g}] m{cells} (first at "
                      f"{_where(t, out)}: x = {x[k]:g}, y = {y[k]:g})")
    if problem.geometry.obstacles:
        solid = problem.geometry.distance_to_solid(x, y) < -tol  # on the surface is fluid
        if solid.any():
            k = int(np.argmax(solid))
            raise _refuse(problem, t.path, f"{int(solid.sum())} {what} inside a solid (first at "
                          f"{_where(t, solid)}: x = {x[k]:g}, y = {y[k]:g}); the fields live in "
                          "the fluid only: leave out the points of the obstacles")


def _output_time(problem: Problem, t: Table, times: np.ndarray) -> np.ndarray:
    """Each row's output time (the nearest one, which ``t`` must name to TIME_MATCH)."""
    outs = np.array(problem.output_times, dtype=float)
    k = np.argmin(np.abs(times[:, None] - outs[None, :]), axis=1)
    bad = np.abs(times - outs[k]) > TIME_MATCH * outs[k]
    if bad.any():
        wrong = sorted(set(times[bad].tolist()))
        raise _refuse(problem, t.path, f"t = {', '.join(f'{v:.9g}' for v in wrong[:5])} s "
                      f"({_where(t, bad)}) {'is' if len(wrong) == 1 else 'are'} not among the "
                      f"output times of {problem.name}: "
                      f"{', '.join(repr(v) for v in problem.output_times)} s")
    return outs[k]


def read_fields(path: Path, problem: Problem, dt: float | None = None,
                dx: float | None = None) -> Outside:
    """A fields table checked against ``problem``: every refusal of docs/usage.md before any
    exact solution is evaluated. The outside code's time step ``dt`` bounds how far a sample
    time ``t_F`` may lie from its output time, its cell size ``dx`` how far outside the
    domain its points may lie (half a cell)."""
    t = read_table(path, problem)
    _require(problem, t, ("x", "y", "t", "p"), ("x", "y", "t"), "fields",
             optional=FIELD_COLUMNS[4:])
    out = Outside()
    unknown = [c for c in t.columns if c not in FIELD_COLUMNS]
    if unknown:
        out.warnings.append(f"{t.path}: column(s) {', '.join(unknown)} ignored (fields are "
                            f"read from {', '.join(FIELD_COLUMNS)})")
    if ("u" in t.values) != ("v" in t.values):
        raise _refuse(problem, t.path, "give both velocity components u and v, or neither "
                      "(eps_vel [E24] takes both)")
    given = tuple(f for f in FIELDS if f in t.values)
    for c in SAMPLE_TIMES:
        if c in t.values and c[2:] not in given:
            raise _refuse(problem, t.path, f"column {c} without column {c[2:]}")
    empty = ~np.any([t.present[f] for f in given], axis=0)
    if empty.any():
        raise _refuse(problem, t.path, f"{int(empty.sum())} rows hold no field value (first at "
                      f"{_where(t, empty)})")
    x, y = t.values["x"], t.values["y"]
    _check_places(problem, t, x, y, "points", dx)
    tout = _output_time(problem, t, t.values["t"])
    shared: list[tuple[np.ndarray, float, np.ndarray, np.ndarray]] = []
    for to in np.unique(tout):
        at = tout == to
        samples = {}
        for f in given:
            rows = at & t.present[f]
            ts = _sample_time(problem, t, f, rows, float(to), dt)
            region = problem.error_region(x[rows], y[rows], ts)
            n = int(np.sum(region))
            if n < MIN_REGION_POINTS:
                raise _refuse(problem, t.path, f"at t = {to:g} s only {n} points of {f} lie in "
                              f"{problem.name}'s error region (of {int(rows.sum())} given); "
                              f"scoring needs at least {MIN_REGION_POINTS}")
            xy = np.stack([x[rows], y[rows]], axis=1)
            if np.unique(xy, axis=0).shape[0] < xy.shape[0]:
                raise _refuse(problem, t.path, f"at t = {to:g} s some points of {f} are given "
                              "twice; give each point once per field and time")
            samples[f] = _samples(shared, rows, ts, x, y, t.values[f][rows])
        # a field not given stands in with p's samples (its norms are dropped later), so the
        # suite's own error_norms scores the others unchanged
        fill = samples["p"]
        out.fields[float(to)] = Fields(step=-1, t=float(to), p=samples["p"],
                                       u=samples.get("u", fill), v=samples.get("v", fill),
                                       rho=samples.get("rho", fill))
    out.given = given
    return out


def _sample_time(problem: Problem, t: Table, f: str, rows: np.ndarray, to: float,
                 dt: float | None) -> float:
    """The one time field ``f`` holds at output time ``to``: its ``t_F`` if given (one value,
    within ``dt`` of ``to``), else ``to``."""
    c = f"t_{f}"
    if c not in t.values:
        return to
    blank = rows & ~t.present[c]
    if blank.any():
        raise _refuse(problem, t.path, f"column {c} is empty at {_where(t, blank)} where {f} "
                      "has a value")
    vals = np.unique(t.values[c][rows])
    if vals.size != 1:
        raise _refuse(problem, t.path, f"{c} takes {vals.size} values at t = {to:g} s; a field "
                      "holds one time per output time")
    ts = float(vals[0])
    off = abs(ts - to)
    if off > 1e-12 * to:
        if dt is None:
            raise _refuse(problem, t.path, f"{c} = {ts!r} s is not the output time {to!r} s; "
                          "give the code's time step (--dt) to score fields sampled within one "
                          "step of an output time")
        if off > dt * (1 + 1e-9):
            raise _refuse(problem, t.path, f"{c} = {ts!r} s lies {off:.3g} s from the output "
                          f"time {to!r} s, more than one time step (--dt {dt:g} s)")
    return ts


def _samples(shared: list, rows: np.ndarray, ts: float, x: np.ndarray, y: np.ndarray,
             values: np.ndarray) -> Samples:
    """Samples of one field; fields on the same points and time share the coordinate arrays,
    so the norms evaluate the exact solution there once (and see co-located velocities)."""
    for mask, t0, sx, sy in shared:
        if t0 == ts and np.array_equal(mask, rows):
            return Samples(sx, sy, ts, values)
    sx, sy = x[rows], y[rows]
    shared.append((rows, ts, sx, sy))
    return Samples(sx, sy, ts, values)


def read_probes(path: Path, problem: Problem) -> Outside:
    """A probe-history table checked against ``problem``: its probe names, every probe of the
    problem present, times within the probe window, one history time base for every probe."""
    if not problem.probes:
        raise UsageError(f"{problem.name} declares no probes; score its fields (--fields) "
                         "instead")
    t = read_table(path, problem, text_columns=("probe",))
    _require(problem, t, PROBE_COLUMNS, PROBE_COLUMNS, "probe histories")
    out = Outside()
    unknown = [c for c in t.columns if c not in PROBE_COLUMNS]
    if unknown:
        out.warnings.append(f"{t.path}: column(s) {', '.join(unknown)} ignored (probe "
                            f"histories are read from {', '.join(PROBE_COLUMNS)})")
    names, valid = t.values["probe"], list(problem.probes)
    strange = ~np.isin(names, valid)
    if strange.any():
        bad = names[np.argmax(strange)]
        raise _refuse(problem, t.path, f"probe {bad!r} ({_where(t, strange)}) is not a probe "
                      f"of {problem.name}; its probes: {', '.join(valid)}")
    absent = [n for n in valid if n not in set(names)]
    if absent:
        raise _refuse(problem, t.path, f"no history for probe(s) {', '.join(absent)}; the probe "
                      f"errors [E44] take every probe of {problem.name}: {', '.join(valid)}")
    times, p = t.values["t"], t.values["p"]
    t0, t1 = problem.probe_window
    tol = 1e-9 * t1
    outside = (times < t0 - tol) | (times > t1 + tol)
    if outside.any():
        bad, c0 = times[np.argmax(outside)], problem.medium.c0
        raise _refuse(problem, t.path, f"t = {bad!r} s ({_where(t, outside)}) lies outside "
                      f"{problem.name}'s probe window [{t0!r}, {t1!r}] s (c0 t = {t0 * c0:g} "
                      f"to {t1 * c0:g})")
    base = None
    rows = []
    for n in valid:
        sel = names == n
        order = np.argsort(times[sel], kind="stable")
        ts = times[sel][order]
        if np.any(np.diff(ts) == 0):
            raise _refuse(problem, t.path, f"probe {n} has a time given twice")
        if base is None:
            base = ts
        elif ts.size != base.size or not np.array_equal(ts, base):
            raise _refuse(problem, t.path, f"probe {n} is sampled at other times than probe "
                          f"{valid[0]}; give every probe's history at the same times")
        rows.append(p[sel][order])
    xy = np.array([problem.probes[n] for n in valid], dtype=float)
    # probe_errors reads times as steps * dt: the times themselves with dt = 1 keep its
    # arithmetic (t * 1.0 == t exactly), so the exact histories are taken at these times
    out.probes = ProbeSeries(xy[:, 0], xy[:, 1], base, np.array(rows), next=base.size)
    gap = np.max(np.diff(np.r_[t0, base, t1])) if base.size else math.inf
    if gap > 1.5 * problem.probe_interval:
        out.warnings.append(f"{t.path}: the histories leave a gap of {gap:.3g} s in the probe "
                            f"window; the suite's runs sample it every {problem.probe_interval:.3g}"
                            " s, so the RMS over these samples compares with theirs only roughly")
    return out

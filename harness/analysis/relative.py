"""eps_rel [E24]: eps_pre over the exact signal's own size, a property of the problem alone.
Not part of a case's numbers (records hold eps_pre and t): reports derive it from them."""
from __future__ import annotations

import functools
import math

import numpy as np

from problems import Problem

#: spacing (m) of the cell-centred reference lattice on which eps_rel's signal RMS is taken
REF_DX = 0.02


@functools.lru_cache(maxsize=64)
def signal_rms(problem: Problem, t: float, dx: float = REF_DX) -> float:
    """RMS of the exact p' over the error region at time t, over A [E24]: the mean of
    ``p'_exact^2`` by the midpoint rule on the domain's cell centres at spacing ``dx``, the
    same for every method and layout, so that eps_rel = eps_pre / signal_rms is eps_pre
    rescaled by a property of the problem alone (a blind code is scored on the same scale)."""
    d = problem.domain
    nx, ny = (max(1, round((hi - lo) / dx)) for lo, hi in ((d.xmin, d.xmax), (d.ymin, d.ymax)))
    xc = d.xmin + (np.arange(nx) + 0.5) * (d.xmax - d.xmin) / nx
    yc = d.ymin + (np.arange(ny) + 0.5) * (d.ymax - d.ymin) / ny
    total, count = 0.0, 0
    for rows in np.array_split(np.arange(nx), max(1, nx * ny // 2_000_000)):
        x, y = np.meshgrid(xc[rows], yc, indexing="ij")
        mask = problem.error_region(x, y, t)
        total += float(np.sum(problem.exact(x[mask], y[mask], t).p ** 2))
        count += int(mask.sum())
    if count == 0:
        raise ValueError(f"problem {problem.name!r} has no error region at t = {t:g}")
    return math.sqrt(total / count) / problem.amplitude


def relative_error(row: dict, problem: Problem) -> float:
    """eps_rel [E24]: a row's RMS pressure error over the exact p' RMS of the same region at
    the row's output time (``eps_pre / signal_rms``; NaN where the row has no eps_pre)."""
    e = row.get("eps_pre", math.nan)
    if e is None or not math.isfinite(e):
        return math.nan
    return e / signal_rms(problem, float(row["t"]))

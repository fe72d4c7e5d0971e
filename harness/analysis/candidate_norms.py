"""The published study's candidate error norms [E29], beside eps_pre [E24], from a record's rows.

The published formula was lost; its text says only that N is "the particle number in the
computational domain". Both candidates are functions of the same sum of squared pressure
errors that eps_pre is built from, so they are derived from a record's eps_pre and point
counts (no recomputation, round-off apart):

- ``eps_pre_l2n = sqrt(sum_region (p' - p'_exact)^2) / (N_region A) = eps_pre / sqrt(N_region)``;
- ``eps_pre_dom = sqrt(sum_region (p' - p'_exact)^2 / N_movable) / A
  = eps_pre sqrt(N_region / N_movable)``,

with ``N_region`` the points of the error region (``n_error_points``) and ``N_movable`` the
points the scheme updates: every lattice point of the domain but the driven and the copied
ones (``n_movable``; all of them for the Gaussian pulse, whose error region is the whole domain,
so there ``eps_pre_dom = eps_pre``).
"""
from __future__ import annotations

import json
import math
from functools import lru_cache

import numpy as np

from problems import Problem, get_problem

#: the columns :func:`candidate_norms` adds to a row
COLUMNS = ("n_movable", "eps_pre_l2n", "eps_pre_dom")


@lru_cache(maxsize=256)
def _problem(name: str, params_json: str) -> Problem:
    return get_problem(name, **json.loads(params_json))


def problem_of(name: str, params: dict) -> Problem:
    """The problem of a record (its name and parameters), built once per distinct pair."""
    return _problem(name, json.dumps(params, sort_keys=True))


def movable_points(problem: Problem, dx: float) -> int:
    """``N_movable``: lattice points of the domain that are neither driven nor copied (the
    same count for the particles of every layout and for FDTD's cells: driven and copied
    rows stay on the lattice)."""
    xs, ys = problem.domain.lattice(dx)
    b, tol = problem.boundary, 1e-9 * dx
    nx = xs.size if b.driven_x_max is None else int(np.sum(xs > b.driven_x_max + tol))
    if b.copy_rows is None:
        ny = ys.size
    else:
        lo, hi = b.copy_rows
        ny = int(np.sum((ys >= lo - tol) & (ys <= hi + tol)))
    return nx * ny


def candidate_norms(row: dict, problem: Problem) -> dict:
    """``n_movable``, ``eps_pre_l2n`` and ``eps_pre_dom`` of one result row (NaN where the
    run has no eps_pre: diverged or failed)."""
    n_mov = movable_points(problem, row["dx"])
    eps, n = row.get("eps_pre"), row.get("n_error_points")
    if eps is None or n is None or not (isinstance(eps, float) and math.isfinite(eps)) or not n:
        return {"n_movable": n_mov, "eps_pre_l2n": math.nan, "eps_pre_dom": math.nan}
    return {"n_movable": n_mov, "eps_pre_l2n": eps / math.sqrt(n),
            "eps_pre_dom": eps * math.sqrt(n / n_mov)}

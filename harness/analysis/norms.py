"""Error norms [E24] of computed fields against a problem's exact solution."""
from __future__ import annotations

import functools
import math

import numpy as np

from methods.base import Fields, ProbeSeries, Samples
from problems import Problem


def _diff(problem: Problem, s: Samples, name: str, memo: dict) -> np.ndarray:
    """Computed minus exact at the samples' own points and time, inside the error region;
    fields that share their points and time share one exact evaluation (``memo``)."""
    key = (id(s.x), id(s.y), s.t)
    if key not in memo:
        mask = problem.error_region(s.x, s.y, s.t)
        memo[key] = (s.x, s.y, mask, problem.exact(s.x[mask], s.y[mask], s.t))
    mask, exact = memo[key][2:]
    return s.values[mask] - getattr(exact, name)


def error_norms(problem: Problem, f: Fields) -> dict:
    """eps_pre, eps_vel, eps_rho (RMS, [E24]) and their max-norm variants, plus the point count.

    Velocity components may live on different points (Yee faces): the RMS is then
    ``sqrt(mean_u du^2 + mean_v dv^2)``, the same as ``sqrt(mean |u - u_exact|^2)`` when they
    share points; the max norm is the largest pointwise ``|u - u_exact|`` (or, for staggered
    components, the largest component error).
    """
    med = problem.medium
    memo: dict = {}  # holds the arrays its keys' ids name, so no id is reused meanwhile
    dp = _diff(problem, f.p, "p", memo)
    du = _diff(problem, f.u, "u", memo)
    dv = _diff(problem, f.v, "v", memo)
    dr = _diff(problem, f.rho, "rho", memo)
    if dp.size == 0:
        raise ValueError("the error region holds no points of this discretisation")
    same = f.u.x is f.v.x or (f.u.x.shape == f.v.x.shape and np.array_equal(f.u.x, f.v.x)
                              and np.array_equal(f.u.y, f.v.y))
    vel_max = np.max(np.hypot(du, dv)) if same else max(np.max(np.abs(du)), np.max(np.abs(dv)))
    return {
        "n_error_points": int(dp.size),
        "eps_pre": float(np.sqrt(np.mean(dp**2)) / problem.amplitude),
        "eps_vel": float(np.sqrt(np.mean(du**2) + np.mean(dv**2)) / med.c0),
        "eps_rho": float(np.sqrt(np.mean(dr**2)) / med.rho0),
        "eps_pre_max": float(np.max(np.abs(dp)) / problem.amplitude),
        "eps_vel_max": float(vel_max / med.c0),
        "eps_rho_max": float(np.max(np.abs(dr)) / med.rho0),
    }


def probe_steps(problem: Problem, dt: float) -> np.ndarray:
    """The steps at which a run samples the problem's probes: every ``stride`` steps
    (``stride = max(1, round(probe_interval/dt))``) over the probe window."""
    t0, t1 = problem.probe_window
    stride = max(1, int(round(problem.probe_interval / dt)))
    first = int(math.ceil(t0 / dt / stride - 1e-9)) * stride
    return np.arange(first, int(math.floor(t1 / dt + 1e-9)) + 1, stride, dtype=np.int64)


@functools.lru_cache(maxsize=16)
def probe_peaks(problem: Problem) -> np.ndarray:
    """max |p'| of each probe's exact history over the window, on a grid ten times finer
    than the sampling interval (the error norms' reference [E44])."""
    t0, t1 = problem.probe_window
    n = int(math.ceil(10 * (t1 - t0) / problem.probe_interval)) + 1
    xy = np.array(list(problem.probes.values()))
    return np.max(np.abs(problem.exact_history(xy[:, 0], xy[:, 1], np.linspace(t0, t1, n))),
                  axis=1)


def probe_errors(problem: Problem, series: ProbeSeries, dt: float) -> tuple[dict, dict]:
    """[E44]: per probe P, the RMS (``probe_rms_P``) and the largest (``probe_max_P``)
    error of the recorded history over the window, each over the exact history's peak
    ``max |p'|``; ``probe_rms``, ``probe_max``: the largest over the probes. Returns the
    record entries and the arrays to keep (times, computed and exact histories)."""
    names = list(problem.probes)
    t = series.steps * dt
    exact = problem.exact_history(series.x, series.y, t)
    peak = probe_peaks(problem)
    err = series.values - exact
    rms = np.sqrt(np.mean(err**2, axis=1)) / peak
    mx = np.max(np.abs(err), axis=1) / peak
    row = {}
    for k, name in enumerate(names):
        row[f"probe_rms_{name}"] = float(rms[k])
        row[f"probe_max_{name}"] = float(mx[k])
    row["probe_rms"], row["probe_max"] = float(np.max(rms)), float(np.max(mx))
    arrays = {"probe_t": t, "probe_names": np.array(names), "probe_p": series.values,
              "probe_exact": exact, "probe_peak": peak}
    return row, arrays

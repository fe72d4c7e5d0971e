"""Error norms [E24] of computed fields against a problem's exact solution."""
from __future__ import annotations

import numpy as np

from methods.base import Fields, Samples
from problems import Problem


def _diff(problem: Problem, s: Samples, name: str) -> np.ndarray:
    """Computed minus exact at the samples' own points and time, inside the error region."""
    mask = problem.error_region(s.x, s.y, s.t)
    exact = getattr(problem.exact(s.x[mask], s.y[mask], s.t), name)
    return s.values[mask] - exact


def error_norms(problem: Problem, f: Fields) -> dict:
    """eps_pre, eps_vel, eps_rho (RMS, [E24]) and their max-norm variants, plus the point count.

    Velocity components may live on different points (Yee faces): the RMS is then
    ``sqrt(mean_u du^2 + mean_v dv^2)``, the same as ``sqrt(mean |u - u_exact|^2)`` when they
    share points; the max norm is the largest pointwise ``|u - u_exact|`` (or, for staggered
    components, the largest component error).
    """
    med = problem.medium
    dp = _diff(problem, f.p, "p")
    du = _diff(problem, f.u, "u")
    dv = _diff(problem, f.v, "v")
    dr = _diff(problem, f.rho, "rho")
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

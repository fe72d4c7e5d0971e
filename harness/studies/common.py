"""Case builders and figure helpers shared by the Gaussian-pulse studies (SPEC §8)."""
from __future__ import annotations

from ..study.runner import CaseSpec

METHODS = ("sph", "csph", "fdtd")
DELTAS = (0.0, 0.05, 0.10)


def gaussian_case(method: str, dx: float, delta: float = 0.0, seed: int = 0, **disc) -> CaseSpec:
    """The Gaussian pulse [S21] on its defaults (h/dx 1.44, C 0.1, outputs t0 and t1)."""
    layout = "perturbed" if delta else "regular"
    return CaseSpec("gaussian", method, {"dx": dx, "layout": layout, "delta": delta, "seed": seed,
                                         **disc})


def layouts_for(method: str) -> tuple[float, ...]:
    """FDTD has no perturbed layout: its grid is the discretisation."""
    return (0.0,) if method == "fdtd" else DELTAS


def convergence_cases(quick: bool) -> list[CaseSpec]:
    """Every method x layout over at least 4 dx levels from 0.24 (seed 0); FDTD down to 0.015."""
    if quick:
        levels = {"sph": (0.4, 0.32, 0.24), "csph": (0.4, 0.32, 0.24), "fdtd": (0.24, 0.12, 0.06)}
    else:
        levels = {"sph": (0.24, 0.12, 0.06, 0.04), "csph": (0.24, 0.12, 0.06, 0.04),
                  "fdtd": (0.24, 0.12, 0.06, 0.03, 0.015)}
    return [gaussian_case(m, dx, delta) for m in METHODS for delta in layouts_for(m)
            for dx in levels[m]]


def line_styles(method: str) -> dict:
    return {"sph": {"color": "C0", "marker": "o"}, "csph": {"color": "C1", "marker": "s"},
            "fdtd": {"color": "C2", "marker": "^"}}.get(method, {})


def dash(delta: float) -> str:
    return {0.0: "-", 0.05: "--", 0.10: ":"}.get(delta, "-.")

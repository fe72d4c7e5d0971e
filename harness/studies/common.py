"""Case builders and figure helpers shared by the Gaussian-pulse studies."""
from __future__ import annotations

import pandas as pd

from methods import get_method

from ..study.spec import CaseSpec

DELTAS = (0.0, 0.05, 0.10)


def gaussian_case(method: str, dx: float, delta: float = 0.0, seed: int = 0, **disc) -> CaseSpec:
    """The Gaussian pulse [E21] on its defaults (h/dx 1.44, C 0.1, outputs t0 and t1)."""
    layout = "perturbed" if delta else "regular"
    return CaseSpec("gaussian", method, {"dx": dx, "layout": layout, "delta": delta, "seed": seed,
                                         **disc})


def layouts_for(method: str) -> tuple[float, ...]:
    """The perturbations a method is run on: every one if it supports perturbed layouts."""
    return DELTAS if "perturbed" in get_method(method).layouts else (0.0,)


def levels_for(method: str, levels: dict[str, tuple[float, ...]]) -> tuple[float, ...]:
    """A study's dx levels for a method, chosen by the method's cost family ("particle" or
    "grid": a grid method affords finer levels at the same cost)."""
    return levels[get_method(method).family]


def convergence_cases(quick: bool, methods: tuple[str, ...]) -> list[CaseSpec]:
    """Every method x layout over at least 4 dx levels from 0.24 (seed 0); grids down to 0.015."""
    if quick:
        levels = {"particle": (0.4, 0.32, 0.24), "grid": (0.24, 0.12, 0.06)}
    else:
        levels = {"particle": (0.24, 0.12, 0.06, 0.04), "grid": (0.24, 0.12, 0.06, 0.03, 0.015)}
    return [gaussian_case(m, dx, delta) for m in methods for delta in layouts_for(m)
            for dx in levels_for(m, levels)]


def methods_in(rows: pd.DataFrame) -> list[str]:
    """The methods of a study's records, in case order."""
    return list(pd.unique(rows["method"]))


def line_styles(method: str) -> dict:
    """The method's own line style (a method without one gets matplotlib's cycle)."""
    try:
        return dict(get_method(method).style)
    except ValueError:  # a record of a method no longer registered
        return {}


def dash(delta: float) -> str:
    return {0.0: "-", 0.05: "--", 0.10: ":"}.get(delta, "-.")

"""Problems with exact solutions (SPEC §6), by name."""
from __future__ import annotations

from .base import Boundary, Defaults, Domain, ExactFields, Medium, Problem
from .gaussian import GaussianPulse
from .plane_wave import PlaneWave

PROBLEMS: dict[str, type[Problem]] = {cls.name: cls for cls in (PlaneWave, GaussianPulse)}


def get_problem(name: str, **params) -> Problem:
    """Instantiate a registered problem; unknown names list the valid choices."""
    try:
        cls = PROBLEMS[name]
    except KeyError:
        raise ValueError(f"unknown problem {name!r}; valid choices: {', '.join(PROBLEMS)}") from None
    return cls(**params)


__all__ = ["PROBLEMS", "get_problem", "Problem", "Medium", "Domain", "Boundary", "Defaults",
           "ExactFields", "PlaneWave", "GaussianPulse"]

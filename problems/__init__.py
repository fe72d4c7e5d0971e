"""Problems with exact solutions, by name (built-ins and ``sph_acoustics_bench.problems``
plugins)."""
from __future__ import annotations

from .base import Boundary, Defaults, Domain, ExactFields, Medium, Problem
from .cylinder import CylinderPulse
from .fluid_cylinder import FluidCylinderCase
from .gaussian import GaussianPulse
from .interface import InterfacePulse
from .plane_wave import PlaneWave
from .registry import Registry
from .wall import WallPulse

PROBLEMS = Registry("problem", "sph_acoustics_bench.problems",
                    (PlaneWave, GaussianPulse, WallPulse, CylinderPulse, InterfacePulse,
                     FluidCylinderCase),
                    required=("name",), base=Problem)


def get_problem(name: str, **params) -> Problem:
    """Instantiate a registered problem; unknown names list the valid choices."""
    return PROBLEMS.get(name)(**params)


__all__ = ["PROBLEMS", "get_problem", "Problem", "Medium", "Domain", "Boundary", "Defaults",
           "ExactFields", "PlaneWave", "GaussianPulse", "WallPulse", "CylinderPulse",
           "InterfacePulse", "FluidCylinderCase"]

"""Solvers behind one interface (:class:`methods.base.Method`), by name (built-ins and
``sph_acoustics_bench.methods`` plugins)."""
from __future__ import annotations

from problems.exceptions import DivergenceError
from problems.registry import Registry

from .base import Discretisation, Fields, Method, Samples, resolve_discretisation
from .fdtd.solver import FDTD
from .options import MethodOptions, option
from .rbffd.solver import RBFFD
from .sph.csph import CSPH
from .sph.solver import SPH

METHODS = Registry("method", "sph_acoustics_bench.methods", (SPH, CSPH, FDTD, RBFFD),
                   required=("name", "layouts"), base=Method)


def get_method(name: str) -> type[Method]:
    """The registered method class; unknown names list the valid choices."""
    return METHODS.get(name)


__all__ = ["METHODS", "get_method", "Method", "MethodOptions", "option", "Discretisation",
           "Fields", "Samples", "DivergenceError", "resolve_discretisation"]

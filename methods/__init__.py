"""Solvers behind one interface (:class:`methods.base.Method`), by name."""
from __future__ import annotations

from .sph import csph_ops, ops as sph_ops
from .base import DivergenceError, Discretisation, Fields, Method, Samples, resolve_discretisation
from .fdtd.solver import FDTD
from .sph.solver import SPH
from .sph.csph import CSPH

METHODS: dict[str, type[Method]] = {cls.name: cls for cls in (SPH, CSPH, FDTD)}


def get_method(name: str) -> type[Method]:
    """The registered method class; unknown names list the valid choices."""
    try:
        return METHODS[name]
    except KeyError:
        raise ValueError(f"unknown method {name!r}; valid choices: {', '.join(METHODS)}") from None


__all__ = ["METHODS", "get_method", "Method", "Discretisation", "Fields", "Samples",
           "DivergenceError", "resolve_discretisation", "csph_ops", "sph_ops"]

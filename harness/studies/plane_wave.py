"""Shared pieces of the plane-wave studies (docs/usage.md): the case builder and the quick variant.

The quick variant keeps the code path and shortens the problem: the domain ends at 12.5 m and
the errors are taken at 31 ms, when the wave front (at c0 t = 10.5 m) has passed the error
region 5 < x < 10 m, as it has at 45 ms in the full problem."""
from __future__ import annotations

from ..study.spec import CaseSpec

QUICK_PROBLEM = {"x_max": 12.5}
QUICK_TIME = 0.031


def plane_wave_case(quick: bool, tags: dict | None = None, method: str = "sph",
                    **disc) -> CaseSpec:
    if quick:
        return CaseSpec("plane-wave", method, disc, (QUICK_TIME,), dict(QUICK_PROBLEM), tags or {})
    return CaseSpec("plane-wave", method, disc, (), {}, tags or {})

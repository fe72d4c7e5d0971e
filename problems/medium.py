"""The fluid a problem (or a region of it) is filled with."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Medium:
    """Quiescent lossless gas [E1]-[E3]."""

    c0: float = 340.0
    rho0: float = 1.0

"""Resource planning before a run: point counts and peak-memory estimates per method.

Kept in the harness, not in the solvers: it is the harness that decides whether a run may
start, and the estimates are calibrated against measured peak resident memory, not derived
from the solvers' code (peak RSS of a run at dx 0.08 minus one at dx 0.24, Gaussian pulse:
about 210 B per sph particle at h/dx 1.44, 235 B per csph particle, 122 B per FDTD cell).
The estimates err high.
"""
from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path

from methods import Discretisation
from methods.sph.kernels import get_kernel
from methods.sph.solver import SPH
from problems import Problem


def point_count(problem: Problem, disc: Discretisation) -> int:
    """Points (particles or cells) on the problem's lattice [S23], computed without allocating."""
    d, eps = problem.domain, 1e-9 * disc.dx
    nx = math.floor((d.xmax + eps) / disc.dx) - math.ceil((d.xmin - eps) / disc.dx) + 1
    ny = math.floor((d.ymax + eps) / disc.dx) - math.ceil((d.ymin - eps) / disc.dx) + 1
    return max(0, nx) * max(0, ny)


def _sph_bytes(arrays: int) -> Callable[[Discretisation], float]:
    """float64 arrays per particle plus the int32 neighbour list (support + skin, in dx)."""
    def per_point(disc: Discretisation) -> float:
        radius = get_kernel(disc.kernel).support * (disc.h / disc.dx) + SPH.skin_factor
        if not radius < 1e100:  # absurd h: no finite answer, and refused as too big
            return math.inf
        return 8.0 * arrays + 4.0 * math.pi * (radius + 0.5) ** 2
    return per_point


#: bytes per point at the run's peak, by method (260 B estimated vs 210 measured for sph)
BYTES_PER_POINT: dict[str, Callable[[Discretisation], float]] = {
    "sph": _sph_bytes(14),
    "csph": _sph_bytes(20),  # and the correction matrices (3), corrected gradients (2), flags
    "fdtd": lambda disc: 8.0 * 16,  # p, u, v, their coordinate meshes, set-up temporaries
}


def memory_estimate(method: str, problem: Problem, disc: Discretisation) -> int:
    """Estimated peak bytes of one run (a large default for methods without a model)."""
    per = BYTES_PER_POINT.get(method, lambda d: 400.0)(disc)
    need = point_count(problem, disc) * per
    return int(need) if math.isfinite(need) else 2**62


def proc_bytes(path: str, key: str) -> int | None:
    """A ``key: N kB`` field of a Linux /proc file in bytes; None where there is none."""
    try:
        for line in Path(path).read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def available_memory() -> int:
    """MemAvailable from /proc/meminfo (bytes); physical memory elsewhere."""
    have = proc_bytes("/proc/meminfo", "MemAvailable")
    return have if have is not None else os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")

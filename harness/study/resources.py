"""Resource planning before a run: point counts and peak-memory estimates.

The harness decides whether a run may start; each method states its own memory model
(:meth:`methods.base.Method.bytes_per_point`). The estimates err high; the measured peaks are in
``results/bench``.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

from methods import Discretisation, get_method
from problems.base import Problem


def point_count(problem: Problem, disc: Discretisation) -> int:
    """Points (particles or cells) on the problem's lattice [E23], computed without allocating."""
    d, eps = problem.domain, 1e-9 * disc.dx
    nx = math.floor((d.xmax + eps) / disc.dx) - math.ceil((d.xmin - eps) / disc.dx) + 1
    ny = math.floor((d.ymax + eps) / disc.dx) - math.ceil((d.ymin - eps) / disc.dx) + 1
    return max(0, nx) * max(0, ny)


def memory_estimate(method: str, problem: Problem, disc: Discretisation) -> int:
    """Estimated peak bytes of one run of ``method``."""
    need = point_count(problem, disc) * get_method(method).bytes_per_point(disc)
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

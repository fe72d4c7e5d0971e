"""What a solver's stepping allocates, for the tests that it allocates nothing per step."""
from __future__ import annotations

import tracemalloc


def stepping_peak(method, steps: int = 20) -> int:
    """Traced (numpy/Python) peak bytes of ``method._advance(steps)``, compiled first."""
    method._advance(1)
    tracemalloc.start()
    method._advance(steps)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak

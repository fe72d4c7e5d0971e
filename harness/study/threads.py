"""numba's thread count: set for a worker, or for the duration of a block."""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager


def set_numba_threads(n: int | None) -> None:
    """``n`` numba threads (capped at what numba started with); None leaves it as it is."""
    if n:
        import numba
        numba.set_num_threads(max(1, min(n, numba.config.NUMBA_NUM_THREADS)))


@contextmanager
def numba_threads(n: int) -> Iterator[None]:
    """numba runs on ``n`` threads inside the block (thread-local in numba)."""
    import numba
    old = numba.get_num_threads()
    set_numba_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(old)

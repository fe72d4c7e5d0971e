"""Shared test helpers, and the rules that let the suite run on two xdist workers.

CI runs ``pytest`` with ``-n 2`` (pyproject's addopts): two worker processes, each test file
on one of them (``--dist loadfile``, so a module's fixtures are built once). Two rules keep
that honest:

- the tests that time something (``tests/perf/``: the speed guard compares a hot path with a
  reference timed beside it) run alone: every test holds a shared lock on one file for its
  whole setup, call and teardown, a timing test an exclusive one, taken behind a turnstile so
  that the other worker cannot keep it waiting;
- a waiting OpenMP thread sleeps instead of spinning (``OMP_WAIT_POLICY=passive``, set before
  numba loads its threading layer), so that one worker's idle threads do not take the cores
  from the other's, and BLAS runs one thread a worker (``OPENBLAS_NUM_THREADS=1``, set before
  numpy loads it: two workers of two BLAS threads each made a 1323-row ``eigvals`` 6x slower).
"""
from __future__ import annotations

import fcntl
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

_RUN = os.environ.get("PYTEST_XDIST_TESTRUNUID")  # set by xdist, the same in every worker
if _RUN:
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402  (after the thread settings, which it reads when it loads)
import pytest  # noqa: E402

#: folders whose tests time something and must run alone
TIMING = ("perf",)


def fit_order(dx, err) -> float:
    """Observed order: least-squares slope of log(err) against log(dx)."""
    return float(np.polyfit(np.log(dx), np.log(err), 1)[0])


@pytest.fixture
def order():
    return fit_order


@contextmanager
def _held(name: str, mode: int):
    with open(Path(tempfile.gettempdir()) / f"sph-acoustics-bench-{_RUN}.{name}", "a") as f:
        fcntl.flock(f, mode)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    if not _RUN:
        yield
        return
    alone = Path(str(item.fspath)).parent.name in TIMING
    if alone:
        with _held("turnstile", fcntl.LOCK_EX), _held("run", fcntl.LOCK_EX):
            yield
    else:
        with _held("turnstile", fcntl.LOCK_SH):
            pass  # waits while a timing test is queued or running
        with _held("run", fcntl.LOCK_SH):
            yield

"""Where a study's cases run: in this process, a local process pool, or Dask distributed.

Every executor maps one top-level function over picklable items and yields ``(index, result)``
as each finishes, so the study can store each result the moment it exists. Study code does not
change between executors. Items are drawn lazily, a few at a time (as many as can run at once),
so the study claims each case just before it is submitted; an item may be :data:`WAIT`
("nothing can be submitted now, ask again soon"): the executor then waits up to :data:`POLL`
seconds for a running item to finish (or simply sleeps, with nothing running) and asks again.
"""
from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context

from .threads import set_numba_threads

#: an item meaning "nothing to submit now": the executor waits a little and asks again
WAIT = object()
#: how long an executor waits before asking again after :data:`WAIT` (seconds)
POLL = 0.5
#: Dask retries of a task that raised (a task whose worker died is rescheduled on another
#: worker by the scheduler itself, up to ``distributed.scheduler.allowed-failures`` times)
DASK_RETRIES = 2
_END = object()


def threads_per_worker(jobs: int) -> int:
    return max(1, (os.cpu_count() or 1) // max(1, jobs))


def _feed(it: Iterator, room: int, submit: Callable) -> tuple[bool, bool]:
    """Submit up to ``room`` items of ``it``; (exhausted, told to wait)."""
    for _ in range(room):
        item = next(it, _END)
        if item is _END:
            return True, False
        if item is WAIT:
            return False, True
        submit(item)
    return False, False


class LocalExecutor:
    """``jobs == 1``: in this process (JIT stays warm, all cores to numba); else a pool of
    ``jobs`` spawned processes with ``cores // jobs`` numba threads each."""

    name = "local"

    def __init__(self, jobs: int = 1, scheduler: str | None = None):
        if scheduler:
            raise ValueError("--scheduler is only for --executor dask")
        self.jobs = jobs

    def map_unordered(self, fn: Callable, items: Iterable, on_broken: Callable
                      ) -> Iterator[tuple[int, object]]:
        if self.jobs == 1:
            i = 0
            for item in items:
                if item is WAIT:
                    time.sleep(POLL)
                    continue
                yield i, fn(item)
                i += 1
            return
        ctx = get_context("spawn")  # fork after numba's threads start is unsafe
        with ProcessPoolExecutor(self.jobs, mp_context=ctx, initializer=set_numba_threads,
                                 initargs=(threads_per_worker(self.jobs),)) as pool:
            running: dict = {}
            lost: list = []  # items the pool refused: it broke (a worker died) before them
            it = iter(items)
            count = [0]

            def submit(item):
                try:
                    running[pool.submit(fn, item)] = (count[0], item)
                except BrokenProcessPool as exc:
                    lost.append((count[0], item, exc))
                count[0] += 1

            exhausted = False
            try:
                while True:
                    told_wait = False
                    if not exhausted:
                        exhausted, told_wait = _feed(it, self.jobs - len(running), submit)
                    while lost:
                        i, item, exc = lost.pop(0)
                        yield i, on_broken(item, exc)
                    if not running:
                        if exhausted:
                            return
                        if told_wait:
                            time.sleep(POLL)
                        continue
                    finished, _ = wait(list(running), timeout=POLL if told_wait else None,
                                       return_when=FIRST_COMPLETED)
                    for fut in finished:
                        i, item = running.pop(fut)
                        try:
                            yield i, fut.result()
                        except BrokenProcessPool as exc:  # a worker died (killed, out of memory)
                            yield i, on_broken(item, exc)
            except BaseException:  # Ctrl-C, SIGTERM, a full disk: stop now, finished cases are stored
                # the worker list first: shutdown() sets it to None
                procs = list((getattr(pool, "_processes", None) or {}).values())
                pool.shutdown(wait=False, cancel_futures=True)
                for proc in procs:
                    proc.terminate()  # a running case would otherwise hold the exit for minutes
                raise


class DaskExecutor:
    """Dask distributed: the scheduler at ``scheduler`` (``tcp://host:port``), or a
    ``LocalCluster`` of ``jobs`` single-threaded worker processes on loopback. A case whose
    worker dies is rerun on another worker (Dask's rescheduling); one that raises in Dask
    itself is retried :data:`DASK_RETRIES` times."""

    name = "dask"

    def __init__(self, jobs: int = 1, scheduler: str | None = None):
        import importlib.util
        if importlib.util.find_spec("distributed") is None:
            raise ValueError('--executor dask needs the dask extra: pip install ".[dask]"')
        self.jobs, self.scheduler = jobs, scheduler

    def map_unordered(self, fn: Callable, items: Iterable, on_broken: Callable
                      ) -> Iterator[tuple[int, object]]:
        from distributed import Client, LocalCluster
        from distributed import wait as dask_wait
        cluster = None
        if self.scheduler:
            client = Client(self.scheduler)
        else:
            cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None)
            client = Client(cluster)
            client.run(set_numba_threads, threads_per_worker(self.jobs))
        try:
            running: dict = {}
            it = iter(items)
            count = [0]

            def submit(item):
                fut = client.submit(fn, item, pure=False, retries=DASK_RETRIES)
                running[fut] = (count[0], item)
                count[0] += 1

            exhausted, slots, checked = False, self.jobs, 0.0
            while True:
                if self.scheduler and time.monotonic() - checked > 10:  # workers come and go
                    slots = max(self.jobs, sum(client.nthreads().values()))
                    checked = time.monotonic()
                told_wait = False
                if not exhausted:
                    exhausted, told_wait = _feed(it, slots - len(running), submit)
                if not running:
                    if exhausted:
                        return
                    time.sleep(POLL)
                    continue
                try:
                    finished = dask_wait(list(running), timeout=POLL if told_wait else None,
                                         return_when="FIRST_COMPLETED").done
                except TimeoutError:
                    continue
                for fut in finished:
                    i, item = running.pop(fut)
                    try:
                        yield i, fut.result()
                    except Exception as exc:  # a worker lost too often: record it, carry on
                        yield i, on_broken(item, exc)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


EXECUTORS = {"local": LocalExecutor, "dask": DaskExecutor}


def get_executor(name: str, jobs: int, scheduler: str | None):
    if name not in EXECUTORS:
        raise ValueError(f"unknown executor {name!r}; valid choices: {', '.join(EXECUTORS)}")
    if jobs < 1:
        raise ValueError(f"--jobs must be a positive integer, got {jobs}")
    return EXECUTORS[name](jobs, scheduler)

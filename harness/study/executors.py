"""Where a study's cases run: in this process, a local process pool, or Dask distributed.

Every executor maps one top-level function over picklable items and yields ``(index, result)``
as each finishes, so the study can store each result the moment it exists. Study code does not
change between executors.
"""
from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context

from .threads import set_numba_threads


def threads_per_worker(jobs: int) -> int:
    return max(1, (os.cpu_count() or 1) // max(1, jobs))


class LocalExecutor:
    """``jobs == 1``: in this process (JIT stays warm, all cores to numba); else a pool of
    ``jobs`` spawned processes with ``cores // jobs`` numba threads each."""

    name = "local"

    def __init__(self, jobs: int = 1, scheduler: str | None = None):
        if scheduler:
            raise ValueError("--scheduler is only for --executor dask")
        self.jobs = jobs

    def map_unordered(self, fn: Callable, items: Sequence, on_broken: Callable
                      ) -> Iterator[tuple[int, object]]:
        if self.jobs == 1:
            for i, item in enumerate(items):
                yield i, fn(item)
            return
        ctx = get_context("spawn")  # fork after numba's threads start is unsafe
        with ProcessPoolExecutor(self.jobs, mp_context=ctx, initializer=set_numba_threads,
                                 initargs=(threads_per_worker(self.jobs),)) as pool:
            futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
            try:
                for fut in as_completed(futures):
                    i = futures[fut]
                    try:
                        yield i, fut.result()
                    except BrokenProcessPool as exc:  # a worker died (killed, out of memory)
                        yield i, on_broken(items[i], exc)
            except BaseException:  # Ctrl-C / SIGTERM: stop now, finished cases are stored
                # the worker list first: shutdown() sets it to None
                procs = list((getattr(pool, "_processes", None) or {}).values())
                pool.shutdown(wait=False, cancel_futures=True)
                for proc in procs:
                    proc.terminate()  # a running case would otherwise hold the exit for minutes
                raise


class DaskExecutor:
    """Dask distributed: the scheduler at ``scheduler`` (``tcp://host:port``), or a
    ``LocalCluster`` of ``jobs`` single-threaded worker processes on loopback."""

    name = "dask"

    def __init__(self, jobs: int = 1, scheduler: str | None = None):
        import importlib.util
        if importlib.util.find_spec("distributed") is None:
            raise ValueError('--executor dask needs the dask extra: pip install ".[dask]"')
        self.jobs, self.scheduler = jobs, scheduler

    def map_unordered(self, fn: Callable, items: Sequence, on_broken: Callable
                      ) -> Iterator[tuple[int, object]]:
        from distributed import Client, LocalCluster, as_completed as dask_completed
        cluster = None
        if self.scheduler:
            client = Client(self.scheduler)
        else:
            cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None)
            client = Client(cluster)
            client.run(set_numba_threads, threads_per_worker(self.jobs))
        try:
            futures = client.map(fn, list(items), pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for fut in dask_completed(futures):
                i = index[fut.key]
                try:
                    yield i, fut.result()
                except Exception as exc:  # a worker lost: record it, carry on
                    yield i, on_broken(items[i], exc)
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

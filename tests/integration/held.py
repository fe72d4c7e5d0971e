"""A ``harness`` driver with barriers, for the tests that start processes, and the helpers
those tests use to steer it.

Run as a script (``python held.py ARGS`` is ``harness ARGS``), its environment sets:

- ``TOY_STUDIES``: JSON ``{name: [[method, dx, t, capture], ...]}``, registered as studies
  of the Gaussian pulse;
- ``TRACE``: a file to which each case appends ``<pid> <case key>`` as it starts;
- ``GO``: a start barrier: touch ``GO.ready.<pid>``, then wait until ``GO`` exists;
- ``HOLD`` with ``HOLD_KEY`` (a case key) or ``HOLD_AFTER`` (a count): before computing that
  case (or the case after this process's first ``HOLD_AFTER``), touch
  ``HOLD.reached.<pid>`` and wait until ``HOLD`` exists.

The test decides the interleaving by creating these files; nothing waits on time except
:func:`wait_for`'s guard against a hang, which fails the test instead of deciding it.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: a guard against hangs only: a barrier not reached by then fails the test
HANG = 600.0


def wait_for(ready: Callable[[], bool], what: str, procs=(), timeout: float = HANG) -> None:
    """Poll ``ready`` until it is true; fail if a process in ``procs`` exits first or if
    ``timeout`` seconds pass (a hang, not a race)."""
    deadline = time.monotonic() + timeout
    while not ready():
        for p in procs:
            assert p.poll() is None, f"a driver exited (code {p.returncode}) before {what}"
        assert time.monotonic() < deadline, f"no {what} after {timeout:.0f} s"
        time.sleep(0.01)


def reached(hold: Path) -> list[int]:
    """The pids that stand at the barrier ``hold``."""
    return sorted(int(p.name.rsplit(".", 1)[1])
                  for p in hold.parent.glob(hold.name + ".reached.*"))


def spawn(args: list[str], log: Path, preexec_fn: Callable | None = None,
          **env: str) -> subprocess.Popen:
    """``harness ARGS`` through this driver in a session of its own, with ``env`` added to
    this process's environment, its output into ``log``."""
    return subprocess.Popen([sys.executable, __file__, *args], cwd=ROOT,
                            env={**os.environ, **env},
                            stdout=log.open("w"), stderr=subprocess.STDOUT,
                            start_new_session=True, preexec_fn=preexec_fn)


def release_together(go: Path, procs: list[subprocess.Popen]) -> None:
    """Open the start barrier once every driver stands at it."""
    wait_for(lambda: len(list(go.parent.glob(go.name + ".ready.*"))) >= len(procs),
             "every driver at the start barrier", procs)
    go.touch()


def _await(path: str) -> None:
    while not os.path.exists(path):
        time.sleep(0.005)


#: the barriers' settings and the unwrapped ``run_spec``, set by :func:`_install`
_CONFIG: dict = {}


def traced(task):
    """``runner.run_spec`` with the trace and the hold. Dask ships this function by value
    and may find the worker's own copy installed as well: the flag on the runner module
    makes the inner one a plain call, so each case is traced and held once."""
    import harness.study.runner as runner
    real, cfg = _CONFIG["real"], _CONFIG
    if getattr(runner, "_held_inside", False):
        return real(task)
    if cfg["trace"]:
        fd = os.open(cfg["trace"], os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        os.write(fd, f"{os.getpid()} {task[1]}\n".encode())
        os.close(fd)
    if cfg["hold"] and (task[1] == cfg["hold_key"] or cfg["started"] == cfg["hold_after"]):
        Path(f"{cfg['hold']}.reached.{os.getpid()}").touch()
        _await(cfg["hold"])
    cfg["started"] += 1
    runner._held_inside = True
    try:
        return real(task)
    finally:
        runner._held_inside = False


def _install() -> None:
    """Register the toy studies and put :func:`traced` in place of ``runner.run_spec`` (in
    the driver and in the worker processes that import it as ``__mp_main__``)."""
    import harness.study.runner as runner
    from harness.studies import STUDIES
    from harness.study.spec import CaseSpec, Study

    def maker(cases):
        return lambda quick: [CaseSpec("gaussian", m, {"dx": dx}, (t,), capture=c)
                              for m, dx, t, c in cases]

    for name, cases in json.loads(os.environ.get("TOY_STUDIES", "{}")).items():
        STUDIES[name] = Study(name, "a test study", maker(cases), lambda data: [])
    after = os.environ.get("HOLD_AFTER")
    _CONFIG.update(real=runner.run_spec, trace=os.environ.get("TRACE"),
                   hold=os.environ.get("HOLD"), hold_key=os.environ.get("HOLD_KEY"),
                   hold_after=None if after is None else int(after), started=0)
    runner.run_spec = traced


if __name__ in ("__main__", "__mp_main__"):
    sys.path.insert(0, str(ROOT))
    _install()

if __name__ == "__main__":
    if os.environ.get("GO"):
        Path(f"{os.environ['GO']}.ready.{os.getpid()}").touch()
        _await(os.environ["GO"])
    from harness.cli import main
    sys.exit(main(sys.argv[1:]))

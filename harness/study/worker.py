"""What runs in a worker: one case spec -> its record (every outcome, even an exception)."""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import time
import traceback
from pathlib import Path

from methods import Discretisation, get_method
from problems import get_problem

from ..output.fields_vtk import save_fields as save_vtk
from ..output.provenance import provenance
from .captures import CAPTURES
from .case import EPS_KEYS, base_row, run_case
from .store import FORMAT
from .threads import set_numba_threads


def _failed_rows(spec: dict, message: str) -> list[dict]:
    problem = get_problem(spec["problem"], **spec["problem_params"])
    row0 = base_row(problem, spec["method"], Discretisation.from_dict(spec["disc"]))
    return [{**row0, "t": t, **{k: math.nan for k in EPS_KEYS}, "diverged": False,
             "error": message} for t in spec["times"]]


#: the code paths (problem, method, options, layout) this worker process has run once: numba's
#: compiled or cache-loaded kernels are process state, so this record of them is too
_WARM: set[str] = set()


def _warm(spec: dict) -> None:
    """Run a case's code path for 3 steps, untimed, the first time this process meets it, so
    that no case's seconds include compiling or loading its kernels (a failure here is left to
    the timed run to report)."""
    disc = {k: v for k, v in spec["disc"].items() if k not in ("dx", "h", "dt", "seed")}
    path = json.dumps([spec["problem"], spec["problem_params"], spec["method"], disc],
                      sort_keys=True)
    if path in _WARM:
        return
    _WARM.add(path)
    try:
        problem = get_problem(spec["problem"], **spec["problem_params"])
        d = Discretisation.from_dict(spec["disc"])
        run_case(problem, spec["method"], d, [3 * d.dt], keep_fields=False)
    except Exception:  # noqa: BLE001 - the timed run reports it
        pass


def run_spec(task: tuple) -> tuple[dict, dict | None]:
    """Run one case (in a worker); every outcome, even an exception, becomes a record."""
    spec, key, code, context = task
    import numba
    # thread-local in numba: set here, in the thread that runs the case (Dask runs tasks in
    # a thread of its own, not the one a worker initialiser ran in)
    set_numba_threads(context.get("threads"))
    _warm(spec)
    w0 = time.perf_counter()
    arrays = None
    try:
        problem = get_problem(spec["problem"], **spec["problem_params"])
        disc = Discretisation.from_dict(spec["disc"])
        capture = CAPTURES[spec["capture"]] if spec["capture"] else None
        save = context.get("save_fields")
        res = run_case(problem, spec["method"], disc, list(spec["times"]),
                       keep_fields=capture is not None or bool(save))
        rows = res.records
        status = "diverged" if any(r["diverged"] for r in rows) else "done"
        error = next((r["error"] for r in rows if r["error"]), "")
        if capture is not None and res.fields:
            arrays = capture(problem, disc, res.fields)
        if res.probes:  # the histories are always kept: small, and what the probes are for
            arrays = {**(arrays or {}), **res.probes}
        if save and res.fields:
            save_vtk(Path(save) / key, problem, spec["method"], get_method(spec["method"]).family,
                     res.fields)
        tb = ""
    except Exception as exc:  # recorded, and the study carries on
        status, error, tb = "failed", f"{type(exc).__name__}: {exc}", traceback.format_exc()
        rows = _failed_rows(spec, error)
    worker = {"pid": os.getpid(), "numba_threads": numba.get_num_threads(), **context}
    return _record(task, status, error, tb, rows, worker, time.perf_counter() - w0), arrays


def _record(task: tuple, status: str, error: str, tb: str, rows: list[dict], worker: dict,
            elapsed: float) -> dict:
    spec, key, code, _ = task
    return {"format": FORMAT, "key": key, "code_version": code, "spec": spec, "status": status,
            "error": error, "traceback": tb, "rows": rows, "provenance": provenance(),
            "worker": worker, "elapsed_s": elapsed,
            "finished": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}


def _broken(task: tuple, exc: BaseException) -> tuple[dict, None]:
    """The record of a case whose worker died (killed, out of memory)."""
    msg = f"worker lost: {type(exc).__name__}: {exc}"
    return _record(task, "failed", msg, "", _failed_rows(task[0], msg), task[3], math.nan), None

"""Study framework: a study is a named list of cases plus the post-processing of their records.

Data flow: ``Study.cases(quick)`` -> :class:`CaseSpec` (problem x method x discretisation x
seed x output times) -> hashed key -> :func:`run_spec` in an executor -> record stored at once
(:mod:`harness.store`) -> ``runs.csv`` (one row per case x output time) -> ``Study.report``
(tables as CSV + Markdown, figures as PNG + SVG). ``harness report DIR`` repeats only the last
two steps, from the stored records.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import math
import os
import signal
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from methods import Discretisation, get_method, resolve_discretisation
from problems import get_problem

from .case import EPS_KEYS, base_row, run_case
from .executors import get_executor, set_numba_threads, threads_per_worker
from .captures import CAPTURES
from ..output.provenance import provenance, versions
from ..output.records import write_csv, write_json
from .store import CaseStore, case_key, relpath


@dataclass(frozen=True)
class CaseSpec:
    """One case of a study. ``disc`` holds the arguments of :func:`resolve_discretisation`
    (dx, h or h_ratio, dt or cfl, layout, delta, seed, kernel, ...); ``tags`` are the study's
    labels for it (not physics, not hashed); ``capture`` names a field capture in CAPTURES."""

    problem: str
    method: str
    disc: dict
    times: tuple[float, ...] = ()
    problem_params: dict = field(default_factory=dict)
    tags: dict = field(default_factory=dict)
    capture: str = ""

    def resolve(self) -> tuple:
        problem = get_problem(self.problem, **self.problem_params)
        disc = resolve_discretisation(problem, **self.disc)
        times = tuple(float(t) for t in (self.times or problem.output_times))
        return problem, disc, times

    def canonical(self) -> dict:
        """Everything that determines the numbers, with dx, h, dt resolved."""
        problem, disc, times = self.resolve()
        return {"problem": self.problem, "problem_params": dict(sorted(self.problem_params.items())),
                "method": self.method, "disc": disc.identity(get_method(self.method)),
                "times": list(times),
                "capture": self.capture}


@dataclass(frozen=True)
class StudyData:
    """What a study's report works from: the stored records, never a recomputation."""

    meta: dict
    out: Path
    rows: pd.DataFrame
    store: CaseStore

    @property
    def quick(self) -> bool:
        return bool(self.meta.get("quick"))


@dataclass(frozen=True)
class Study:
    """``cases(quick)`` lists the cases; ``report(data)`` writes the tables and figures and
    returns their file names. ``serial`` studies (timing) run one case at a time, JIT warm."""

    name: str
    description: str
    cases: Callable[[bool], list[CaseSpec]]
    report: Callable[[StudyData], list[str]]
    serial: bool = False


#: the sources that determine a case's numbers; a change to any of them changes every key
NUMERICAL_SOURCES = ("methods", "problems", "harness/study/case.py", "harness/analysis/norms.py",
                     "harness/study/captures.py")


def code_version() -> str:
    """Package version, a hash of the numerical sources and the numerical libraries' versions.

    Deliberately not the git commit: a commit that touches only studies, reports or docs keeps
    the stored cases valid (each record still names the commit that computed it)."""
    root = Path(__file__).resolve().parents[2]
    h = hashlib.sha256()
    for name in NUMERICAL_SOURCES:
        p = root / name
        for f in sorted(p.rglob("*.py")) if p.is_dir() else [p]:
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    v = versions()
    libs = ",".join(f"{k}={v.get(k)}" for k in ("numpy", "numba", "scipy"))
    return f"{v.get('sph-acoustics-bench')}+src.{h.hexdigest()[:12]}+{libs}"


def _failed_rows(spec: dict, message: str) -> list[dict]:
    problem = get_problem(spec["problem"], **spec["problem_params"])
    row0 = base_row(problem, spec["method"], Discretisation(**spec["disc"]))
    return [{**row0, "t": t, **{k: math.nan for k in EPS_KEYS}, "diverged": False,
             "error": message} for t in spec["times"]]


def run_spec(task: tuple) -> tuple[dict, dict | None]:
    """Run one case (in a worker); every outcome, even an exception, becomes a record."""
    spec, key, code, context = task
    import numba
    # thread-local in numba: set here, in the thread that runs the case (Dask runs tasks in
    # a thread of its own, not the one a worker initialiser ran in)
    set_numba_threads(context.get("threads"))
    w0 = time.perf_counter()
    arrays = None
    try:
        problem = get_problem(spec["problem"], **spec["problem_params"])
        disc = Discretisation(**spec["disc"])
        capture = CAPTURES[spec["capture"]] if spec["capture"] else None
        res = run_case(problem, spec["method"], disc, list(spec["times"]),
                       keep_fields=capture is not None)
        rows = res.records
        status = "diverged" if any(r["diverged"] for r in rows) else "done"
        error = next((r["error"] for r in rows if r["error"]), "")
        if capture is not None and res.fields:
            arrays = capture(problem, disc, res.fields)
        tb = ""
    except Exception as exc:  # recorded, and the study carries on
        status, error, tb = "failed", f"{type(exc).__name__}: {exc}", traceback.format_exc()
        rows = _failed_rows(spec, error)
    worker = {"pid": os.getpid(), "numba_threads": numba.get_num_threads(), **context}
    return _record(task, status, error, tb, rows, worker, time.perf_counter() - w0), arrays


def _record(task: tuple, status: str, error: str, tb: str, rows: list[dict], worker: dict,
            elapsed: float) -> dict:
    spec, key, code, _ = task
    return {"format": 1, "key": key, "code_version": code, "spec": spec, "status": status,
            "error": error, "traceback": tb, "rows": rows, "provenance": provenance(),
            "worker": worker, "elapsed_s": elapsed,
            "finished": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}


def _broken(task: tuple, exc: BaseException) -> tuple[dict, None]:
    """The record of a case whose worker died (killed, out of memory)."""
    msg = f"worker lost: {type(exc).__name__}: {exc}"
    return _record(task, "failed", msg, "", _failed_rows(task[0], msg), task[3], math.nan), None


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: finished cases are on disk, the rest is left."""


def _on_sigterm(signum, frame):
    raise _Terminated()


def _warm_up(specs: list[dict]) -> None:
    """Compile (or load from cache) every method's kernels before a timed serial study."""
    seen = set()
    for spec in sorted(specs, key=lambda s: s["disc"]["dx"], reverse=True):
        if spec["method"] in seen:
            continue
        seen.add(spec["method"])
        problem = get_problem(spec["problem"], **spec["problem_params"])
        disc = Discretisation(**spec["disc"])
        run_case(problem, spec["method"], disc, [3 * disc.dt], keep_fields=False)


def run_study(study: Study, out: Path, quick: bool = False, resume: bool = False, jobs: int = 1,
              executor: str = "local", scheduler: str | None = None,
              store: Path | None = None, only: tuple[str, ...] = ()) -> tuple[list[str], dict]:
    """Run (or, with ``resume``, complete) a study; every finished case is stored at once.

    ``only`` (method names) refreshes just those methods' cases: every other case keeps the
    record the study's existing ``meta.json`` lists for it (checked to be the same case; it
    names the code version that computed it), so a change to one method does not recompute
    the others. Each row of ``runs.csv`` carries its record's code version."""
    if study.serial and (jobs != 1 or executor != "local"):
        raise ValueError(f"study {study.name!r} measures CPU time: it runs serially in this "
                         "process (--jobs 1 --executor local); never time inside a parallel sweep")
    ex = get_executor(executor, jobs, scheduler)  # refuses bad choices before any work
    specs = study.cases(quick)
    for s in specs:  # every case checked before any is run
        problem, disc, _ = s.resolve()
        get_method(s.method).check(problem, disc)
    code = code_version()
    canon = [s.canonical() for s in specs]
    keys = [case_key(c, code) for c in canon]
    out = Path(out)
    cs = CaseStore(Path(store) if store else out / "cases")
    kept = _kept_keys(study, out, cs, canon, only) if only else {}
    keys = [kept.get(i, k) for i, k in enumerate(keys)]
    out.mkdir(parents=True, exist_ok=True)
    meta = {"study": study.name, "description": study.description, "quick": quick,
            "command": sys.argv, "store": relpath(cs.root, out), "executor": executor,
            "jobs": jobs, "scheduler": scheduler, "code_version": code,
            "refreshed_methods": list(only) or "all",
            "started": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "status": "running", "cases": [{"key": k, "tags": s.tags} for k, s in zip(keys, specs)],
            **provenance()}
    write_json(out / "meta.json", meta)

    def reusable(key: str) -> bool:
        rec = cs.load(key) if resume else None
        if rec is None or rec["status"] == "failed":
            return False
        return not study.serial or rec["worker"].get("concurrency") == 1

    todo, seen = [], set(kept.values())
    for k, c in zip(keys, canon):
        if k not in seen and not reusable(k):
            todo.append((c, k, code, {"executor": executor, "concurrency": jobs,
                                      "threads": threads_per_worker(jobs) if jobs > 1 else None}))
        seen.add(k)
    print(f"{study.name}: {len(set(keys))} cases, {len(set(keys)) - len(todo)} already stored, "
          f"{len(todo)} to run ({executor}, {jobs} job{'s' if jobs > 1 else ''})", file=sys.stderr)
    old = signal.signal(signal.SIGTERM, _on_sigterm) if _main_thread() else None
    try:
        if study.serial and todo:
            _warm_up([t[0] for t in todo])
        from tqdm import tqdm
        with tqdm(total=len(todo), desc=study.name, unit="case", file=sys.stderr) as bar:
            for _, (record, arrays) in ex.map_unordered(run_spec, todo, _broken):
                cs.save(record, arrays)
                bar.update()
                if record["status"] != "done":
                    bar.write(f"{study.name}: case {record['key']} {record['status']}: "
                              f"{record['error']}", file=sys.stderr)
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    meta.update(status="finished",
                finished=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
    write_json(out / "meta.json", meta)
    return report_study(out), meta


def _identity(spec: dict) -> dict:
    """A stored canonical spec reduced to what determines its method's numbers (records
    written before keys left out the options a method does not read still have them)."""
    disc = Discretisation(**spec["disc"]).identity(get_method(spec["method"]))
    return {**spec, "disc": disc}


def _kept_keys(study: Study, out: Path, cs: CaseStore, canon: list[dict],
               only: tuple[str, ...]) -> dict[int, str]:
    """For ``run_study(only=...)``: case index -> the stored key the study's last run used,
    for every case of a method not in ``only``. Refuses (before any work) if the study has no
    earlier run there, lists other cases, or a record is missing or is of another case."""
    import json
    unknown = sorted(set(only) - {c["method"] for c in canon})
    if unknown:
        raise ValueError(f"study {study.name!r} has no {', '.join(unknown)} cases; its methods: "
                         f"{', '.join(sorted({c['method'] for c in canon}))}")
    try:
        old = json.loads((out / "meta.json").read_text())["cases"]
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"refreshing only {', '.join(only)} needs the study's earlier run in "
                         f"{out} ({exc}); run the whole study") from None
    if len(old) != len(canon):
        raise ValueError(f"{out}/meta.json lists {len(old)} cases, the study now has "
                         f"{len(canon)}; run the whole study")
    kept = {}
    for i, c in enumerate(canon):
        if c["method"] in only:
            continue
        rec = cs.load(old[i]["key"])
        if rec is None or _identity(rec["spec"]) != c or rec["status"] == "failed":
            raise ValueError(f"case {i} ({c['method']}) of {out}/meta.json has no stored record "
                             "of the same case; run the whole study")
        kept[i] = old[i]["key"]
    return kept


def _main_thread() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()


def load_rows(meta: dict, store: CaseStore) -> pd.DataFrame:
    """One row per case x output time, in the study's case order, with the study's tags and
    how the case ran (numba threads, cases running at once), which timing comparisons need."""
    rows, missing = [], []
    for case in meta["cases"]:
        rec = store.load(case["key"])
        if rec is None:
            missing.append(case["key"])
            continue
        for r in rec["rows"]:
            rows.append({"case": case["key"], "status": rec["status"], **case["tags"], **r,
                         "code_version": rec["code_version"],
                         "numba_threads": rec["worker"].get("numba_threads"),
                         "concurrency": rec["worker"].get("concurrency")})
    if missing:
        raise FileNotFoundError(f"{len(missing)} of {len(meta['cases'])} case records are missing "
                                f"or corrupt in {store.root} (first: {missing[0]}); "
                                "complete the study with --resume")
    return pd.DataFrame(rows)


def report_study(out: Path) -> list[str]:
    """Rebuild ``runs.csv`` and every table and figure of the study in ``out`` from its records."""
    from ..studies import get_study
    out = Path(out)
    try:
        import json
        meta = json.loads((out / "meta.json").read_text())
    except (OSError, ValueError) as exc:
        raise FileNotFoundError(f"{out} holds no readable study meta.json ({exc})") from None
    study = get_study(meta["study"])
    store = CaseStore(out / meta["store"])
    rows = load_rows(meta, store)
    write_csv(out / "runs.csv", rows)
    return ["runs.csv", *study.report(StudyData(meta=meta, out=out, rows=rows, store=store))]

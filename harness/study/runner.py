"""Running a study: cases -> keys -> an executor -> records stored the moment each finishes.

Data flow: ``Study.cases(quick, methods)`` -> :class:`CaseSpec` -> canonical spec -> key
(:mod:`harness.study.keys`) -> :func:`run_spec` in an executor -> record stored at once
(:mod:`harness.study.store`) -> :func:`harness.study.report.report_study` (``runs.csv``, then
the study's tables and figures). ``harness report DIR`` repeats only the last step.
"""
from __future__ import annotations

import datetime as _dt
import json
import signal
import sys
from pathlib import Path

from methods import Discretisation, get_method
from problems import PROBLEMS

from ..output.provenance import provenance
from ..output.records import write_json
from .executors import get_executor, threads_per_worker
from .keys import case_key, code_version
from .report import report_study
from .spec import Study
from .store import CaseStore, relpath
from .worker import _broken, _warm_up, run_spec


def spec_code_version(canon: dict) -> str:
    """The code version of one canonical case: its method's, its problem's and the core's."""
    return code_version(get_method(canon["method"]), PROBLEMS.get(canon["problem"]))


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: finished cases are on disk, the rest is left."""


def _on_sigterm(signum, frame):
    raise _Terminated()


def run_study(study: Study, out: Path, quick: bool = False, resume: bool = False, jobs: int = 1, executor: str = "local",
              scheduler: str | None = None, store: Path | None = None,
              only: tuple[str, ...] = (), methods: tuple[str, ...] | None = None
              ) -> tuple[list[str], dict]:
    """Run (or, with ``resume``, complete) a study; every finished case is stored at once.

    ``only`` (method names) refreshes just those methods' cases: every other case keeps the
    record the study's existing ``meta.json`` lists for it (checked to be the same case; it
    names the code version that computed it), so a change to one method does not recompute
    the others. Each row of ``runs.csv`` carries its record's code version. ``methods``
    restricts the study to those registered methods."""
    if study.serial and (jobs != 1 or executor != "local"):
        raise ValueError(f"study {study.name!r} measures CPU time: it runs serially in this "
                         "process (--jobs 1 --executor local); never time inside a parallel sweep")
    ex = get_executor(executor, jobs, scheduler)  # refuses bad choices before any work
    specs = study.cases(quick, methods)
    for s in specs:  # every case checked before any is run
        problem, disc, _ = s.resolve()
        get_method(s.method).check(problem, disc)
    canon = [s.canonical() for s in specs]
    codes = [spec_code_version(c) for c in canon]
    keys = [case_key(c, code) for c, code in zip(canon, codes)]
    out = Path(out)
    cs = CaseStore(Path(store) if store else out / "cases")
    kept = _kept_keys(study, out, cs, canon, only) if only else {}
    keys = [kept.get(i, k) for i, k in enumerate(keys)]
    out.mkdir(parents=True, exist_ok=True)
    meta = {"study": study.name, "description": study.description, "quick": quick,
            "command": sys.argv, "store": relpath(cs.root, out), "executor": executor,
            "jobs": jobs, "scheduler": scheduler, "code_versions": sorted(set(codes)),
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
    for k, c, code in zip(keys, canon, codes):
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
    return report_study(out, {study.name: study}), meta


def _identity(spec: dict) -> dict:
    """A stored canonical spec reduced to what determines its method's numbers (records
    written before keys left out the options a method does not read still have them)."""
    disc = Discretisation.from_dict(spec["disc"]).identity(get_method(spec["method"]))
    return {**spec, "disc": disc}


def _kept_keys(study: Study, out: Path, cs: CaseStore, canon: list[dict],
               only: tuple[str, ...]) -> dict[int, str]:
    """For ``run_study(only=...)``: case index -> the stored key the study's last run used,
    for every case of a method not in ``only``. Refuses (before any work) if the study has no
    earlier run there, lists other cases, or a record is missing or is of another case."""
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



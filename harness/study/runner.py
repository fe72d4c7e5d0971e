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
import time
from contextlib import closing
from pathlib import Path

from methods import Discretisation, get_method
from problems import PROBLEMS

from ..output.provenance import provenance
from ..output.records import write_json
from .executors import WAIT, get_executor, threads_per_worker
from .keys import canonical_json, case_key, code_version
from .report import report_study
from .spec import Study
from .store import NO_SPACE, CaseStore, StoreFullError, relpath
from .worker import _broken, run_spec


def spec_code_version(canon: dict) -> str:
    """The code version of one canonical case: its method's, its problem's and the core's."""
    return code_version(get_method(canon["method"]), PROBLEMS.get(canon["problem"]))


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: finished cases are on disk, the rest is left."""


def _on_sigterm(signum, frame):
    raise _Terminated()


def run_study(study: Study, out: Path, quick: bool = False, resume: bool = False, jobs: int = 1, executor: str = "local",
              scheduler: str | None = None, store: Path | None = None,
              only: tuple[str, ...] = (), methods: tuple[str, ...] | None = None,
              save_fields: Path | None = None) -> tuple[list[str], dict]:
    """Run (or, with ``resume``, complete) a study; every finished case is stored at once.

    ``only`` (method names) refreshes just those methods' cases: every other case keeps the
    record the study's existing ``meta.json`` lists for it (checked to be the same case; it
    names the code version that computed it), so a change to one method does not recompute
    the others. Each row of ``runs.csv`` carries its record's code version. ``methods``
    restricts the study to those registered methods. ``save_fields`` writes the fields of every
    case this run computes as VTK files in ``save_fields/<key>/`` (resumed cases are not rerun).

    Processes sharing a store share the work: each case is claimed just before it runs
    (:class:`harness.study.store.Claims`); a case claimed by another process is come back to
    and its record reused once stored, as is a record another process stored since this study
    started. A full store raises :class:`StoreFullError` (every earlier record intact)."""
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
    t_start = time.time()
    try:
        out.mkdir(parents=True, exist_ok=True)
        meta = {"study": study.name, "description": study.description, "quick": quick,
                "command": sys.argv, "store": relpath(cs.root, out), "executor": executor,
                "jobs": jobs, "scheduler": scheduler, "code_versions": sorted(set(codes)),
                "refreshed_methods": list(only) or "all",
                "started": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                "status": "running",
                "cases": [{"key": k, "tags": s.tags} for k, s in zip(keys, specs)],
                **provenance()}
        write_json(out / "meta.json", meta)
    except OSError as exc:
        raise _no_space(exc, out) from None

    others = _other_versions(cs, canon, codes, set(keys))

    def reusable(rec: dict | None, code: str) -> bool:
        if rec is None or rec["status"] == "failed" or rec.get("code_version") != code:
            return False
        return not study.serial or rec["worker"].get("concurrency") == 1

    todo, seen = [], set(kept.values())
    for k, c, code in zip(keys, canon, codes):
        if k not in seen and not (resume and reusable(cs.load(k), code)):
            todo.append((c, k, code, {"executor": executor, "concurrency": jobs,
                                      "threads": threads_per_worker(jobs) if jobs > 1 else None,
                                      **({"save_fields": str(save_fields)} if save_fields
                                         else {})}))
        seen.add(k)
    ignored = (f"; {others} stored record{'s' if others != 1 else ''} of other code versions "
               "ignored" if others else "")
    print(f"{study.name}: {len(set(keys))} cases, {len(set(keys)) - len(todo)} already stored, "
          f"{len(todo)} to run ({executor}, {jobs} job{'s' if jobs > 1 else ''}){ignored}",
          file=sys.stderr)

    def stored_meanwhile(task: tuple) -> bool:
        """A record of the case that another process stored since this study started."""
        path = cs.json_path(task[1])
        try:
            if path.stat().st_mtime < t_start - FRESH_SLACK:
                return False
        except FileNotFoundError:
            return False
        rec = cs.load(task[1])
        return rec is not None and rec.get("code_version") == task[2] and \
            (not study.serial or rec["worker"].get("concurrency") == 1)

    from tqdm import tqdm
    from_others: list[str] = []
    old = signal.signal(signal.SIGTERM, _on_sigterm) if _main_thread() else None
    try:
        with cs.claims(log=lambda msg: tqdm.write(msg, file=sys.stderr)) as claims:
            def take(task: tuple) -> str:
                """'mine' (claimed by this process), 'stored' (by another one) or 'theirs'."""
                if stored_meanwhile(task):
                    return "stored"
                if not claims.acquire(task[1]):
                    return "theirs"
                if stored_meanwhile(task):  # finished by another process just before the claim
                    claims.release(task[1])
                    return "stored"
                return "mine"

            def claimed_tasks():
                """The cases to run, each claimed just before it is handed to the executor;
                cases claimed by other processes are come back to until their record is
                stored (reused) or their claim is released or stale (then run here)."""
                pending, waiting = list(todo), False
                while pending:
                    rest, progress = [], False
                    for task in pending:
                        state = take(task)
                        if state == "mine":
                            progress = True
                            yield task
                        elif state == "stored":
                            progress = True
                            from_others.append(task[1])
                            bar.update()
                        else:
                            rest.append(task)
                    pending = rest
                    if pending and not progress:  # only others' cases are left: wait for them
                        if not waiting:
                            waiting = True
                            bar.write(f"{study.name}: {len(pending)} case(s) claimed by other "
                                      f"processes ({_holders(claims, pending)}); waiting for "
                                      "their records", file=sys.stderr)
                        yield WAIT

            written: list[int] = []
            with tqdm(total=len(todo), desc=study.name, unit="case", file=sys.stderr) as bar, \
                    closing(ex.map_unordered(run_spec, claimed_tasks(), _broken)) as results:
                for _, (record, arrays) in results:
                    try:
                        written.append(cs.save(record, arrays))
                    except StoreFullError as exc:
                        left = len(todo) - len(written) - len(from_others)
                        per_case = (sum(written) // len(written)) if written else exc.needed
                        raise exc.with_remaining(left, per_case) from None
                    claims.release(record["key"])
                    bar.update()
                    if record["status"] != "done":
                        bar.write(f"{study.name}: case {record['key']} {record['status']}: "
                                  f"{record['error']}", file=sys.stderr)
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    if from_others:
        print(f"{study.name}: {len(from_others)} case(s) computed meanwhile by another process "
              "sharing the store, reused", file=sys.stderr)
    try:
        meta.update(status="finished",
                    finished=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
        write_json(out / "meta.json", meta)
        return report_study(out, {study.name: study}), meta
    except OSError as exc:
        raise _no_space(exc, out) from None


#: a record whose file is at most this much older than the study's start counts as stored
#: meanwhile by another process (file-system clocks run a little behind ``time.time()``)
FRESH_SLACK = 1.0


def _no_space(exc: OSError, out: Path) -> Exception:
    """A full disk while writing the study's own files (meta.json, runs.csv, tables):
    a :class:`StoreFullError` naming the folder; any other OSError as it is."""
    if exc.errno not in NO_SPACE:
        return exc
    where = Path(exc.filename).parent if exc.filename else out
    return StoreFullError(where, f"the study's own files ({Path(exc.filename or out).name})", 0,
                          label="the study folder")


def _holders(claims, pending: list[tuple]) -> str:
    who = set()
    for task in pending:
        info, _ = claims.holder(task[1])
        if info:
            who.add(f"pid {info['pid']} on {info['host']}")
    return ", ".join(sorted(who)) or "released meanwhile"


def _other_versions(cs: CaseStore, canon: list[dict], codes: list[str], keys: set[str]) -> int:
    """How many stored records are of one of these cases but of another code version (written
    by older or newer code): they have other keys, so they are never read as data; counted
    for the study's one-line summary."""
    if not cs.root.is_dir():
        return 0
    want = {canonical_json(c): code for c, code in zip(canon, codes)}
    n = 0
    for path in cs.root.glob("*.json"):
        if path.stem in keys:  # the study's own records
            continue
        try:
            rec = json.loads(path.read_text())
            spec = rec["spec"]
            text = canonical_json(spec)
            if text not in want:
                text = canonical_json(_identity(spec))
        except Exception:  # a corrupt record, or one of a method no longer registered
            continue
        if text in want and rec.get("code_version") != want[text]:
            n += 1
    return n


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



"""``harness store DIR [--check] [--gc [--apply]] [--results DIR]``: what a case store holds.

Lists the records by status and code version; ``--check`` verifies every record (the JSON
parses, is of this record format, names its own key, the key is the hash of its spec and code
version, its arrays load) and exits 1 if one fails; ``--gc`` lists the records that no study's
``meta.json`` refers to (the studies in ``--results``, by default the store's parent folder and
its subfolders) and removes them, with their arrays, only with ``--apply``.
"""
from __future__ import annotations

import time
from collections import Counter, defaultdict
from pathlib import Path

from problems.exceptions import UsageError

from ..study.store import CaseStore, claim_state, store_files, studies_using, verify_record

EXIT_CHECK_FAILED = 1
#: temporary files older than this (seconds) are left-overs of a killed writer; --gc removes them
TMP_AGE = 3600


def _size(paths) -> int:
    return sum(p.stat().st_size for p in paths if p.exists())


def _mb(n: int) -> str:
    return f"{n / 1e6:.1f} MB"


def _describe(rec: dict | None) -> str:
    if not rec or not isinstance(rec.get("spec"), dict):
        return ""
    s = rec["spec"]
    d = s.get("disc", {}) if isinstance(s.get("disc"), dict) else {}
    return (f"{s.get('problem')} {s.get('method')} dx {d.get('dx')} {d.get('layout', '')} "
            f"delta {d.get('delta')} seed {d.get('seed')}: {rec.get('status')}, "
            f"{rec.get('code_version')}")


def cmd_store(args) -> int:
    store = CaseStore(Path(args.dir))
    if not store.root.is_dir():
        raise UsageError(f"{store.root} is not a folder")
    if args.apply and not args.gc:
        raise UsageError("--apply removes what --gc lists: give --gc too")
    files = store_files(store)
    records, failed = {}, []
    for path in files["records"]:
        rec, bad = verify_record(store, path) if args.check else (store.load(path.stem, quiet=True), [])
        if rec is None and not args.check:
            bad = ["is unreadable, corrupt or of another record format (see --check)"]
        records[path.stem] = rec
        if bad:
            failed.append((path, bad))

    # -- the listing
    ok = {k: r for k, r in records.items() if r is not None}
    by_status = Counter(r.get("status") for r in ok.values())
    by_code: dict[str, Counter] = defaultdict(Counter)
    for r in ok.values():
        by_code[r.get("code_version", "?")][r.get("status")] += 1
    total = _size(files["records"] + files["arrays"])
    print(f"{store.root}: {len(files['records'])} records ({_mb(total)} with arrays): "
          + ", ".join(f"{by_status[s]} {s}" for s in ("done", "diverged", "failed")))
    print(f"  {len(by_code)} code version{'s' if len(by_code) != 1 else ''}:")
    for code, cnt in sorted(by_code.items(), key=lambda kv: -sum(kv[1].values())):
        print(f"    {sum(cnt.values()):5d}  {code}  ("
              + ", ".join(f"{n} {s}" for s, n in sorted(cnt.items())) + ")")
    orphans = [p for p in files["arrays"] if p.stem not in records]
    now = time.time()
    claims = [(p, claim_state(_text(p), p.stat().st_mtime)[1]) for p in files["claims"]]
    stale_claims = [p for p, why in claims if why]
    old_tmp = [p for p in files["temporary"] if now - p.stat().st_mtime > TMP_AGE]
    print(f"  other files: {len(claims)} claim(s) ({len(stale_claims)} stale), "
          f"{len(files['temporary'])} temporary file(s) ({len(old_tmp)} older than "
          f"{TMP_AGE // 3600} h), {len(orphans)} array file(s) without a record, "
          f"{len(files['other'])} other")

    code = 0
    if args.check or failed:
        for path, bad in failed:
            print(f"  FAILED {path.name}: {'; '.join(bad)}")
        verb = "verified" if args.check else "read"
        print(f"check: {len(files['records']) - len(failed)} of {len(files['records'])} records "
              f"{verb}, {len(failed)} failed")
        if args.check and failed:
            code = EXIT_CHECK_FAILED

    if args.gc:
        code = max(code, _gc(args, store, records, files, orphans, stale_claims, old_tmp))
    return code


def _text(p: Path) -> str:
    try:
        return p.read_text()
    except OSError:
        return ""


def _gc(args, store, records, files, orphans, stale_claims, old_tmp) -> int:
    results = [Path(r) for r in args.results] if args.results else [store.root.parent]
    studies = studies_using(store, results)
    if not studies:
        raise UsageError(f"no study's meta.json in {', '.join(map(str, results))} (or its "
                         f"subfolders) refers to the store {store.root}; nothing is known to be "
                         "unused. Name the studies' parent folder with --results")
    used = {c["key"] for _, meta in studies for c in meta["cases"]}
    missing = sorted(used - set(records))
    claimed = {p.stem for p in files["claims"]} - {p.stem for p in stale_claims}
    unused = [k for k in sorted(records) if k not in used and k not in claimed]
    paths = [p for k in unused for p in (store.json_path(k), store.npz_path(k)) if p.exists()]
    junk = orphans + stale_claims + old_tmp
    print(f"gc: {len(studies)} studies refer to {len(used)} records "
          f"({', '.join(m.parent.name for m, _ in studies)})")
    print(f"gc: {len(unused)} record(s) no study refers to ({_mb(_size(paths))}); "
          f"{len(junk)} left-over file(s) (arrays without a record, stale claims, temporary "
          "files of killed writers)")
    for k in unused:
        print(f"  {k}  {_describe(records[k]) or 'unreadable'}")
    for p in junk:
        print(f"  {p.name}")
    if missing:
        print(f"gc: {len(missing)} record(s) referred to by studies are missing from the store "
              f"(first {missing[0]}): complete those studies with --resume")
    if args.apply:
        for p in paths + junk:
            p.unlink(missing_ok=True)
        print(f"gc: removed {len(unused)} record(s) and {len(junk)} left-over file(s)")
    else:
        print("gc: dry run, nothing removed; --apply removes them")
    return EXIT_CHECK_FAILED if missing else 0


def add_parser(sub) -> None:
    st = sub.add_parser("store", help="list, verify and clean a case store")
    st.add_argument("dir", help="the case store folder, e.g. results/cases")
    st.add_argument("--check", action="store_true",
                    help="verify every record (JSON, format, key, arrays); exit 1 if one fails")
    st.add_argument("--gc", action="store_true",
                    help="list records no study refers to (dry run unless --apply)")
    st.add_argument("--apply", action="store_true", help="with --gc: remove what it lists")
    st.add_argument("--results", action="append", metavar="DIR",
                    help="a folder of studies (their */meta.json) using this store; repeatable "
                    "(default: the store's parent folder)")
    st.set_defaults(func=cmd_store)

"""Re-key a results tree's case store after the definition of a key changed.

``python -m harness.study.rekey results [--verify K] [--baseline REV] [--dry-run]``:
1. with ``--verify K``, recompute the K cheapest stored cases of each (problem, method, form,
   layout) group among the records whose key changes and compare every row value but timings with the record, exactly; any
   difference stops the migration before anything is written. With ``--baseline REV`` the
   sample is compared instead, exactly, with its recomputation by the code of git revision
   REV on this machine (a temporary worktree): the records may come from another kind of CPU,
   whose libm and SIMD paths round differently, and the question a re-key asks is whether
   the code change altered any number;
2. give every record that a committed study lists a new key, built from its canonical spec and
   the current code version of its method and problem, write it under that key (the record
   keeps ``rekeyed_from``: its old key and code version), point each study's ``meta.json`` at
   the new keys and remove the old files of the records moved.
Records no study lists are left as they are.
"""
from __future__ import annotations

import argparse
import json
import math
import pickle
import shutil
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

import numpy as np

from methods.base import COMMON_FIELDS

from ..output.records import write_json
from .keys import case_key
from .runner import _identity, spec_code_version
from .store import CaseStore
from .worker import run_spec

#: row fields that are measurements of time or of the machine, not numbers of the case
TIMING_PREFIXES = ("wall_", "cpu_")


def _studies(results: Path) -> list[tuple[Path, dict]]:
    out = []
    for m in sorted(results.glob("*/meta.json")):
        meta = json.loads(m.read_text())
        if "cases" in meta and "store" in meta:
            out.append((m, meta))
    return out


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def compare_rows(stored: list[dict], fresh: list[dict]) -> list[str]:
    """Every differing non-timing value, as text (empty when the rows agree exactly)."""
    diffs = []
    for i, (s, f) in enumerate(zip(stored, fresh)):
        for k, v in s.items():
            if k.startswith(TIMING_PREFIXES) or k in ("code_version",):
                continue
            if k in f and not _same(v, f[k]):
                diffs.append(f"row {i} {k}: stored {v!r}, recomputed {f[k]!r}")
    if len(stored) != len(fresh):
        diffs.append(f"{len(stored)} stored rows, {len(fresh)} recomputed")
    return diffs


def _form(disc: dict) -> tuple[tuple[str, str], ...]:
    """A case's method options (csph's correction, fdtd's order and time update, ...): each
    combination selects kernels of its own."""
    return tuple(sorted((k, str(v)) for k, v in disc.items() if k not in COMMON_FIELDS))


def sample(records: list[dict], per_group: int) -> list[dict]:
    """The ``per_group`` cheapest records (points x steps) of each problem, method, form,
    layout and code version that computed them."""
    groups = defaultdict(list)
    for r in records:
        s = r["spec"]
        form = _form(s["disc"])
        computed_by = r.get("rekeyed_from", {}).get("code_version", r["code_version"])
        groups[(s["problem"], s["method"], form, s["disc"].get("layout"), computed_by)].append(r)
    cost = lambda r: max((row.get("n_points") or 0) * (row.get("steps") or 0) for row in r["rows"])  # noqa: E731
    return [r for g in groups.values() for r in sorted(g, key=cost)[:per_group]]


#: run by the baseline worktree's own Python imports: each spec's rows and arrays, pickled
_BASELINE = """
import pickle, sys
sys.meta_path = [f for f in sys.meta_path if "editable" not in type(f).__module__]
sys.path.insert(0, ".")
import json
from harness.study.runner import _identity
from harness.study.worker import run_spec
out = []
for spec in json.load(open(sys.argv[1])):
    rec, arrays = run_spec((_identity(spec), "baseline", "", {"threads": None}))
    out.append((rec["rows"], None if arrays is None else {k: arrays[k] for k in arrays}))
pickle.dump(out, open(sys.argv[2], "wb"))
"""


def baseline_runs(results: Path, rev: str, specs: list[dict]) -> list[tuple[list, dict | None]]:
    """(rows, arrays) of each stored spec as the code of git revision ``rev`` computes it on
    this machine, in a temporary worktree of the repository that holds ``results``."""
    top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=results, check=True,
                         capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "baseline"
        subprocess.run(["git", "worktree", "add", "--detach", str(wt), rev], cwd=top,
                       check=True, capture_output=True)
        try:
            (Path(tmp) / "specs.json").write_text(json.dumps(specs))
            subprocess.run([sys.executable, "-c", _BASELINE, str(Path(tmp) / "specs.json"),
                            str(Path(tmp) / "out.pkl")], cwd=wt, check=True)
            return pickle.loads((Path(tmp) / "out.pkl").read_bytes())
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=top,
                           capture_output=True)


def _array_diffs(old: dict, new: dict) -> list[str]:
    # NaN where a capture has nothing to measure (e.g. no quiet interface band) is the same
    # result: compare it as equal
    return [f"array {k} differs" for k in old
            if not np.array_equal(old[k], new[k], equal_nan=old[k].dtype.kind == "f")]


def verify(store: CaseStore, records: list[dict], per_group: int,
           baseline: list[tuple[list, dict | None]] | None = None) -> int:
    """Recompute a sample; print each comparison (with the record, or with ``baseline``:
    the same sample computed by other code, see :func:`baseline_runs`); return the number of
    disagreements."""
    bad = 0
    for i, rec in enumerate(sample(records, per_group)):
        canon = _identity(rec["spec"])
        fresh, arrays = run_spec((canon, rec["key"], "", {"threads": None}))
        if baseline is not None:
            rows, ref = baseline[i]
            diffs = compare_rows(rows, fresh["rows"])
            if ref is not None and arrays is not None:
                diffs += _array_diffs(ref, arrays)
        else:
            diffs = compare_rows(rec["rows"], fresh["rows"])
            if rec.get("arrays") and arrays is not None:
                diffs += _array_diffs(store.arrays(rec["key"]), arrays)
        s = canon["disc"]
        form = " ".join(f"{k}={v}" for k, v in _form(s))
        print(f"verify {rec['key']} {canon['problem']} {canon['method']} {form} "
              f"{s['layout']} delta {s['delta']} dx {s['dx']}: "
              f"{'identical' if not diffs else '; '.join(diffs[:3])}")
        bad += bool(diffs)
    return bad


def _baseline_for(results: Path, records: list[dict], per_group: int, rev: str | None):
    if rev is None or not per_group:
        return None
    return baseline_runs(results, rev, [r["spec"] for r in sample(records, per_group)])


def new_keys(records: dict[str, dict]) -> dict[str, str]:
    """Each record's key under the current code: its canonical spec and code version."""
    out = {}
    for k, rec in records.items():
        canon = _identity(rec["spec"])
        out[k] = case_key(canon, spec_code_version(canon))
    return out


def rekey(results: Path, per_group: int = 0, dry_run: bool = False,
          baseline: str | None = None) -> dict:
    studies = _studies(results)
    stores = {(m.parent / meta["store"]).resolve() for m, meta in studies}
    if len(stores) != 1:
        raise SystemExit(f"expected one shared store, found {sorted(map(str, stores))}")
    store = CaseStore(stores.pop())
    keys = sorted({c["key"] for _, meta in studies for c in meta["cases"]})
    records = {k: store.load(k) for k in keys}
    missing = [k for k, r in records.items() if r is None]
    if missing:
        raise SystemExit(f"{len(missing)} listed records are missing (first {missing[0]})")
    mapping = new_keys(records)
    # only the records whose key changes need the check: the others' code is as it was
    recs = [records[k] for k in mapping if mapping[k] != k]
    if per_group and verify(store, recs, per_group,
                            _baseline_for(results, recs, per_group, baseline)):
        raise SystemExit("recomputed cases differ from their records: nothing re-keyed")
    for k, rec in records.items():
        if dry_run or mapping[k] == k:
            continue
        canon = _identity(rec["spec"])
        code = spec_code_version(canon)
        new = {**rec, "key": mapping[k], "code_version": code, "spec": canon,
               "rekeyed_from": {"key": k, "code_version": rec["code_version"]}}
        if rec.get("arrays"):
            shutil.copyfile(store.npz_path(k), store.npz_path(mapping[k]))
            new["arrays"] = store.npz_path(mapping[k]).name
        write_json(store.json_path(mapping[k]), new)
    if len(set(mapping.values())) != len(mapping):
        raise SystemExit("two listed records map to one new key; nothing changed in meta.json")
    if not dry_run:
        for path, meta in studies:
            for c in meta["cases"]:
                c["key"] = mapping[c["key"]]
            write_json(path, meta)
        for k, nk in mapping.items():
            if nk != k:
                store.json_path(k).unlink()
                if store.npz_path(k).exists():
                    store.npz_path(k).unlink()
    print(f"re-keyed {sum(k != v for k, v in mapping.items())} of {len(mapping)} records "
          f"listed by {len(studies)} studies{' (dry run)' if dry_run else ''}")
    return mapping


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m harness.study.rekey", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="the results folder (its studies share one store)")
    ap.add_argument("--verify", type=int, default=0, metavar="K",
                    help="recompute the K cheapest cases of each group first")
    ap.add_argument("--baseline", metavar="REV",
                    help="with --verify: compare with the sample as git revision REV computes "
                         "it on this machine, instead of with the stored records")
    ap.add_argument("--dry-run", action="store_true")
    ap.add_argument("--verify-only", action="store_true",
                    help="recompute the sample and compare, change nothing")
    args = ap.parse_args(argv)
    if args.verify_only:
        studies = _studies(Path(args.results))
        store = CaseStore((studies[0][0].parent / studies[0][1]["store"]).resolve())
        keys = sorted({c["key"] for _, meta in studies for c in meta["cases"]})
        loaded = {k: store.load(k) for k in keys}
        mapping = new_keys(loaded)
        recs = [loaded[k] for k in keys if mapping[k] != k]
        k = args.verify or 1
        return 1 if verify(store, recs, k, _baseline_for(Path(args.results), recs, k,
                                                         args.baseline)) else 0
    rekey(Path(args.results), args.verify, args.dry_run, args.baseline)
    return 0


if __name__ == "__main__":
    sys.exit(main())

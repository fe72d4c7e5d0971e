"""A study's report from its stored records: ``runs.csv``, then the study's tables and figures."""
from __future__ import annotations

import json
import sys
from collections.abc import Mapping
from pathlib import Path

import pandas as pd

from ..analysis.candidate_norms import candidate_norms, problem_of
from ..analysis.relative import relative_error
from ..output.records import write_csv
from .spec import Study, StudyData
from .store import CaseStore


def load_rows(meta: dict, store: CaseStore) -> pd.DataFrame:
    """One row per case x output time, in the study's case order, with the study's tags, the
    candidate published norms [E29] and how the case ran (numba threads, cases running at
    once), which timing comparisons need."""
    rows, missing = [], []
    for case in meta["cases"]:
        rec = store.load(case["key"])
        if rec is None:
            missing.append(case["key"])
            continue
        pb = problem_of(rec["spec"]["problem"], rec["spec"].get("problem_params", {}))
        for r in rec["rows"]:
            # eps_rel from what the record holds: eps_pre over the problem's signal RMS
            rel = relative_error(r, pb)
            rows.append({"case": case["key"], "status": rec["status"], **case["tags"], **r,
                         "eps_rel": rel, **candidate_norms(r, pb),
                         "code_version": rec["code_version"],
                         "numba_threads": rec["worker"].get("numba_threads"),
                         "concurrency": rec["worker"].get("concurrency")})
    if missing:
        raise FileNotFoundError(f"{len(missing)} of {len(meta['cases'])} case records are missing "
                                f"or corrupt in {store.root} (first: {missing[0]}); "
                                "complete the study with --resume")
    return pd.DataFrame(rows)


def report_study(out: Path, studies: Mapping[str, Study]) -> list[str]:
    """Rebuild ``runs.csv`` and every table and figure of the study in ``out`` from its records
    (``studies``: the registry, passed down by the caller)."""
    out = Path(out)
    try:
        meta = json.loads((out / "meta.json").read_text())
    except (OSError, ValueError) as exc:
        raise FileNotFoundError(f"{out} holds no readable study meta.json ({exc})") from None
    if meta.get("study") not in studies:
        raise ValueError(f"{out}/meta.json names study {meta.get('study')!r}; known studies: "
                         f"{', '.join(studies)}")
    study = studies[meta["study"]]
    store = CaseStore(out / meta["store"])
    print(f"report {meta['study']}: {len(meta.get('cases', []))} records -> tables and figures",
          file=sys.stderr, flush=True)
    rows = load_rows(meta, store)
    write_csv(out / "runs.csv", rows)
    return ["runs.csv", *study.report(StudyData(meta=meta, out=out, rows=rows, store=store))]

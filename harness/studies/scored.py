"""A study's figures with an outside code's points (``harness score --study``): which study a
folder holds, whether an outside run can join its figures (the same problem and parameters, the
error and the time its figures show), and the drawing, into a folder of the user's, never the
study's own."""
from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from problems import Problem, get_problem
from problems.exceptions import UsageError

from ..analysis.outside import Outside
from ..study.spec import Study
from ..study.store import CaseStore
from . import STUDIES
from .cost import scored_figures as plane_figures


@dataclass(frozen=True)
class StudyFigures:
    """A study's output folder opened for an outside run on ``problem``: its rows, the error
    its figures plot (``metric``) and the time they show it at (``t``)."""

    study: Study
    folder: Path
    rows: pd.DataFrame
    metric: str
    t: float

    def draw(self, points: pd.DataFrame, out: Path) -> list[Path]:
        """The study's accuracy-cost and error-against-dx figures with ``points`` added."""
        draw = self.study.scored_figures or plane_figures
        return draw(self.rows, points, Path(out))


def results_tree(folder: Path) -> Path:
    """The tree a study's folder belongs to: its parent when that holds other studies' folders
    too (a results tree such as the committed ``results/``), else the folder itself."""
    folder = Path(folder).resolve()
    siblings = [d for d in folder.parent.iterdir() if d != folder and (d / "meta.json").is_file()]
    return folder.parent if siblings else folder


def inside(path: Path, root: Path) -> bool:
    """Whether ``path`` is ``root`` or lies under it."""
    p, r = Path(path).resolve(), Path(root).resolve()
    return p == r or r in p.parents


def open_study(folder: Path, problem: Problem) -> StudyFigures:
    """The study in ``folder`` ready to take an outside point on ``problem``; refused (before
    any work) when the folder is not a study's, has no cases of the problem, or runs it with
    other parameters."""
    folder = Path(folder)
    try:
        meta = json.loads((folder / "meta.json").read_text())
    except (OSError, ValueError):
        raise UsageError(f"--study {folder}: no readable meta.json (is it a study's output "
                         "folder, e.g. results/cputime?)") from None
    name = meta.get("study")
    if name not in STUDIES:
        raise UsageError(f"--study {folder}: meta.json names study {name!r}; known studies: "
                         f"{', '.join(STUDIES)}")
    try:
        rows = pd.read_csv(folder / "runs.csv")
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError):
        raise UsageError(f"--study {folder}: no readable runs.csv (rebuild it with harness "
                         f"report {folder})") from None
    rows = rows[rows["status"] == "done"]
    have = list(pd.unique(rows["problem"]))
    if problem.name not in have:
        raise UsageError(f"--study {folder}: the {name} study has no finished cases of problem "
                         f"{problem.name}; its problems: {', '.join(map(str, have)) or 'none'}")
    _check_params(folder, meta, problem)
    study = STUDIES[name]
    mine = rows[rows["problem"] == problem.name]
    return StudyFigures(study, folder, rows, study.scored_metric, float(mine["t"].max()))


def _check_params(folder: Path, meta: dict, problem: Problem) -> None:
    """Refuse a problem whose parameters none of the study's cases of it ran (the records in
    the study's store say which); a store that cannot be read is reported and not checked."""
    store = CaseStore(folder / meta.get("store", "cases"))
    seen = []
    for case in meta.get("cases", []):
        rec = store.load(case["key"], quiet=True)
        if rec is None or rec["spec"].get("problem") != problem.name:
            continue
        params = rec["spec"].get("problem_params", {})
        if get_problem(problem.name, **params) == problem:
            return
        seen.append(params)
    if not seen:
        print(f"harness: warning: --study {folder}: its case records are not readable here; "
              f"the {problem.name} parameters of its cases are not compared with yours",
              file=sys.stderr)
        return
    kinds = sorted({json.dumps(p, sort_keys=True) for p in seen})
    raise UsageError(f"--study {folder}: its {problem.name} cases run the parameters "
                     f"{', '.join(kinds)}, not those given (--param); score the same problem")


def check_joinable(fig: StudyFigures, outside_fields: Outside | None,
                   outside_probes: Outside | None) -> None:
    """Refuse an outside run that has nothing to show on the study's figures: no probe
    histories for a probe-error figure, no fields at the time an eps_pre figure shows."""
    name = fig.study.name
    if fig.metric == "eps_pre":
        times = sorted(outside_fields.fields) if outside_fields else []
        if not any(np.isclose(t, fig.t, rtol=1e-12, atol=0) for t in times):
            given = ", ".join(repr(t) for t in times) or "none (no --fields)"
            raise UsageError(f"--study {fig.folder}: the {name} study's figures show eps_pre at "
                             f"t = {fig.t!r} s; the fields given hold t = {given}: score fields "
                             "at that output time")
    elif fig.metric.startswith("probe_") and outside_probes is None:
        raise UsageError(f"--study {fig.folder}: the {name} study's figures show the probe "
                             f"error {fig.metric}; give the probe histories (--probes)")

"""``harness study NAME``: a named study on a resumable case store."""
from __future__ import annotations

import sys
from pathlib import Path

from problems.exceptions import UsageError

from ..output.fields_vtk import require_meshio

from ..studies import STUDIES, get_study
from ..study.executors import EXECUTORS
from ..study.runner import run_study
from .common import EXIT_INTERRUPTED


def _names(text: str) -> tuple[str, ...]:
    return tuple(m for m in text.split(",") if m)


def cmd_study(args) -> int:
    try:
        study = get_study(args.name)
        if args.save_fields:
            require_meshio()  # refused before any work, naming the extra
        out = Path(args.out) if args.out else Path("results") / (study.name + ("-quick" if args.quick else ""))
        files, _ = run_study(study, out, quick=args.quick, resume=args.resume,
                             jobs=args.jobs, executor=args.executor, scheduler=args.scheduler,
                             store=Path(args.store) if args.store else None, only=args.only,
                             methods=args.methods,
                             save_fields=Path(args.save_fields) if args.save_fields else None)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt:
        print("harness: interrupted; finished cases are stored, complete the study with "
              "--resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"wrote {', '.join(str(out / f) for f in files)}")
    return 0


def add_parser(sub) -> None:
    st = sub.add_parser("study", help="run a named study")
    st.add_argument("name", help=f"one of: {', '.join(STUDIES)}")
    st.add_argument("--quick", action="store_true", help="the small variant (CI)")
    st.add_argument("--out", help="output folder (default: results/<name>[-quick])")
    st.add_argument("--resume", action="store_true",
                    help="reuse every finished case in the store instead of recomputing it")
    st.add_argument("--jobs", type=int, default=1, help="cases run at once (default 1)")
    st.add_argument("--executor", default="local", help=f"one of: {', '.join(EXECUTORS)}")
    st.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.1:8786")
    st.add_argument("--store", help="case store folder (default OUT/cases); studies sharing a "
                    "store share their identical cases")
    st.add_argument("--only", type=_names, default=(),
                    help="refresh only these methods' cases (comma-separated); the others keep "
                    "the records of the study's last run in --out")
    st.add_argument("--methods", type=_names, default=None,
                    help="run the study with these registered methods only (default: the "
                    "study's own list, built-ins and plugins)")
    st.add_argument("--save-fields", metavar="DIR",
                    help="write the fields of every case this run computes as VTK files in "
                    "DIR/<case key>/ (.vtu + .pvd, for ParaView; needs the extra 'vtk')")
    st.set_defaults(func=cmd_study)

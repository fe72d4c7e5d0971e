"""``harness bench``: the speed targets measured on this machine."""
from __future__ import annotations

import json
from pathlib import Path

from ..output.records import atomic_write_text, write_json
from ..perf.bench import render, run_bench


def cmd_bench(args) -> int:
    if args.render:
        print(render(json.loads(Path(args.render).read_text())))
        return 0
    out = run_bench(args.quick, args.peers)
    if args.json:  # the numbers first: a rendering bug must not lose a long measurement
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json(path, out)
    text = render(out)
    print(text)
    if args.json:
        atomic_write_text(path.with_suffix(".md"), text)
    return 0


def add_parser(sub) -> None:
    b = sub.add_parser("bench", help="measure the speed targets on this machine")
    b.add_argument("--json", help="write the results here (and a .md beside it)")
    b.add_argument("--quick", action="store_true", help="smaller sizes, a minute or so")
    b.add_argument("--peers", action="store_true",
                   help="also time Devito and PySPH (pip install '.[peers]')")
    b.add_argument("--render", metavar="FILE", help="print the table of an earlier --json file")
    b.set_defaults(func=cmd_bench)

"""``harness list``: the registered problems and methods."""
from __future__ import annotations

from methods import METHODS
from problems import PROBLEMS


def _first_line(cls) -> str:
    return " ".join((cls.__doc__ or "").strip().split("\n\n")[0].split())


def cmd_list(args) -> int:
    print("problems:")
    for name, cls in PROBLEMS.items():
        print(f"  {name:12s} {_first_line(cls)}")
    print("methods:")
    for name, cls in METHODS.items():
        print(f"  {name:12s} layouts: {', '.join(cls.layouts)}; {_first_line(cls)}")
    print("\nequations [E1]...: docs/equations.md; every option: docs/usage.md")
    return 0


def add_parser(sub) -> None:
    ls = sub.add_parser("list", help="list problems and methods")
    ls.set_defaults(func=cmd_list)

"""What a study is: its cases (:class:`CaseSpec`), itself (:class:`Study`) and what its report
reads (:class:`StudyData`)."""
from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from methods import get_method, resolve_discretisation
from problems import get_problem

from .store import CaseStore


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
        disc = resolve_discretisation(problem, method=get_method(self.method), **self.disc)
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
    """``cases(quick, methods)`` lists the cases; ``report(data)`` writes the tables and figures and
    returns their file names. ``serial`` studies (timing) run one case at a time, JIT warm."""

    name: str
    description: str
    make_cases: Callable[..., list[CaseSpec]]
    report: Callable[[StudyData], list[str]]
    serial: bool = False
    #: the methods the study runs by default; None: every registered method
    methods: tuple[str, ...] | None = None
    #: other studies whose records the report reads, from the same results tree
    reads: tuple[str, ...] = ()
    #: ``(rows, extra, out) -> paths``: the study's accuracy-cost and error-against-dx figures
    #: from its ``runs.csv`` rows with outside points ``extra`` added (``harness score``);
    #: None: eps_pre's plane (:func:`harness.studies.cost.scored_figures`)
    scored_figures: Callable[..., list] | None = None
    #: the error those figures plot: eps_pre (fields) or probe_rms (probe histories)
    scored_metric: str = "eps_pre"

    def cases(self, quick: bool, methods: tuple[str, ...] | None = None) -> list[CaseSpec]:
        """The study's cases. ``make_cases`` takes ``(quick, methods)``, or ``(quick)`` for a
        study whose cases name their methods themselves."""
        if len(inspect.signature(self.make_cases).parameters) < 2:
            return self.make_cases(quick)
        from methods import METHODS
        return self.make_cases(quick, self.method_names(METHODS, methods))

    def method_names(self, registry, methods: tuple[str, ...] | None = None) -> tuple[str, ...]:
        """The methods to run: ``methods`` if given (each checked against the registry), else
        the study's own list, else every registered method."""
        names = tuple(methods) if methods else (self.methods or tuple(registry))
        unknown = [m for m in names if m not in registry]
        if unknown:
            raise ValueError(f"unknown method(s) {', '.join(unknown)}; valid choices: "
                             f"{', '.join(registry)}")
        return names

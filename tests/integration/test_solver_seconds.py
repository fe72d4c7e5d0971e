"""Solver seconds never include the problem's exact solution: with every exact-solution call
made to cost 1000 s more (on a patched clock), a method's solver phases stay as they were,
on every problem it runs, while the exact-solution phase and the error evaluation carry the
added seconds."""
from __future__ import annotations

import time

import pytest

from harness.study.case import run_case
from methods import METHODS, get_method, resolve_discretisation
from problems import PROBLEMS, get_problem

#: coarse enough to set up in about a second, fine enough for every method to run the problem
DX = {"plane-wave": 0.1, "gaussian": 0.4, "wall": 0.4, "interface": 0.25, "cylinder": 0.125,
      "fluid-cylinder": 0.125}
INFLATE = 1000.0  # seconds added to both clocks by each exact-solution call
SOLVER_PHASES = ("setup", "neighbour", "step", "probe")


def test_every_problem_has_a_coarse_level():
    assert set(DX) == set(PROBLEMS)


@pytest.mark.parametrize("problem", sorted(PROBLEMS))
@pytest.mark.parametrize("method", list(METHODS))
def test_solver_seconds_exclude_the_exact_solution(method, problem, monkeypatch):
    pb = get_problem(problem)
    cls = get_method(method)
    disc = resolve_discretisation(pb, method=cls, dx=DX[problem])
    try:
        cls.check(pb, disc)
    except ValueError as exc:
        pytest.skip(f"{method} does not run {problem}: {exc}")
    calls = [0]
    real_exact = type(pb).exact

    def costly_exact(self, x, y, t):
        calls[0] += 1
        return real_exact(self, x, y, t)

    wall0, cpu0 = time.perf_counter, time.process_time
    monkeypatch.setattr(type(pb), "exact", costly_exact)
    monkeypatch.setattr(time, "perf_counter", lambda: wall0() + INFLATE * calls[0])
    monkeypatch.setattr(time, "process_time", lambda: cpu0() + INFLATE * calls[0])
    rec = run_case(pb, method, disc, [5 * disc.dt], keep_fields=False).records[0]
    assert not rec["diverged"], rec["error"]
    assert calls[0] > 0  # the error evaluation at least: the inflation took effect
    assert rec["wall_s"] >= INFLATE  # ... and the case's total carries it
    for clock in ("wall", "cpu"):
        for phase in SOLVER_PHASES:
            assert rec.get(f"{clock}_{phase}_s", 0.0) < INFLATE / 2, (clock, phase, rec)

"""One case: a problem, a method, a discretisation, output times -> one record per output time."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from methods import DivergenceError, Discretisation, Fields, get_method
from methods.base import Method
from problems import Problem

from ..analysis.norms import error_norms, probe_errors, probe_steps

EPS_KEYS = ("eps_pre", "eps_vel", "eps_rho", "eps_pre_max", "eps_vel_max", "eps_rho_max")


@dataclass
class CaseResult:
    """Records (one dict per output time) and the fields at each output time reached."""

    records: list[dict]
    fields: dict[float, Fields] = field(default_factory=dict)
    method: object | None = None
    #: the probe histories and their exact values (problems with probes), else empty
    probes: dict = field(default_factory=dict)


def base_row(problem: Problem, method_name: str, disc: Discretisation) -> dict:
    c0 = problem.max_sound_speed  # Courant numbers of the fastest medium
    d = disc.identity(get_method(method_name))  # options the method does not read left out
    return {"problem": problem.name, "method": method_name, "layout": d.pop("layout"),
            "delta": d.pop("delta"), "seed": d.pop("seed"), "dx": disc.dx, "h": disc.h,
            "h_ratio": disc.h / disc.dx, "dt": disc.dt, "cfl": disc.cfl(c0), **d}


def _advance(method, t: float, progress) -> Fields:
    """advance_to(t), in about 100 chunks when a progress callback wants the step count."""
    if progress is None:
        return method.advance_to(t)
    target = method.steps_for(t)
    chunk = max(1, target // 100)
    while method.step + chunk < target:
        method.advance_to((method.step + chunk) * method.disc.dt)
        progress(method.step)
    f = method.advance_to(t)
    progress(method.step)
    return f


def run_case(problem: Problem, method_name: str, disc: Discretisation, times: list[float],
             keep_fields: bool = True, progress: bool = False) -> CaseResult:
    """Run one method to each output time; a blow-up is recorded, not raised.

    Each record carries the errors [E24] at that time and the cumulative wall/CPU seconds by
    phase up to it (setup, neighbour search, stepping, probe sampling; the phases are
    exclusive). For a problem with probes the method records p' there over the probe window;
    the records at or after its end carry the probe errors [E44], and ``probes`` the
    histories. ``progress`` shows a bar (tqdm) once the run has taken more than a few seconds.
    """
    cls = get_method(method_name)
    row0 = base_row(problem, method_name, disc)
    w0, c0 = time.perf_counter(), time.process_time()
    method = cls(problem, disc)
    result = CaseResult(records=[], method=method)
    failure: str | None = None
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=method.steps_for(max(times)), desc=method_name, unit="step", delay=3,
                   leave=False)
    tick = None if bar is None else (lambda n: bar.update(n - bar.n))
    series = None
    if problem.probes and type(method).probe is not Method.probe:
        xy = np.array(list(problem.probes.values()))
        series = method.record_probes(xy[:, 0], xy[:, 1], probe_steps(problem, disc.dt))
    for t in sorted(times):
        row = {**row0, "t": t}
        if failure is None:
            try:
                f = _advance(method, t, tick)
                row.update(error_norms(problem, f), t_actual=f.t, diverged=False, error="")
                if keep_fields:
                    result.fields[t] = f
            except DivergenceError as exc:
                failure = str(exc)
        if failure is not None:
            row.update({k: math.nan for k in EPS_KEYS}, t_actual=math.nan, n_error_points=0,
                       diverged=True, error=failure)
        if series is not None and failure is None and series.next == series.steps.size:
            if not result.probes:
                scores, result.probes = probe_errors(problem, series, disc.dt)
            row.update(scores)
        row.update(method.info, steps=method.step, wall_s=time.perf_counter() - w0,
                   cpu_s=time.process_time() - c0)
        for phase, v in method.timings.wall.items():
            row[f"wall_{phase}_s"] = v
        for phase, v in method.timings.cpu.items():
            row[f"cpu_{phase}_s"] = v
        result.records.append(row)
    if bar is not None:
        bar.close()
    return result

"""CI guard against speed regressions of the hot paths, robust to the machine's own speed.

Each hot path is timed beside a reference of its own kind (``harness.perf.hotpaths``
``reference_*``: a plain loop with the same memory pattern and none of our code), the two
interleaved round by round, and its seconds per unit of work divided by the reference's. A
hot path fails when that quotient grew more than ``factor`` (2x) over the committed baseline.
A CPU that is slower at latency-bound gathers (or has fewer cores, or less bandwidth) slows the
matching reference alike and passes; our code getting 2x slower does not. A single numpy
calibration could not do this: numpy's sort and copy do not slow down like a gather loop from
one CPU to the next (measured 1.8-1.9x apparent slowdowns on another Xeon of the pool).

Refresh the baseline on an idle machine after an intended speed change::

    python -m harness.perf.guard --write tests/perf/perf_baseline.json
"""
from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from . import hotpaths as hp
from ..study.threads import numba_threads
from ..output.provenance import provenance

#: the committed baseline, relative to a checkout's root (where CI and the tests run)
BASELINE = Path("tests") / "perf" / "perf_baseline.json"
FACTOR = 2.0


def guard_workloads() -> list[tuple[hp.Workload, hp.Workload]]:
    """The guarded hot paths at CI sizes (each ~10-100 ms a round on 2 cores), each with its
    reference."""
    pt = hp.particles(300)
    return [(hp.fdtd_grid(1000, 4), hp.reference_stencil(1000, 4)),
            (hp.sph_rhs(pt), hp.reference_gather(pt)),
            (hp.neighbour_build(pt), hp.reference_cell_scan(pt)),
            (hp.gaussian_exact(200_000), hp.reference_numpy(200_000)),
            (hp.small_run(), hp.reference_mixed())]


def measure(pairs: list[tuple[hp.Workload, hp.Workload]], rounds: int = 7) -> dict:
    """Seconds per unit of work of each hot path and of its reference, interleaved round by
    round so that a transient load hits both alike."""
    per_unit, ref = {}, {}
    for w, r in pairs:
        m = hp.medians({"ref": r.run, "w": w.run}, rounds)
        per_unit[w.name] = m["w"] / w.work
        ref[w.name] = m["ref"] / r.work
    return {"seconds_per_unit": per_unit, "reference_seconds_per_unit": ref,
            "references": {w.name: r.name for w, r in pairs},
            "units": {w.name: w.unit for w, _ in pairs}}


def slowdowns(measured: dict, baseline: dict) -> dict[str, float]:
    """Normalised slowdown of each hot path present in both: 1.0 = as fast as the baseline,
    relative to its reference."""
    out = {}
    for k, v in measured["seconds_per_unit"].items():
        if k in baseline["seconds_per_unit"]:
            scale = measured["reference_seconds_per_unit"][k] / baseline[
                "reference_seconds_per_unit"][k]
            out[k] = v / (baseline["seconds_per_unit"][k] * scale)
    return out


def regressions(measured: dict, baseline: dict, factor: float = FACTOR) -> dict[str, float]:
    """The hot paths more than ``factor`` times slower than the baseline after normalising."""
    return {k: s for k, s in slowdowns(measured, baseline).items() if not s <= factor}


def load_baseline(path: Path = BASELINE) -> dict:
    return json.loads(Path(path).read_text())


def spread(pairs: list[tuple[hp.Workload, hp.Workload]], baseline: dict, runs: int,
           rounds: int) -> dict[str, tuple[float, float]]:
    """(min, max) of each normalised slowdown over ``runs`` repeated measurements."""
    s = [slowdowns(measure(pairs, rounds), baseline) for _ in range(runs)]
    return {k: (min(d[k] for d in s), max(d[k] for d in s)) for k in s[0]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m harness.perf.guard", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--write", type=Path, help="measure and write a new baseline here")
    ap.add_argument("--baseline", type=Path, default=BASELINE, help="compare with this file")
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--threads", type=int, help="numba threads (e.g. 1: a machine with fewer "
                    "cores; the references slow down alike)")
    ap.add_argument("--spread", type=int, metavar="RUNS",
                    help="repeat the comparison RUNS times and print each slowdown's range")
    a = ap.parse_args(argv)
    with numba_threads(a.threads):
        pairs = guard_workloads()
        if a.spread:
            for k, (lo, hi) in spread(pairs, load_baseline(a.baseline), a.spread,
                                      a.rounds).items():
                print(f"{k:18s} {lo:6.2f}x - {hi:6.2f}x baseline over {a.spread} runs")
            return 0
        m = measure(pairs, a.rounds)
    if a.write:
        a.write.write_text(json.dumps({**m, "factor": FACTOR, **provenance()}, indent=2) + "\n")
        print(f"wrote {a.write}")
        return 0
    s = slowdowns(m, load_baseline(a.baseline))
    for k, v in s.items():
        print(f"{k:18s} {v:6.2f}x baseline{'  REGRESSION' if v > FACTOR else ''}")
    return 1 if any(v > FACTOR for v in s.values()) else 0


if __name__ == "__main__":
    raise SystemExit(main())

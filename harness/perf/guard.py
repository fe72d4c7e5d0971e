"""CI guard against speed regressions of the hot paths, robust to the machine's own speed.

Each hot path's median seconds per unit of work is divided by the median of a calibration
workload (numpy only) timed in the same run, and compared with the same quotient in the
committed baseline. A hot path fails when its quotient grew more than ``factor`` (2x): a
machine twice as slow slows the calibration too and passes; a real regression does not.

Refresh the baseline on an idle machine after an intended speed change::

    python -m harness.perf.guard --write tests/perf/perf_baseline.json
"""
from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from . import hotpaths as hp
from ..output.provenance import provenance

#: the committed baseline, relative to a checkout's root (where CI and the tests run)
BASELINE = Path("tests") / "perf" / "perf_baseline.json"
FACTOR = 2.0


def guard_workloads() -> list[hp.Workload]:
    """The guarded hot paths at CI sizes (each ~10-100 ms a round on 2 cores)."""
    pt = hp.particles(200)
    return [hp.fdtd_grid(1000, 4), hp.sph_rhs(pt), hp.neighbour_build(pt),
            hp.gaussian_exact(200_000), hp.small_run()]


def measure(workloads: list[hp.Workload], rounds: int = 7) -> dict:
    """Seconds per unit of work of each workload, and of the calibration, interleaved round by
    round so that a transient load hits both alike."""
    cal = hp.calibration()
    per_unit, cal_ts = {}, []
    for w in workloads:
        m = hp.medians({"cal": cal.run, "w": w.run}, rounds)
        cal_ts.append(m["cal"])
        per_unit[w.name] = m["w"] / w.work
    return {"calibration_s": statistics.median(cal_ts), "seconds_per_unit": per_unit,
            "units": {w.name: w.unit for w in workloads}}


def slowdowns(measured: dict, baseline: dict) -> dict[str, float]:
    """Normalised slowdown of each hot path present in both: 1.0 = as fast as the baseline."""
    scale = measured["calibration_s"] / baseline["calibration_s"]
    return {k: v / (baseline["seconds_per_unit"][k] * scale)
            for k, v in measured["seconds_per_unit"].items() if k in baseline["seconds_per_unit"]}


def regressions(measured: dict, baseline: dict, factor: float = FACTOR) -> dict[str, float]:
    """The hot paths more than ``factor`` times slower than the baseline after normalising."""
    return {k: s for k, s in slowdowns(measured, baseline).items() if not s <= factor}


def load_baseline(path: Path = BASELINE) -> dict:
    return json.loads(Path(path).read_text())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m harness.perf.guard", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--write", type=Path, help="measure and write a new baseline here")
    ap.add_argument("--baseline", type=Path, default=BASELINE, help="compare with this file")
    ap.add_argument("--rounds", type=int, default=9)
    a = ap.parse_args(argv)
    m = measure(guard_workloads(), a.rounds)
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

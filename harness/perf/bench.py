"""``harness bench``: every probe in one run, JIT warm; the result dict and its targets.

``python -m harness.perf.bench --memory-probe METHOD N_POINTS`` is the fresh-process entry of
the memory probe."""
from __future__ import annotations

import json
import sys

import numba

from .probes import (copy_bandwidth, csph_cost, fdtd_rate, memory, rbffd_rate,
                     memory_probe, published_plane_wave, scaling, sph_rates, start_times)
from .targets import check_targets, render
from ..output.provenance import provenance

__all__ = ["run_bench", "check_targets", "render", "memory_probe"]

def run_bench(quick: bool = False, peers: bool = False) -> dict:
    from tqdm import tqdm

    r = 3 if quick else 7
    out: dict = {"quick": quick, "threads": numba.get_num_threads(), "peers": {}}
    prov = provenance()
    out.update(machine=prov["machine"], versions=prov["versions"], git_commit=prov["git_commit"])
    stages = ["copy bandwidth", "FDTD", "rbffd stage", "SPH right-hand side", "published plane wave", "scaling",
              "csph cost", "memory", "start times"]
    bar = tqdm(total=len(stages), desc="bench", unit="probe")

    def stage(i: int) -> None:
        bar.set_description(f"bench: {stages[i]}")
        bar.update(1 if i else 0)
    stage(0)
    bw = {n: copy_bandwidth(n, 128 if quick else 512) for n in (1, out["threads"])}
    out["copy_bandwidth_bytes_per_s"] = {str(k): v for k, v in bw.items()}
    stage(1)
    fdtd_rate(500 if quick else 2000, 10 if quick else 20, r, peers, out,
              128 if quick else 512)
    stage(2)
    rbffd_rate(3e4 if quick else 2.5e5, r, out, 128 if quick else 512)
    stage(3)
    sph_rates(200 if quick else 500, r, peers, out)
    stage(4)
    pw = published_plane_wave(1 if quick else 3)
    out["plane_wave_published"] = pw
    out["plane_wave_published_case_s"] = pw["seconds"]
    out["plane_wave_published_rate_ratio"] = pw["pair_visits_per_s"] / out["sph_pair_visits_per_s"]
    stage(5)
    sizes = [1e4, 3e4, 1e5] if quick else [1e4, 3e4, 1e5, 3e5, 1e6]
    sc = scaling(sizes, 2 if quick else 3)
    out["scaling_exponent"] = {k: v["exponent"] for k, v in sc.items()}
    out["scaling"] = sc
    stage(6)
    out["csph_cost"] = csph_cost(3e4 if quick else 2.5e5, 5 if quick else 20, r)
    out["csph_consistent_over_sph"] = max(c["consistent_over_sph"]
                                          for c in out["csph_cost"].values())
    stage(7)
    out["memory"] = memory(3e4 if quick else 2.5e5)
    stage(8)
    argv = ["run", "--problem", "gaussian", "--methods", "sph,fdtd"]
    out["start"] = start_times(argv + (["--dx", "0.4"] if quick else []))
    bar.update(1)
    bar.close()
    out["targets"] = check_targets(out)
    return out


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--memory-probe":
        print(json.dumps(memory_probe(sys.argv[2], float(sys.argv[3]))))
    else:
        raise SystemExit("usage: python -m harness.perf.bench --memory-probe METHOD N_POINTS")

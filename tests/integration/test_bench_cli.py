"""harness bench: its pieces, the numba cache across processes, and no allocation per step."""
import json
import os
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from harness.perf import bench
from harness.perf.targets import TARGETS
from harness.cli import main

ROOT = Path(__file__).resolve().parents[2]

CACHE_PROBE = """
from methods.sph import ops as sph_ops
from methods.fdtd import ops as fdtd_ops
from harness.perf import hotpaths as hp
hp.method_steps("sph", 2000, steps=2); hp.method_steps("fdtd", 2000, steps=2)
fs = [sph_ops.acceleration, sph_ops.continuity_rate, fdtd_ops.yee_steps]
print(sum(sum(f.stats.cache_hits.values()) for f in fs), sum(sum(f.stats.cache_misses.values()) for f in fs))
"""


def test_numba_cache_is_reused_by_a_second_process(tmp_path):
    """The installed package (CI installs it non-editable) writes its numba cache and a second
    process loads the kernels from it instead of compiling them."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    run = lambda: subprocess.run([sys.executable, "-c", CACHE_PROBE], env=env, check=True,
                                 capture_output=True, text=True).stdout.split()
    hits1, misses1 = map(int, run())
    hits2, misses2 = map(int, run())
    assert misses1 == 3 and hits1 == 0
    assert hits2 == 3 and misses2 == 0
    assert any((tmp_path / "numba").rglob("*.nbi"))


def test_targets_and_render_from_a_result_dict():
    out = {"quick": True, "threads": 2, "peers": {}, "git_commit": "x",
           "machine": {"cpu": "cpu", "cores": 2}, "versions": {"numpy": "1", "numba": "2"},
           "copy_bandwidth_bytes_per_s": {"1": 2e10, "2": 3e10},
           "fdtd_grid": {"n": 10, "steps": 1}, "fdtd_cell_updates_per_s": 4e8,
           "fdtd_roofline_fraction": 0.96, "sph_pair_visits_per_s": 2e8,
           "sph_pair_visits_per_s_perturbed": 1.6e8, "sph_perturbed_over_regular": 0.8,
           "sph_roofline_pair_visits_per_s": 3e8, "sph_rhs_roofline_fraction": 2 / 3,
           "sph_pair_visits_per_s_1_thread": 1e8, "sph_particles": 100,
           "sph_mean_neighbours": 24.0, "neighbour_build_s": 0.1, "neighbour_binning_s": 0.01,
           "plane_wave_published_case_s": 1.2, "plane_wave_published_rate_ratio": 0.95,
           "plane_wave_published": {"seconds": 1.2, "steps": 874, "movable": 7770,
                                    "mean_neighbours": 47.9, "pair_visits_per_s": 1.9e8},
           "csph_consistent_over_sph": 1.31,
           "scaling_exponent": {"sph": 1.0, "fdtd": 0.7},
           "scaling": {"sph": {"exponent": 1.0, "points": [{"n_points": 1, "seconds_per_step": 1}]},
                       "fdtd": {"exponent": 0.7, "points": [{"n_points": 1, "seconds_per_step": 1}]}},
           "memory": {}, "start": {"cold_start_s": 3, "warm_start_s": 1, "command": "harness run",
                                   "cold_start_cache_files": 5, "warm_start_cache_files": 5,
                                   "package_location": "site-packages"}}
    met = {t["key"]: t["met"] for t in bench.check_targets(out)}
    assert met == {"fdtd_vs_devito_ratio": None, "fdtd_roofline_fraction": True,
                   "fdtd4_roofline_fraction": None, "rbffd_stage_roofline_fraction": None,
                   "sph_rhs_vs_pysph_ratio": None, "sph_rhs_roofline_fraction": True,
                   "sph_perturbed_over_regular": False, "csph_consistent_over_sph": False,
                   "neighbour_build_vs_pysph_ratio": None,
                   "plane_wave_published_rate_ratio": True,
                   "plane_wave_published_case_s": True, "scaling_exponent.sph": True,
                   "scaling_exponent.fdtd": False}
    out["targets"] = bench.check_targets(out)
    text = bench.render(out)
    assert "NOT met" in text and "not measured" in text


def test_bench_render_of_the_committed_result(capsys):
    """The committed results/bench/bench.json is self-consistent and bench.md is its
    rendering: each derived number equals its recomputation from the measured ones (rates
    from work and seconds, ratios, the roofline from 72 B a cell-update and the copy
    bandwidth, the scaling exponents from their points), each target's met flag follows from
    its value and threshold, and `harness bench --render` prints exactly the committed
    bench.md. A 1 % error in any of these fails."""
    path = ROOT / "results" / "bench" / "bench.json"
    data = json.loads(path.read_text())
    for key in ("fdtd_cell_updates_per_s", "fdtd_vs_devito_ratio", "fdtd_roofline_fraction",
                "sph_pair_visits_per_s", "neighbour_build_vs_pysph_ratio",
                "plane_wave_published_case_s", "scaling_exponent", "threads", "machine",
                "versions"):
        assert key in data
    approx = lambda v: pytest.approx(v, rel=1e-12)  # noqa: E731
    g = data["fdtd_grid"]
    assert data["fdtd_cell_updates_per_s"] == approx(g["n"] ** 2 * g["steps"] / g["seconds"])
    assert data["fdtd_vs_devito_ratio"] == approx(data["fdtd_cell_updates_per_s"]
                                                  / data["devito_cell_updates_per_s"])
    # the copy timed alternating with the FDTD rounds (before: the bench's first probe)
    bw = data.get("fdtd_copy_bandwidth_bytes_per_s",
                  data["copy_bandwidth_bytes_per_s"][str(data["threads"])])
    assert data["fdtd_roofline_fraction"] == approx(data["fdtd_cell_updates_per_s"] * 72 / bw)
    if "fdtd4_cell_updates_per_s" in data:  # (2,4), measured since the fourth-order issue
        assert data["fdtd4_cell_updates_per_s"] == approx(g["n"] ** 2 * g["steps"]
                                                          / g["seconds_order4"])
        assert data["fdtd4_roofline_fraction"] == approx(data["fdtd4_cell_updates_per_s"] * 72 / bw)
    assert data["neighbour_build_vs_pysph_ratio"] == approx(data["pysph_all_lists_s"]
                                                            / data["neighbour_build_s"])
    rate = data["sph_pair_visits_per_s"]
    assert data["sph_rhs_vs_pysph_ratio"] == approx(rate / data["pysph_rhs_pair_visits_per_s"])
    assert data["sph_rhs_roofline_fraction"] == approx(
        rate / data["sph_roofline_pair_visits_per_s"])
    assert data["sph_perturbed_over_regular"] == approx(
        data["sph_pair_visits_per_s_perturbed"] / rate)
    pw = data["plane_wave_published"]
    assert data["plane_wave_published_case_s"] == pw["seconds"]
    assert data["plane_wave_published_rate_ratio"] == approx(pw["pair_visits_per_s"] / rate)
    assert data["csph_consistent_over_sph"] == max(c["consistent_over_sph"]
                                                   for c in data["csph_cost"].values())
    assert data["pysph_rhs_max_rel_diff"] < 1e-13  # same scheme, to round-off
    # 500^2 particles at dx = 1, radius 2 * 1.44 + 0.05: neighbour pairs counted on the lattice
    side, radius = 500, 2 * 1.44 + 0.05
    s = np.arange(-3, 4)
    sx, sy = np.meshgrid(s, s, indexing="ij")
    inside = (sx**2 + sy**2 < radius**2) & ((sx != 0) | (sy != 0))
    pairs = np.sum((side - np.abs(sx[inside])) * (side - np.abs(sy[inside])))
    assert data["sph_particles"] == side**2
    assert data["sph_mean_neighbours"] == approx(pairs / side**2)
    assert set(data["scaling_exponent"]) == {"sph", "csph", "fdtd", "rbffd"}
    for m, sc in data["scaling"].items():
        n = [q["n_points"] for q in sc["points"]]
        t = [q["seconds_per_step"] for q in sc["points"]]
        p = np.polyfit(np.log(n), np.log(t), 1)[0]
        assert sc["exponent"] == approx(p) and data["scaling_exponent"][m] == approx(p), m
    for t in data["targets"]:
        key = t["key"]
        v = (data["scaling_exponent"][key.split(".", 1)[1]] if key.startswith("scaling_exponent.")
             else data[key])
        assert t["value"] == v, key
        if t["target"].startswith("in ["):
            lo, hi = (float(x) for x in t["target"][4:-1].split(","))
            assert t["met"] == (lo <= v <= hi), key
        else:
            op, thr = t["target"].split()
            assert t["met"] == (v >= float(thr) if op == ">=" else v <= float(thr)), key
    assert len(data["targets"]) == len(TARGETS) + len(data["scaling_exponent"]) and {
        t["key"] for t in data["targets"]} >= {
        f"scaling_exponent.{m}" for m in ("sph", "csph", "fdtd", "rbffd")}
    assert main(["bench", "--render", str(path)]) == 0
    printed = capsys.readouterr().out
    md = (ROOT / "results" / "bench" / "bench.md").read_text()
    # bench.md was rendered from the live dict, --render from the JSON, whose keys are sorted:
    # rows built from dicts (csph forms, memory, scaling) may come in another order, so the
    # comparison is of the row labels and of every number shown, as multisets
    number = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")
    label = lambda text: Counter(line.split("|")[1].strip() for line in text.splitlines()  # noqa: E731
                                 if line.startswith("| ") and not line.startswith("|---"))
    assert label(printed) == label(md)
    assert Counter(number.findall(printed)) == Counter(number.findall(md))
    assert printed.splitlines()[:3] == md.splitlines()[:3]  # title, machine, versions, commit

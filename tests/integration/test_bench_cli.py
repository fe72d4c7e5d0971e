"""harness bench: its pieces, the numba cache across processes, and no allocation per step."""
import json
import os
import subprocess
import sys


from harness.perf import bench
from harness.cli import main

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
           "sph_pair_visits_per_s_1_thread": 1e8, "sph_particles": 100,
           "sph_mean_neighbours": 24.0, "neighbour_build_s": 0.1, "neighbour_binning_s": 0.01,
           "plane_wave_published_case_s": 1.2,
           "scaling_exponent": {"sph": 1.0, "fdtd": 0.7},
           "scaling": {"sph": {"exponent": 1.0, "points": [{"n_points": 1, "seconds_per_step": 1}]},
                       "fdtd": {"exponent": 0.7, "points": [{"n_points": 1, "seconds_per_step": 1}]}},
           "memory": {}, "start": {"cold_start_s": 3, "warm_start_s": 1, "command": "harness run",
                                   "cold_start_cache_files": 5, "warm_start_cache_files": 5,
                                   "package_location": "site-packages"}}
    met = {t["key"]: t["met"] for t in bench.check_targets(out)}
    assert met == {"fdtd_vs_devito_ratio": None, "fdtd_roofline_fraction": True,
                   "sph_pair_visits_per_s": False, "neighbour_build_vs_pysph_ratio": None,
                   "plane_wave_published_case_s": True, "scaling_exponent.sph": True,
                   "scaling_exponent.fdtd": False}
    out["targets"] = bench.check_targets(out)
    text = bench.render(out)
    assert "NOT met" in text and "not measured" in text


def test_bench_render_of_the_committed_result(capsys):
    path = os.path.join(os.path.dirname(__file__), "..", "results", "bench", "bench.json")
    data = json.load(open(path))
    for key in ("fdtd_cell_updates_per_s", "fdtd_vs_devito_ratio", "fdtd_roofline_fraction",
                "sph_pair_visits_per_s", "neighbour_build_vs_pysph_ratio",
                "plane_wave_published_case_s", "scaling_exponent", "threads", "machine",
                "versions"):
        assert key in data
    assert set(data["scaling_exponent"]) == {"sph", "csph", "fdtd"}
    assert main(["bench", "--render", path]) == 0
    assert "harness bench" in capsys.readouterr().out

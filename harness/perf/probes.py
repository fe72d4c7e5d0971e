"""The probes of ``harness bench``: each measures one rate on this machine.

Rates are medians over rounds with the JIT warm. Reported: memory copy bandwidth (1 and all
threads), FDTD cell-updates/s of (2,2) and (2,4) and their fractions of the streaming roofline
(72 bytes a cell-update for both: velocity pass reads p, u, v and writes u, v; pressure pass
reads p, u, v and writes p; (2,4)'s wider stencil reads the same arrays, its taps are a few
rows), SPH right-hand-side pair-visits/s, neighbour build, the published plane-wave case, the
growth of the cost per step with N (fit N^p per method), cold and warm start of the README's
main command, peak resident bytes per point and allocations per step. ``--peers`` adds Devito
and PySPH (extra ``peers``), timed in this process alternating with ours.
"""
from __future__ import annotations

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path
from typing import Callable

import numba
import numpy as np

from methods import METHODS

from . import hotpaths as hp
from .hotpaths import medians
from ..study.resources import proc_bytes
from ..study.threads import numba_threads as threads
from ..analysis.fits import loglog_slope

BYTES_PER_CELL_UPDATE = 72


def copy_bandwidth(n_threads: int, mib: int = 512, rounds: int = 7) -> float:
    """STREAM-copy bandwidth in bytes/s (read + write), arrays of ``mib`` MiB each."""
    with threads(n_threads):
        copy = hp.copy_stream(mib)
        t = medians({"copy": copy.run}, rounds)["copy"]
    return copy.work / t


def fdtd_rate(n: int, steps: int, rounds: int, peers: bool, out: dict, copy_mib: int = 512
              ) -> None:
    """Cell-updates/s of (2,2), (2,4) (and Devito's Yee with ``peers``), and their roofline
    fractions against a STREAM copy timed in the same rounds: this machine's memory bandwidth
    drifts by tens of percent over minutes, and a fraction of a bandwidth measured apart
    would carry that drift."""
    ours = hp.fdtd_grid(n, steps)
    copy = hp.copy_stream(copy_mib)
    runs = {"ours": ours.run, "copy": copy.run}
    if peers:
        try:
            from .peers import devito_yee
            runs["devito"] = devito_yee(n, steps, numba.get_num_threads()).run
        except Exception as exc:  # noqa: BLE001 - a peer that fails is reported, not fatal
            out["peers"]["devito"] = f"not run: {type(exc).__name__}: {exc}"
    four = hp.fdtd4_grid(n, steps)
    runs["order4"] = four.run
    m = medians(runs, rounds)
    out["fdtd_grid"] = {"n": n, "steps": steps, "seconds": m["ours"], "seconds_order4": m["order4"]}
    out["fdtd_cell_updates_per_s"] = ours.work / m["ours"]
    out["fdtd4_cell_updates_per_s"] = four.work / m["order4"]
    bw = out["fdtd_copy_bandwidth_bytes_per_s"] = copy.work / m["copy"]
    out["fdtd_roofline_fraction"] = out["fdtd_cell_updates_per_s"] * BYTES_PER_CELL_UPDATE / bw
    out["fdtd4_roofline_fraction"] = out["fdtd4_cell_updates_per_s"] * BYTES_PER_CELL_UPDATE / bw
    if "devito" in m:
        out["devito_cell_updates_per_s"] = ours.work / m["devito"]
        out["fdtd_vs_devito_ratio"] = m["devito"] / m["ours"]
        out["peers"]["devito"] = _version("devito")


def sph_rates(side: int, rounds: int, peers: bool, out: dict) -> None:
    """SPH right-hand side on ``side**2`` particles: regular and 10 % perturbed lattices, 1
    thread, the gather-free roofline, the neighbour build; with ``peers`` PySPH's compiled
    group on the same particles (its rates checked against ours) and its linked list."""
    pt, pt10 = hp.particles(side), hp.particles(side, delta=0.1)
    rhs, rhs10, roof = hp.sph_rhs(pt), hp.sph_rhs(pt10), hp.sph_rhs_roofline(pt)
    nb, nbin = hp.neighbour_build(pt), hp.neighbour_binning(pt)
    runs = {"rhs": rhs.run, "rhs10": rhs10.run, "roofline": roof.run, "build": nb.run,
            "binning": nbin.run}
    if peers:
        try:
            from .peers import pysph_linked_list, pysph_rhs
            upd, full = pysph_linked_list(pt)
            rho, u, v = hp.rhs_fields(pt.x.size)
            prhs, rates = pysph_rhs(pt, numba.get_num_threads(), rho, u, v, 1.0, 340.0**2)
            out["pysph_rhs_max_rel_diff"] = _pysph_agreement(pt, rates)
            runs.update(pysph_update=upd.run, pysph_all_lists=full.run, pysph_rhs=prhs.run)
        except Exception as exc:  # noqa: BLE001 - a peer that fails is reported, not fatal
            out["peers"]["pysph"] = f"not run: {type(exc).__name__}: {exc}"
    m = medians(runs, rounds)
    with threads(1):
        m1 = medians({"rhs": rhs.run}, rounds)["rhs"]
    out["sph_particles"] = int(pt.x.size)
    out["sph_mean_neighbours"] = float(pt.offsets[-1] / pt.x.size)
    out["sph_pair_visits_per_s"] = rhs.work / m["rhs"]
    out["sph_pair_visits_per_s_perturbed"] = rhs10.work / m["rhs10"]
    out["sph_perturbed_over_regular"] = out["sph_pair_visits_per_s_perturbed"] / out[
        "sph_pair_visits_per_s"]
    out["sph_roofline_pair_visits_per_s"] = roof.work / m["roofline"]
    out["sph_rhs_roofline_fraction"] = m["roofline"] / m["rhs"]
    out["sph_pair_visits_per_s_1_thread"] = rhs.work / m1
    out["neighbour_build_s"] = m["build"]
    out["neighbour_binning_s"] = m["binning"]
    if "pysph_update" in m:
        # like for like: every particle's neighbour list, built from scratch
        out["pysph_all_lists_s"] = m["pysph_all_lists"]
        out["neighbour_build_vs_pysph_ratio"] = m["pysph_all_lists"] / m["build"]
        out["pysph_update_s"] = m["pysph_update"]
        out["neighbour_binning_vs_pysph_update_ratio"] = m["pysph_update"] / m["binning"]
        out["pysph_rhs_pair_visits_per_s"] = rhs.work / m["pysph_rhs"]
        out["sph_rhs_vs_pysph_ratio"] = m["pysph_rhs"] / m["rhs"]
        out["peers"]["pysph"] = _version("pysph")


def _pysph_agreement(pt: hp.Particles, rates: dict[str, np.ndarray]) -> float:
    """Largest relative difference of PySPH's rates from ours on the same input. PySPH keeps
    the total density ``rho0 + rho'``, which rounds rho' (~1e-6) to ~1e-10 relative, so ours
    are evaluated on that rounded rho' to compare the schemes to round-off."""
    rho, u, v = hp.rhs_fields(pt.x.size)
    rho_seen = (1.0 + rho) - 1.0
    w = hp.sph_rhs(pt, fields=(rho_seen, u, v))
    return max(float(np.max(np.abs(rates[k] - a)) / np.max(np.abs(a)))
               for k, a in w.run.rates.items())


def published_plane_wave(rounds: int) -> dict:
    """The published case (sph, dx 0.05, h 0.10, C 0.35, 45 ms): stepping seconds, and
    pair-visits/s over the movable particles' list entries (the pairs the rates sum over),
    boundaries and the per-step Python included."""
    from methods import get_method, resolve_discretisation
    from problems import PlaneWave

    pw = PlaneWave()
    disc = resolve_discretisation(pw, dx=0.05, h=0.10, cfl=0.35)
    get_method("sph")(pw, disc).advance_to(10 * disc.dt)
    ts = []
    for _ in range(rounds):
        m = get_method("sph")(pw, disc)
        m.advance_to(0.045)
        ts.append(m.timings.wall["step"])
    t = statistics.median(ts)
    off, act = m.nl.offsets, m._active
    pairs = int(np.sum(off[act + 1] - off[act]))
    return {"seconds": t, "steps": m.step, "movable": int(act.size),
            "mean_neighbours": pairs / act.size, "pair_visits_per_s": pairs * m.step / t}


def rbffd_rate(n_points: float, rounds: int, out: dict, copy_mib: int = 512) -> None:
    """rbffd's fused RK4 stage: node-stages/s, its fraction of a copy roofline for its own
    traffic (:data:`~harness.perf.hotpaths.RBFFD_BYTES_PER_ENTRY` a stencil entry and
    :data:`~harness.perf.hotpaths.RBFFD_BYTES_PER_NODE` a node, the copy timed in the same
    rounds), the hyperviscosity pass's share of a step, and a node-step (four stages and the
    hyperviscosity) over an FDTD cell-update."""
    n = 37  # degree 4's default stencil
    st = hp.rbffd_stage(n_points, n)
    hv = hp.rbffd_stage(n_points, n, hyperviscosity=True)
    copy = hp.copy_stream(copy_mib)
    m = medians({"stage": st.run, "hv": hv.run, "copy": copy.run}, rounds)
    bytes_stage = hp.RBFFD_BYTES_PER_ENTRY * n + hp.RBFFD_BYTES_PER_NODE
    rate = st.work / m["stage"]
    out["rbffd_node_stages_per_s"] = rate
    out["rbffd_stage"] = {"n_points": int(st.work), "stencil": n, "bytes_per_node_stage":
                          bytes_stage, "seconds": m["stage"],
                          "hyperviscosity_seconds": m["hv"]}
    # the step is four stages and one hyperviscosity pass
    out["rbffd_hyperviscosity_share_of_step"] = m["hv"] / (4 * m["stage"] + m["hv"])
    bw = out["rbffd_copy_bandwidth_bytes_per_s"] = copy.work / m["copy"]
    out["rbffd_stage_roofline_fraction"] = rate * bytes_stage / bw
    if "fdtd_cell_updates_per_s" in out:
        node_step = (4 * m["stage"] + m["hv"]) / st.work
        out["rbffd_node_step_over_fdtd_cell_update"] = node_step * out["fdtd_cell_updates_per_s"]


def scaling(sizes: list[float], rounds: int) -> dict:
    """Seconds per step against N for each method, and the fitted exponent p of t ~ N^p."""
    res = {}
    for method, cls in METHODS.items():
        pts = []
        for n in sizes:
            # enough steps a round that fixed per-call costs stay small against the work
            steps = max(2, int((5e7 if cls.family == "grid" else 2e6) / n))
            w, m = hp.method_steps(method, n, steps=steps)
            t = medians({"s": w.run}, rounds)["s"] / steps
            pts.append({"n_points": int(m.info["n_points"]), "seconds_per_step": t})
            del w, m
        p = loglog_slope([q["n_points"] for q in pts], [q["seconds_per_step"] for q in pts])
        res[method] = {"exponent": p, "points": pts}
    return res


def csph_cost(n_points: float, steps: int, rounds: int) -> dict:
    """Seconds per step of csph (each form) over sph's, same particles, regular and 10 %
    perturbed layouts (the perturbed pair loops run slower for both: see results/README)."""
    from methods.sph.csph import CORRECTIONS
    out = {}
    for layout, extra in (("regular", {}), ("perturbed", {"layout": "perturbed", "delta": 0.1})):
        t = {}
        for method, form in [("sph", None)] + [("csph", c) for c in CORRECTIONS]:
            w, m = hp.method_steps(method, n_points, steps=steps, **extra,
                                   **({"correction": form} if form else {}))
            t[form or method] = medians({"s": w.run}, rounds)["s"] / steps
            n = m.info["n_points"]
            del w, m
        out[layout] = {"n_points": n, "sph_seconds_per_step": t["sph"],
                       **{f"{c}_over_sph": t[c] / t["sph"] for c in CORRECTIONS}}
    return out


def memory_probe(method: str, n_points: float, steps: int = 20) -> dict:
    """Peak and steady resident bytes per point of one solver, and what stepping allocates.

    Run in a fresh process (``python -m harness.perf.bench --memory-probe``) so that the peak is the
    solver's own: the JIT is warmed on a tiny case first and its resident size subtracted."""
    hp.method_steps(method, 1e4, steps=1)
    rss0 = _rss()
    _reset_peak()
    w, m = hp.method_steps(method, n_points, steps=steps)
    rss1 = _rss()
    # advance_to ends by copying the output fields: measure that alone, then with the steps
    tracemalloc.start()
    fields_peak = _traced_peak(lambda: m.advance_to(m.step * m.disc.dt))
    before = tracemalloc.get_traced_memory()[0]
    steps_peak = _traced_peak(w.run)
    retained = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    n = m.info["n_points"]
    peak_rss = _peak_rss()
    return {"method": method, "n_points": n, "peak_bytes_per_point": (peak_rss - rss0) / n,
            "peak_bytes_above_warm_process": peak_rss - rss0,
            "steady_bytes_per_point": (rss1 - rss0) / n, "steps": steps,
            "allocated_bytes_per_step": max(steps_peak - fields_peak, 0) / steps,
            "retained_bytes_per_step": retained / steps}


def _traced_peak(f: Callable[[], object]) -> int:
    """Peak traced (numpy/Python) bytes above the current level while ``f`` runs."""
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    f()
    return tracemalloc.get_traced_memory()[1] - base


def _rss() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _reset_peak() -> None:
    """Reset the kernel's peak-RSS mark (Linux >= 4.0), so the JIT's transient peak while
    warming up is not charged to the solver."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass


def _peak_rss() -> int:
    peak = proc_bytes("/proc/self/status", "VmHWM")
    return peak if peak is not None else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def memory(n_points: float) -> dict:
    out = {}
    for method in METHODS:
        r = subprocess.run([sys.executable, "-m", "harness.perf.bench", "--memory-probe", method,
                            str(n_points)], capture_output=True, text=True, check=True)
        out[method] = json.loads(r.stdout.strip().splitlines()[-1])
    return out


def start_times(argv: list[str]) -> dict:
    """Wall seconds of ``harness run`` with an empty numba cache, then again with it filled."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba")}
        out = {"command": "harness " + " ".join(argv)}
        for phase in ("cold_start", "warm_start"):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "harness.cli", *argv, "--out",
                            str(Path(tmp) / phase)], env=env, check=True, capture_output=True)
            out[f"{phase}_s"] = time.perf_counter() - t
            out[f"{phase}_cache_files"] = len(list(Path(tmp, "numba").rglob("*.nbi")))
    out["package_location"] = _location()
    return out


def _location() -> str:
    """Where the imported package lives: an installed copy or a source tree (editable)."""
    import harness
    return "site-packages" if "site-packages" in Path(harness.__file__).parts else "source tree"


def _version(pkg: str) -> str:
    from importlib import metadata
    return metadata.version(pkg)

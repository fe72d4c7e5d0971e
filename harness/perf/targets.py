"""The speed targets of ``harness bench`` and the table that reports them."""
from __future__ import annotations

from ..output.tables import markdown

TARGETS = {
    "fdtd_vs_devito_ratio": (">=", 1.5, "FDTD cell-updates/s over Devito's, same grid and steps"),
    "fdtd_roofline_fraction": (">=", 0.85, "FDTD cell-updates/s x 72 B over copy bandwidth "
                               "(the copy timed in the same rounds)"),
    "fdtd4_roofline_fraction": (">=", 0.85, "FDTD (2,4) cell-updates/s x 72 B over the same "
                                "copy bandwidth"),
    "rbffd_stage_roofline_fraction": (">=", 0.5, "rbffd's fused RK4 stage: node-stages/s x its "
                                      "own traffic (weights, indices, node rows) over the "
                                      "same copy bandwidth"),
    "sph_rhs_vs_pysph_ratio": (">=", 3.0, "PySPH's compiled group for [E6], [E8] over our SPH "
                               "RHS, time, same 250k particles (h/dx 1.44), same threads"),
    "sph_rhs_roofline_fraction": (">=", 0.5, "SPH RHS pair-visits/s over the same arithmetic "
                                  "without neighbour gathers (compute roofline)"),
    "sph_perturbed_over_regular": (">=", 0.85, "SPH RHS pair-visits/s, 10 % perturbed over "
                                   "regular lattice"),
    "csph_consistent_over_sph": ("<=", 1.3, "csph (consistent) step over sph step, worse of "
                                 "regular and 10 % perturbed, 250k points"),
    "neighbour_build_vs_pysph_ratio": (">=", 1.0, "PySPH LinkedListNNPS update + every "
                                       "particle's neighbours, time over our CSR build"),
    "plane_wave_published_rate_ratio": (">=", 0.9, "published plane-wave case: pair-visits/s "
                                        "over the 250k RHS's, boundaries and Python included"),
    "plane_wave_published_case_s": ("<=", 1.5, "published plane-wave case, stepping seconds"),
}
SCALING_RANGE = (0.9, 1.1)



def check_targets(out: dict) -> list[dict]:
    rows = []
    for key, (op, thr, what) in TARGETS.items():
        v = out.get(key)
        met = None if v is None else (v >= thr if op == ">=" else v <= thr)
        rows.append({"key": key, "value": v, "target": f"{op} {thr:g}", "met": met, "what": what})
    for m, p in out["scaling_exponent"].items():
        lo, hi = SCALING_RANGE
        rows.append({"key": f"scaling_exponent.{m}", "value": p, "target": f"in [{lo}, {hi}]",
                     "met": bool(lo <= p <= hi), "what": f"{m}: time per step ~ N^p"})
    return rows


def render(out: dict) -> str:
    g = 1e9
    lines = [f"# harness bench{' (quick)' if out['quick'] else ''}", "",
             f"{out['machine']['cpu']}, {out['machine']['cores']} cores, numba threads "
             f"{out['threads']}; numpy {out['versions']['numpy']}, numba "
             f"{out['versions']['numba']}; commit {out['git_commit']}", ""]
    rows = [[t["key"], _fmt(t["value"]), t["target"],
             {True: "met", False: "NOT met", None: "not measured"}[t["met"]],
             TARGETS.get(t["key"], (None, None, t["what"]))[2]]  # today's wording of a target
            for t in out["targets"]]
    lines.append(markdown(["quantity", "measured", "target", "", "meaning"], rows))
    bw = out["copy_bandwidth_bytes_per_s"]
    more = [["copy bandwidth (GB/s)", ", ".join(f"{v / g:.1f} on {k} thread(s)" for k, v in bw.items())],
            ["FDTD cell-updates/s", f"{out['fdtd_cell_updates_per_s']:.3e} on "
             f"{out['fdtd_grid']['n']}^2, {out['fdtd_grid']['steps']} steps"],
            ["FDTD (2,4) cell-updates/s", _fmt(out.get("fdtd4_cell_updates_per_s"))],
            ["Devito cell-updates/s", _fmt(out.get("devito_cell_updates_per_s"))],
            ["rbffd node-stages/s (degree 4, 37-node stencils)",
             _fmt(out.get("rbffd_node_stages_per_s"))],
            ["rbffd hyperviscosity pass, share of a step",
             _fmt(out.get("rbffd_hyperviscosity_share_of_step"))],
            ["rbffd node-step over FDTD cell-update, seconds",
             _fmt(out.get("rbffd_node_step_over_fdtd_cell_update"))],
            ["SPH RHS pair-visits/s, regular / 10 % perturbed / 1 thread",
             f"{out['sph_pair_visits_per_s']:.3e} / {out['sph_pair_visits_per_s_perturbed']:.3e}"
             f" / {out['sph_pair_visits_per_s_1_thread']:.3e}"],
            ["SPH RHS roofline pair-visits/s", f"{out['sph_roofline_pair_visits_per_s']:.3e}"],
            ["PySPH RHS pair-visits/s (max relative rate difference)",
             f"{_fmt(out.get('pysph_rhs_pair_visits_per_s'))} "
             f"({_fmt(out.get('pysph_rhs_max_rel_diff'))})"],
            ["published plane-wave case", "{seconds:.2f} s, {steps} steps, {movable} movable "
             "particles, {mean_neighbours:.1f} neighbours, {pair_visits_per_s:.3e} "
             "pair-visits/s".format(**out["plane_wave_published"])],
            ["SPH particles, mean neighbours", f"{out['sph_particles']}, {out['sph_mean_neighbours']:.2f}"],
            ["neighbour build, CSR lists (s)", f"{out['neighbour_build_s']:.4f}"],
            ["PySPH update + all neighbour lists (s)", _fmt(out.get("pysph_all_lists_s"))],
            ["neighbour binning alone (s)", f"{out['neighbour_binning_s']:.4f}"],
            ["PySPH LinkedListNNPS.update alone (s)", _fmt(out.get("pysph_update_s"))],
            ["peers", ", ".join(f"{k}: {v}" for k, v in out["peers"].items()) or "not requested"]]
    s = out["start"]
    more += [["cold / warm start (s)", f"{s['cold_start_s']:.1f} / {s['warm_start_s']:.1f} "
              f"(`{s['command']}`; cache files {s['cold_start_cache_files']} -> "
              f"{s['warm_start_cache_files']}; package from {s['package_location']})"]]
    for layout, c in out.get("csph_cost", {}).items():
        more.append([f"csph step / sph step, {layout}",
                     ", ".join(f"{k.removesuffix('_over_sph')} {v:.2f}" for k, v in c.items()
                               if k.endswith("_over_sph"))
                     + f" (sph {c['sph_seconds_per_step'] * 1e3:.1f} ms at {c['n_points']} points)"])
    for m, r in out["memory"].items():
        more.append([f"memory {m}", f"peak {r['peak_bytes_per_point']:.0f} B/point, steady "
                     f"{r['steady_bytes_per_point']:.0f} B/point at {r['n_points']} points; "
                     f"{r['allocated_bytes_per_step']:.0f} B allocated/step"])
    lines += ["", markdown(["", "value"], more), "", "Time per step against N:", ""]
    sc = out["scaling"]
    lines.append(markdown(["method", "p"] + [f"N={q['n_points']}" for q in sc["sph"]["points"]],
                          [[m, f"{v['exponent']:.3f}"] + [f"{q['seconds_per_step']:.3e}"
                                                         for q in v["points"]]
                           for m, v in sc.items()]))
    return "\n".join(lines)


def _fmt(v) -> str:
    if v is None:
        return "-"
    return f"{v:.3g}" if abs(v) < 1e4 else f"{v:.3e}"

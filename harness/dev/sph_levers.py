"""What each SPH speed lever bought: the right-hand side with the levers added one at a time,
on the regular and the 10 % perturbed lattice (``results/bench/levers.md``).

    python -m harness.dev.sph_levers --out results/bench

250k particles at dx = 1, h/dx 1.44 (``harness.perf.hotpaths.particles``), cubic spline, 2
numba threads, JIT warm, median of 11 rounds; pair-visits/s = list entries / seconds of
[E8] + [E6]. The variants are written out here (compiled without numba's cache) so that the
steps stay measurable after the solvers moved on; the last one is the solvers' code path:

0. previous path: piecewise kernel with branches, evaluated in both passes, signed indices;
1. + branch-free kernel (pieces blended by 0/1 weights: bitwise the same values);
2. + ``F_ij`` stored by the momentum pass and read by the continuity pass (one kernel
   evaluation per pair and step; 8 B a pair);
3. + unsigned gather indices (no negative-index wraparound per load);
4. + gathers and kernel in separate loops (the square root and kernel vectorise) = now;
5. + particles in Morton (Z-curve) order of the cells instead of the lattice's row order.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from numba import njit, prange, uint64

from harness.output.provenance import provenance
from harness.output.records import atomic_write_text
from harness.output.tables import markdown
from harness.perf import hotpaths as hp
from methods.sph import ops
from methods.sph.kernels import kernel_f
from methods.sph.neighbours import build_csr


@njit(inline="always")
def _f_branches(r, h):
    q = r / h
    a = 10.0 / (7.0 * math.pi * h * h * h * h)
    if q < 1.0:
        return a * (-3.0 + 2.25 * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * a * t * t / q
    return 0.0


def _variant(branch_free: bool, store: bool, unsigned: bool):
    """Momentum and continuity passes of one lever combination (fused loops)."""
    kern = (lambda r, h: kernel_f(0, r, h)) if branch_free else _f_branches
    kern = njit(inline="always")(kern) if branch_free else kern
    idx = (lambda a: uint64(a)) if unsigned else (lambda a: a)
    idx = njit(inline="always")(idx)

    @njit(parallel=True)
    def momentum(x, y, pterm, mass, offsets, nbrs, h, f, ax, ay):
        for i in prange(x.size):
            sx = 0.0
            sy = 0.0
            xi, yi, pi_ = x[i], y[i], pterm[i]
            for k in range(idx(offsets[i]), idx(offsets[i + 1])):
                j = idx(nbrs[k])
                dx, dy = xi - x[j], yi - y[j]
                fk = kern(math.sqrt(dx * dx + dy * dy), h)
                if store:
                    f[k] = fk
                c = mass[j] * (pi_ + pterm[j]) * fk
                sx += c * dx
                sy += c * dy
            ax[i] = -sx
            ay[i] = -sy

    @njit(parallel=True)
    def continuity(x, y, u, v, rho, vol, offsets, nbrs, h, f, out):
        for i in prange(x.size):
            s = 0.0
            xi, yi, ui, vi = x[i], y[i], u[i], v[i]
            for k in range(idx(offsets[i]), idx(offsets[i + 1])):
                j = idx(nbrs[k])
                dx, dy = xi - x[j], yi - y[j]
                fk = f[k] if store else kern(math.sqrt(dx * dx + dy * dy), h)
                s += vol[j] * fk * ((ui - u[j]) * dx + (vi - v[j]) * dy)
            out[i] = (1.0 + rho[i]) * s
    return momentum, continuity


def _morton(x: np.ndarray, y: np.ndarray, cell: float) -> np.ndarray:
    """Permutation to Morton (Z-curve) order of the cells of side ``cell``."""
    def spread(v):
        v = v.astype(np.uint64)
        for s, m in ((16, 0x0000FFFF0000FFFF), (8, 0x00FF00FF00FF00FF), (4, 0x0F0F0F0F0F0F0F0F),
                     (2, 0x3333333333333333), (1, 0x5555555555555555)):
            v = (v | (v << np.uint64(s))) & np.uint64(m)
        return v
    cx, cy = ((x - x.min()) / cell).astype(np.int64), ((y - y.min()) / cell).astype(np.int64)
    return np.argsort(spread(cx) | (spread(cy) << np.uint64(1)), kind="stable")


def _rate(pt: hp.Particles, variant, rounds: int) -> tuple[float, dict]:
    n = pt.x.size
    rho, u, v = hp.rhs_fields(n)
    mass, vol, pterm = np.ones(n), np.empty(n), np.empty(n)
    ax, ay, d, f = np.empty(n), np.empty(n), np.empty(n), np.empty(pt.offsets[-1])
    every = np.arange(n)
    if variant is None:  # the solvers' path
        def run():
            ops.particle_terms(rho, mass, 1.0, 340.0**2, vol, pterm)
            ops.acceleration(pt.x, pt.y, pterm, mass, pt.offsets, pt.nbrs, 0, pt.h, every, f,
                             ax, ay)
            ops.continuity_rate(pt.x, pt.y, u, v, rho, vol, pt.offsets, pt.nbrs, f, 1.0, True,
                                every, d)
    else:
        mom, cont = variant

        def run():
            ops.particle_terms(rho, mass, 1.0, 340.0**2, vol, pterm)
            mom(pt.x, pt.y, pterm, mass, pt.offsets, pt.nbrs, pt.h, f, ax, ay)
            cont(pt.x, pt.y, u, v, rho, vol, pt.offsets, pt.nbrs, pt.h, f, d)
    run()
    t = hp.medians({"r": run}, rounds)["r"]
    return pt.offsets[-1] / t, {"ax": ax.copy(), "d": d.copy()}


def measure(side: int = 500, rounds: int = 11) -> list[dict]:
    steps = [("0 previous path", _variant(False, False, False)),
             ("1 + branch-free kernel", _variant(True, False, False)),
             ("2 + F stored once per pair", _variant(True, True, False)),
             ("3 + unsigned gathers", _variant(True, True, True)),
             ("4 + split gather/kernel loops (now)", None)]
    rows = []
    for layout, delta in (("regular", 0.0), ("perturbed 10 %", 0.1)):
        pt = hp.particles(side, delta=delta)
        ref = None
        for name, var in steps:
            rate, out = _rate(pt, var, rounds)
            ref = ref or out
            same = all(np.array_equal(out[k], ref[k]) for k in ref)
            rows.append({"lever": name, "layout": layout, "pair_visits_per_s": rate,
                         "bitwise_equal_to_previous_path": same})
        m = _morton(pt.x, pt.y, 2 * pt.h)
        xs, ys = np.ascontiguousarray(pt.x[m]), np.ascontiguousarray(pt.y[m])
        off, nb = build_csr(xs, ys, pt.radius)
        rate, _ = _rate(hp.Particles(xs, ys, off, nb, pt.h, pt.radius), None, rounds)
        rows.append({"lever": "5 + Morton cell order (not adopted)", "layout": layout,
                     "pair_visits_per_s": rate, "bitwise_equal_to_previous_path": None})
    return rows


def render(rows: list[dict]) -> str:
    layouts = list(dict.fromkeys(r["layout"] for r in rows))
    levers = list(dict.fromkeys(r["lever"] for r in rows))
    by = {(r["lever"], r["layout"]): r for r in rows}
    base = {lay: by[(levers[0], lay)]["pair_visits_per_s"] for lay in layouts}
    body = [[lev] + [f"{by[(lev, lay)]['pair_visits_per_s'] / 1e6:.0f} M "
                     f"({by[(lev, lay)]['pair_visits_per_s'] / base[lay]:.2f}x)"
                     for lay in layouts]
            + [f"{_ratio(by, lev, layouts):.2f}", _same(by, lev, layouts)]
            for lev in levers]
    return ("# SPH right-hand side: the speed levers one at a time\n\n"
            "250k particles, h/dx 1.44, 2 threads; pair-visits/s (speed-up over the previous "
            "path); Morton order changes the summation order, so its rates differ at round-off.\n\n"
            + markdown(["lever"] + layouts + ["perturbed / regular", "rates bitwise as lever 0"],
                       body) + "\n")


def _ratio(by: dict, lever: str, layouts: list[str]) -> float:
    return by[(lever, layouts[1])]["pair_visits_per_s"] / by[(lever, layouts[0])]["pair_visits_per_s"]


def _same(by: dict, lever: str, layouts: list[str]) -> str:
    flags = [by[(lever, lay)]["bitwise_equal_to_previous_path"] for lay in layouts]
    return "-" if None in flags else ("yes" if all(flags) else "NO")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--side", type=int, default=500)
    a = ap.parse_args(argv)
    rows = measure(a.side)
    a.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(a.out / "levers.json", json.dumps({"rows": rows, **provenance()},
                                                         indent=2, default=bool) + "\n")
    atomic_write_text(a.out / "levers.md", render(rows))
    print(render(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

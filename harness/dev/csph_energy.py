"""Acoustic energy of the csph forms on the Gaussian pulse: what docs/csph.md says about
stability and dissipation, measured (``results/csph_forms/``).

    python -m harness.dev.csph_energy --out results/csph_forms

Gaussian pulse, h/dx 1.44, C 0.1 (the problem's defaults), dx 0.24 (and dx 0.12 for the
default form on the regular lattice, dx 0.06 for cspm), seed 0 on the 10 % layout; energy
``E = sum V_i (p'^2/(2 rho0 c0^2) + rho0 |u|^2/2)`` (``SPH.energy``) every 0.005 s to 0.045 s
(every 20 steps for the variants corrected at the edges, whose edge-band energy grows until
the run diverges). Writes ``energy.csv`` (every sample), ``summary.csv`` (one row per case),
``orders.csv`` (observed order over dx 0.24 / 0.12 / 0.06 at 0.04 s: the dx 0.24 csph runs
here, dx 0.12 and 0.06 seed 0 from ``results/table9/runs.csv``, sph from
``results/convergence/convergence.csv``), ``summary.md`` and ``meta.json``. About 6 min on
2 cores, most of it the two cspm runs at dx 0.06.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from harness.analysis.fits import loglog_slope
from harness.analysis.norms import error_norms
from harness.output.provenance import provenance
from harness.output.records import atomic_write_text, write_csv
from methods import get_method, resolve_discretisation
from problems import get_problem
from problems.exceptions import DivergenceError

ROOT = Path(__file__).resolve().parents[2]
TIMES = [round(0.005 * k, 3) for k in range(1, 10)]  # 0.005 ... 0.045 s

#: (case, dx, delta, options, edges): "standard" = the form's own edge treatment, "corrected" =
#: both corrected operators at every particle, "outer" = corrected at every particle that has
#: neighbours on both sides in x and in y (standard only on the outermost row)
CASES = [
    ("consistent", 0.24, 0.0, dict(correction="consistent"), "standard"),
    ("consistent", 0.24, 0.1, dict(correction="consistent"), "standard"),
    ("consistent, delta 0.02", 0.24, 0.1, dict(correction="consistent", diffusion=0.02),
     "standard"),
    ("consistent, no diffusion", 0.24, 0.1, dict(correction="consistent", diffusion=0.0),
     "standard"),
    ("corrected everywhere, no diffusion", 0.24, 0.0,
     dict(correction="consistent", diffusion=0.0), "corrected"),
    ("consistent", 0.12, 0.0, dict(correction="consistent"), "standard"),
    ("cspm", 0.24, 0.0, dict(correction="cspm"), "standard"),
    ("cspm", 0.24, 0.1, dict(correction="cspm"), "standard"),
    ("cspm corrected everywhere", 0.24, 0.0, dict(correction="cspm"), "corrected"),
    ("cspm corrected everywhere", 0.24, 0.1, dict(correction="cspm"), "corrected"),
    ("cspm corrected but the outermost row", 0.24, 0.1, dict(correction="cspm"), "outer"),
    ("cspm", 0.06, 0.0, dict(correction="cspm"), "standard"),
    ("cspm", 0.06, 0.1, dict(correction="cspm"), "standard"),
]


def two_sided(x: np.ndarray, y: np.ndarray, offsets: np.ndarray, nbrs: np.ndarray) -> np.ndarray:
    """Particles with a neighbour on each side in x and in y (every one but the outermost row)."""
    i = np.repeat(np.arange(x.size), np.diff(offsets))
    dx, dy = x[nbrs] - x[i], y[nbrs] - y[i]
    starts = offsets[:-1]
    return ((np.minimum.reduceat(dx, starts) < 0) & (np.maximum.reduceat(dx, starts) > 0)
            & (np.minimum.reduceat(dy, starts) < 0) & (np.maximum.reduceat(dy, starts) > 0))


def _with_edges(cls, edges: str):
    """The form with both corrected operators at more particles than its own edge band:
    ``corrected``: at every particle; ``outer``: at every two-sided particle. These are the
    variants docs/csph.md says are unstable."""
    if edges == "standard":
        return cls

    class Variant(cls):
        def _on_rebuild(self) -> None:
            first = not hasattr(self, "L")
            super()._on_rebuild()
            if first:
                self.interior[:] = (True if edges == "corrected" else
                                    two_sided(self.x, self.y, self.nl.offsets, self.nl.nbrs))

    return Variant


def band_energy(m, band: np.ndarray) -> float:
    """Energy of the particles in ``band`` (same formula as ``SPH.energy``)."""
    med, f = m.problem.medium, m.fields()
    vol = m.mass / (med.rho0 + m.rho)
    e = vol * (f.p.values**2 / (2 * med.rho0 * med.c0**2)
               + 0.5 * med.rho0 * (f.u.values**2 + f.v.values**2))
    return float(np.sum(e[band]))


def run_case(name, dx, delta, opts, edges):
    pb = get_problem("gaussian")
    layout = "perturbed" if delta else "regular"
    disc = resolve_discretisation(pb, dx=dx, layout=layout, delta=delta, seed=0, **opts)
    cls = get_method("csph")
    m = _with_edges(cls, edges)(pb, disc)
    band = ~cls.full_support(m.x, m.y, m.kernel.support * disc.h)
    e0, b0 = m.energy(), band_energy(m, band)
    label = {0.0: "regular", 0.05: "5%", 0.1: "10%"}[delta]
    everywhere = edges != "standard"
    base = dict(case=name, dx=dx, layout=label, delta=delta, seed=0,
                correction=opts["correction"], diffusion=m.opts.diffusion_delta,
                edges={"standard": "standard", "corrected": "corrected",
                       "outer": "standard on the outermost row"}[edges])
    rows = [dict(base, step=0, t=0.0, energy=e0, energy_rel=1.0, energy_band=b0,
                 eps_pre=math.nan)]
    targets = ([n * m.check_every * disc.dt for n in range(1, 10**6)
                if n * m.check_every * disc.dt <= TIMES[-1] + 1e-12] if everywhere else TIMES)
    diverged = None
    for t in targets:
        try:
            f = m.advance_to(t)
        except DivergenceError as err:
            diverged = err.step
            break
        eps = error_norms(pb, f)["eps_pre"] if any(abs(t - s) < 1e-12 for s in TIMES) else math.nan
        e = m.energy()
        rows.append(dict(base, step=m.step, t=m.step * disc.dt, energy=e, energy_rel=e / e0,
                         energy_band=band_energy(m, band), eps_pre=eps))
    df = pd.DataFrame(rows)
    at = lambda t: df.loc[(df.t - t).abs() < 0.5 * disc.dt, "energy_rel"]
    summary = dict(base, n_points=int(m.x.size), steps=int(m.step), diverged_step=diverged,
                   e_rel_0_03=float(at(0.03).iloc[0]) if len(at(0.03)) else math.nan,
                   e_rel_0_04=float(at(0.04).iloc[0]) if len(at(0.04)) else math.nan,
                   e_rel_0_045=float(at(0.045).iloc[0]) if len(at(0.045)) else math.nan,
                   e_rel_max=float(df.energy_rel.max()), e_rel_min=float(df.energy_rel.min()),
                   eps_pre_0_04=float(df.loc[(df.t - 0.04).abs() < 0.5 * disc.dt,
                                             "eps_pre"].iloc[0])
                   if len(at(0.04)) else math.nan)
    if everywhere:  # growth per step of the edge band's energy over its last 5 samples
        tail = df[df.energy_band > 0].tail(5)
        slope = np.polyfit(tail.step, np.log(tail.energy_band), 1)[0]
        summary["band_growth_per_step"] = float(math.exp(slope) - 1)
    return df, summary


def orders(summary: pd.DataFrame) -> pd.DataFrame:
    """Observed order at 0.04 s over dx 0.24 / 0.12 / 0.06, seed 0, regular and 10 %, of the
    consistent and cspm forms and of sph."""
    t9 = pd.read_csv(ROOT / "results/table9/runs.csv")
    conv = pd.read_csv(ROOT / "results/convergence/convergence.csv")
    out = []
    for delta, label in ((0.0, "regular"), (0.1, "10%")):
        for form in ("consistent", "cspm"):
            here = summary[(summary.case == form) & (summary.dx == 0.24)
                           & (summary.delta == delta)].eps_pre_0_04.iloc[0]
            sel = t9[(t9.method == "csph") & (t9.correction == form) & (t9.delta == delta)
                     & (t9.seed == 0) & ((t9.t - 0.04).abs() < 1e-9)].set_index("dx").eps_pre
            dxs, eps = [0.24, 0.12, 0.06], [here, sel[0.12], sel[0.06]]
            out.append(dict(method=f"csph ({form})", layout=label, t=0.04,
                            eps_dx_0_24=eps[0], eps_dx_0_12=eps[1], eps_dx_0_06=eps[2],
                            order=loglog_slope(dxs, eps),
                            source="dx 0.24: this study; 0.12, 0.06: results/table9/runs.csv"))
        s = conv[(conv.method == "sph") & (conv.delta == delta) & (conv.seed == 0)
                 & ((conv.t - 0.04).abs() < 1e-9)].set_index("dx").eps_pre
        eps = [s[0.24], s[0.12], s[0.06]]
        out.append(dict(method="sph", layout=label, t=0.04, eps_dx_0_24=eps[0],
                        eps_dx_0_12=eps[1], eps_dx_0_06=eps[2], order=loglog_slope(dxs, eps),
                        source="results/convergence/convergence.csv"))
    return pd.DataFrame(out)


def markdown(summary: pd.DataFrame, orders_df: pd.DataFrame) -> str:
    lines = ["## csph forms: acoustic energy on the Gaussian pulse", "",
             "h/dx 1.44, C 0.1, seed 0; E/E0 = energy over its initial value "
             "(`python -m harness.dev.csph_energy --out results/csph_forms`).", "",
             "| case | dx | layout | delta | edges | E/E0 at 0.03 s | 0.04 s | 0.045 s | "
             "max E/E0 | diverged at step | edge-band growth per step | eps_pre at 0.04 s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    f = lambda v, d=4: "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{d}f}"
    for r in summary.itertuples():
        g = getattr(r, "band_growth_per_step", math.nan)
        lines.append(f"| {r.case} | {r.dx} | {r.layout} | {r.diffusion} | {r.edges} | "
                     f"{f(r.e_rel_0_03)} | {f(r.e_rel_0_04)} | {f(r.e_rel_0_045)} | "
                     f"{r.e_rel_max:.4g} | "
                     f"{'' if pd.isna(r.diverged_step) else int(r.diverged_step)} | "
                     f"{'' if pd.isna(g) else f'{100 * g:.1f} %'} | {f(r.eps_pre_0_04, 5)} |")
    lines += ["", "Observed order at 0.04 s over dx 0.24 / 0.12 / 0.06 (seed 0):", "",
              "| method | layout | eps_pre dx 0.24 | 0.12 | 0.06 | order | source |",
              "|---|---|---|---|---|---|---|"]
    for r in orders_df.itertuples():
        lines.append(f"| {r.method} | {r.layout} | {r.eps_dx_0_24:.5f} | {r.eps_dx_0_12:.5f} | "
                     f"{r.eps_dx_0_06:.5f} | {r.order:.2f} | {r.source} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/csph_forms")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    started, frames, summaries = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), [], []
    cpu0 = time.process_time()
    for case in CASES:
        df, s = run_case(*case)
        frames.append(df)
        summaries.append(s)
        print({k: s[k] for k in ("case", "dx", "layout", "e_rel_0_04", "e_rel_0_045",
                                  "diverged_step", "eps_pre_0_04")}, flush=True)
    summary = pd.DataFrame(summaries)
    o = orders(summary)
    write_csv(out / "energy.csv", pd.concat(frames, ignore_index=True))
    write_csv(out / "summary.csv", summary)
    write_csv(out / "orders.csv", o)
    atomic_write_text(out / "summary.md", markdown(summary, o))
    meta = dict(provenance(), command=["python", "-m", "harness.dev.csph_energy", "--out", a.out],
                started=started, finished=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                cpu_s=time.process_time() - cpu0, cases=[list(map(str, c)) for c in CASES])
    atomic_write_text(out / "meta.json", json.dumps(meta, indent=2, default=str) + "\n")
    print(markdown(summary, o))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

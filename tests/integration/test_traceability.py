"""Every number the READMEs state comes from a committed result file (or a test that asserts it).

No computation: the checks read README.md, results/README.md and the files under results/.

Three kinds of check:

- the tables: results/README.md's Findings table and the table9, convergence and
  taguchi tables of results/README.md, cell by cell, against the CSV each was read from, to
  the precision printed;
- derived numbers (ratios, differences, durations): each is a template of README text with the
  value computed from the result files; the formatted text must occur in the README, so a
  README number that drifts from its file (or a file that changes under it) fails;
- traceable sentences: every number of 3 or more significant digits in a listed passage must be
  found, to its printed precision, among the numbers of the file(s) named for the passage
  (parameters of the run, listed per passage, and the derived numbers above excepted).
"""
from __future__ import annotations

import json
import re
from datetime import datetime
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
RES = ROOT / "results"
README, RESULTS = "README.md", "results/README.md"
USAGE, CSPH_DOC, PM_DOC = "docs/usage.md", "docs/csph.md", "docs/problems-and-methods.md"


@lru_cache(maxsize=None)
def doc(name: str) -> str:
    """A README with its whitespace runs collapsed to single spaces (line breaks move freely)."""
    return " ".join((ROOT / name).read_text().split())


@lru_cache(maxsize=None)
def csv(rel: str) -> pd.DataFrame:
    return pd.read_csv(RES / rel)


@lru_cache(maxsize=None)
def js(rel: str) -> dict:
    return json.loads((RES / rel).read_text())


# ---------------------------------------------------------------- printed precision

NUMBER = re.compile(r"(?<![A-Za-z0-9_.])\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![A-Za-z0-9_])")
FILE_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def significant_digits(s: str) -> int:
    return len(s.split("e")[0].replace(".", "").lstrip("0"))


def half_unit(s: str) -> float:
    """Half a unit in the last printed place of ``s`` ("0.01286" -> 5e-6, "1.82e8" -> 5e5)."""
    mant, _, exp = s.partition("e")
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    return 0.5 * 10.0 ** (int(exp or 0) - decimals)


def shows(value: float, printed: str) -> bool:
    """``value`` rounds to ``printed`` at the printed precision (absolute values, unless the
    printed number carries its sign)."""
    v = value if printed.startswith("-") else abs(value)
    return abs(v - float(printed)) <= half_unit(printed.lstrip("-")) * (1 + 1e-9)


def sci(value: float, decimals: int) -> str:
    """Compact scientific notation as the READMEs print it: 2.0e-4, 7.8e-18."""
    mant, _, exp = f"{value:.{decimals}e}".partition("e")
    return f"{mant}e{int(exp)}"


def fmt_like(value: float, printed: str) -> str:
    mant, _, exp = printed.partition("e")
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    return f"{value:.{decimals}e}" if exp else f"{value:.{decimals}f}"


# ---------------------------------------------------------------- the result files

def t9(method: str, t: float, dx: float, layout: str, col: str = "eps_pre_mean") -> float:
    d = csv("table9/table9.csv")
    row = d[(d.method == method) & (d.t == t) & (d.dx == dx) & (d.layout == layout)]
    assert len(row) == 1, (method, t, dx, layout)
    return float(row[col].iloc[0])


def minutes(study: str) -> float:
    m = js(f"{study}/meta.json")
    return (datetime.fromisoformat(m["finished"])
            - datetime.fromisoformat(m["started"])).total_seconds() / 60


def _case_minutes(study: str) -> float:
    """The cases' wall seconds, each at its last output time (cumulative), in minutes."""
    r = csv(f"{study}/runs.csv")
    return float(r[r.t == r.groupby("case").t.transform("max")].wall_s.sum() / 60)


def cput(method: str, layout: str, dx: float, col: str) -> float:
    d = csv("cputime/cputime.csv")
    row = d[(d.method == method) & (d.layout_label == layout) & (d.dx == dx)]
    assert len(row) == 1
    return float(row[col].iloc[0])


def bench(*keys):
    v = js("bench/bench.json")
    for k in keys:
        v = v[k]
    return v


def forms(case: str, dx: float, layout: str, col: str) -> float:
    d = csv("csph_forms/summary.csv")
    row = d[(d.case == case) & (d.dx == dx) & (d.layout == layout)]
    assert len(row) == 1, (case, dx, layout)
    return float(row[col].iloc[0])


EVERYWHERE = "corrected everywhere, no diffusion"


def forms_order(method: str, layout: str) -> float:
    d = csv("csph_forms/orders.csv")
    return float(d[(d.method == method) & (d.layout == layout)].order.iloc[0])


def _fdtd_ratio_range():
    r = [t9(m, 0.04, dx, lay) / t9("fdtd", 0.04, dx, "regular")
         for m in ("sph", "csph") for dx in (0.12, 0.06) for lay in ("regular", "5%", "10%")]
    return min(r), max(r)


def _neighbour_share(dx=None):
    d = csv("cputime/cputime.csv")
    d = d[d.method != "fdtd"]
    if dx is not None:
        d = d[d.dx == dx]
    return float((d.wall_neighbour_s / d.wall_total_s).max() * 100)


def _t9_sd_rel():
    d = csv("table9/table9.csv")
    d = d[d.method == "csph"]
    return float((d.eps_pre_std / d.eps_pre_mean).max())


def _t9_drift(dx, delta, stat):
    r = csv("table9/runs.csv")
    s = r[(r.method == "csph") & (r.correction == "consistent") & (r.dx == dx)
          & (r.delta == delta) & ((r.t - 0.04).abs() < 1e-9)]
    return float(getattr(s.momentum_drift_rel, stat)())


def _movable():
    v = csv("validation/plane-wave.csv").iloc[0]
    return int(v.n_points - v.n_driven - v.n_copied)


def _published_steps():
    r = csv("sweep-ratio/runs.csv")
    return int(r[(r.h_ratio - 2).abs() < 1e-9].steps.iloc[0])


def _ppw():
    p = js("validation/plane-wave.json")
    return 2 * np.pi * p["problem"]["c0"] / (p["problem"]["omega"] * p["discretisation"]["dx"])


def _taguchi_minutes(dt=None):
    r = csv("taguchi/runs.csv")
    if dt is not None:
        r = r[(r.dt - dt).abs() < 1e-12]
    return float(r.wall_s.sum() / 60)


def _cfl(method: str = "sph") -> pd.DataFrame:
    d = csv("sweep-cfl/sweep_cfl.csv")
    d = d[d.method == method].sort_values("cfl")
    assert (d.status == "done").all()
    return d


def _stability(method: str, kernel: str, h_ratio: float) -> float:
    d = csv("dispersion/stability.csv")
    row = d[(d.method == method) & (d.kernel == kernel) & ((d.h_ratio - h_ratio).abs() < 1e-9)]
    return float(row.cfl_max.iloc[0])


def _exponent_range(col, methods=("sph", "csph")):
    d = csv("cputime/exponents.csv")
    v = d[d.method.isin(methods)][col]
    return float(v.min()), float(v.max())


def _perturbation_ratios() -> tuple[float, ...]:
    """csph's and sph's 10 % error over their regular one at 0.04 s, dx 0.12 and 0.06."""
    return tuple(t9(m, 0.04, dx, "10%") / t9(m, 0.04, dx, "regular")
                 for m in ("csph", "sph") for dx in (0.12, 0.06))


# ---------------------------------------------------------------- derived numbers

#: (document, template, values): ``template.format(*values())`` must occur in the document
DERIVED = [
    # README: the findings table and the figure's caption
    (README, "its 10 % perturbed error is {:.3f}x its regular one at dx 0.12 (sph: {:.3f}x)",
     lambda: (_perturbation_ratios()[0], _perturbation_ratios()[2])),
    (README, "SPH right-hand side {:.2f}x faster than PySPH's compiled group on the same "
             "particles; FDTD {:.2f}x Devito",
     lambda: (bench("sph_rhs_vs_pysph_ratio"), bench("fdtd_vs_devito_ratio"))),
    (README, "steps in {:.2f} s (published: 14 s)", lambda: (bench("plane_wave_published_case_s"),)),
    # results/README: the findings bullets (moved from the README)
    (RESULTS, "at 0.04 s its 10 % error is {:.3f}x its regular one at dx 0.12 and {:.3f}x at dx "
             "0.06 (sph {:.3f}x and {:.3f}x;",
     _perturbation_ratios),
    (RESULTS, "beats sph by {:.0f} % at dx 0.12 and {:.2f}x at dx 0.06",
     lambda: (100 * (1 - t9("csph", 0.04, 0.12, "10%") / t9("sph", 0.04, 0.12, "10%")),
              t9("sph", 0.04, 0.06, "10%") / t9("csph", 0.04, 0.06, "10%"))),
    (RESULTS, "csph {:.2f}-{:.2f}x sph's step time",
     lambda: (bench("csph_cost", "regular", "consistent_over_sph"),
              bench("csph_cost", "perturbed", "consistent_over_sph"))),
    (RESULTS, "the SPH right-hand side {}\n  directed pair-visits/s at {} particles, {:.2f}x PySPH",
     lambda: (sci(bench("sph_pair_visits_per_s"), 2), bench("sph_particles"),
              bench("sph_rhs_vs_pysph_ratio"))),
    (RESULTS, "{:.1f} % of the compute roofline, {:.2f}x on the 10 %",
     lambda: (100 * bench("sph_rhs_roofline_fraction"), bench("sph_perturbed_over_regular"))),
    (RESULTS, "published plane-wave case steps in {:.2f} s (published: 14 s)",
     lambda: (bench("plane_wave_published_case_s"),)),
    (RESULTS, "{:.2f}x Devito 4.8.23's", lambda: (bench("fdtd_vs_devito_ratio"),)),
    (RESULTS, "neighbour lists {:.2f}x faster than PySPH's",
     lambda: (bench("neighbour_build_vs_pysph_ratio"),)),
    (RESULTS, "N^{:.2f}-{:.2f} from {} to {} points",
     lambda: (min(bench("scaling_exponent").values()), max(bench("scaling_exponent").values()),
              bench("scaling", "sph", "points")[0]["n_points"],
              bench("scaling", "sph", "points")[-1]["n_points"])),
    (RESULTS, "{:.0f} bytes allocated per step",
     lambda: (max(bench("memory", m, "allocated_bytes_per_step") for m in ("sph", "csph", "fdtd")),)),
    (USAGE, "peaks of {:.0f} B per point for sph and csph and {:.0f} for fdtd",
     lambda: (max(bench("memory", m, "peak_bytes_per_point") for m in ("sph", "csph")),
              bench("memory", "fdtd", "peak_bytes_per_point"))),
    (RESULTS, "csph {:.2f} regular, {:.2f} at 10 %; sph {:.2f} and {:.2f}.",
     lambda: (forms_order("csph (consistent)", "regular"), forms_order("csph (consistent)", "10%"),
              forms_order("sph", "regular"), forms_order("sph", "10%"))),
    # README: the corrective-SPH section (results/csph_forms, table9)
    (CSPH_DOC, "the energy of the edge band grows {:.1f} % per step at dx 0.24 on the regular "
             "lattice and the run diverges at step {:.0f}.",
     lambda: (100 * forms(EVERYWHERE, 0.24, "regular", "band_growth_per_step"),
              forms(EVERYWHERE, 0.24, "regular", "diverged_step"))),
    (CSPH_DOC, "the energy lost by 0.04 s is {:.1f} % at dx 0.12 and {:.1f} % at dx 0.24",
     lambda: (100 * (1 - forms("consistent", 0.12, "regular", "e_rel_0_04")),
              100 * (1 - forms("consistent", 0.24, "regular", "e_rel_0_04")))),
    (CSPH_DOC, "at 0.04 s on the 10 % layout {} on average at dx 0.12 and {} at dx 0.06",
     lambda: (sci(_t9_drift(0.12, 0.1, "mean"), 1), sci(_t9_drift(0.06, 0.1, "mean"), 1))),
    # results/README: csph_forms
    (RESULTS, "csph (consistent) {:.2f} regular and {:.2f} at 10 %; sph {:.2f} and {:.2f}",
     lambda: (forms_order("csph (consistent)", "regular"), forms_order("csph (consistent)", "10%"),
              forms_order("sph", "regular"), forms_order("sph", "10%"))),
    (RESULTS, "({} runs, {:.0f} s of CPU on two threads",
     lambda: (len(csv("csph_forms/summary.csv")), js("csph_forms/meta.json")["cpu_s"])),
    (RESULTS, "(energy -{:.1f} % by 0.04 s at dx 0.12 and -{:.1f} % at dx 0.24",
     lambda: (100 * (1 - forms("consistent", 0.12, "regular", "e_rel_0_04")),
              100 * (1 - forms("consistent", 0.24, "regular", "e_rel_0_04")))),
    # results/README: table9 headlines
    (RESULTS, "FDTD is {:.1f}-{:.0f}x more accurate than either SPH", _fdtd_ratio_range),
    (RESULTS, "Halving dx divides FDTD's error by {:.2f} (second order) and regular sph's by "
              "{:.2f}, but sph's perturbed layouts' by only {:.2f} (5 %) and {:.2f} (10 %)",
     lambda: tuple(t9(m, 0.04, 0.12, lay) / t9(m, 0.04, 0.06, lay)
                   for m, lay in (("fdtd", "regular"), ("sph", "regular"), ("sph", "5%"),
                                  ("sph", "10%")))),
    (RESULTS, "its 10 % error is {:.3f}x its regular-layout error at dx 0.12 and {:.3f}x at dx "
              "0.06 (sph: {:.3f}x and {:.3f}x)",
     _perturbation_ratios),
    (RESULTS, "standard deviations at most {} of the mean", lambda: (sci(_t9_sd_rel(), 1),)),
    (RESULTS, "csph beats sph by {:.0f} % at dx 0.12", lambda: (
        100 * (1 - t9("csph", 0.04, 0.12, "10%") / t9("sph", 0.04, 0.12, "10%")),)),
    (RESULTS, "by a factor {:.2f} at dx 0.06 ({:.5f} against {:.5f})", lambda: (
        t9("sph", 0.04, 0.06, "10%") / t9("csph", 0.04, 0.06, "10%"),
        t9("csph", 0.04, 0.06, "10%"), t9("sph", 0.04, 0.06, "10%"))),
    (RESULTS, "mean over the seeds, {} (max {}) at 10 % and {} at 5 % at dx 0.12, "
              "{} and {} at dx 0.06; {} on the regular lattice at dx 0.12 and {} at dx 0.06",
     lambda: tuple(sci(v, 1) for v in (
         _t9_drift(0.12, 0.1, "mean"), _t9_drift(0.12, 0.1, "max"),
         _t9_drift(0.12, 0.05, "mean"), _t9_drift(0.06, 0.1, "mean"),
         _t9_drift(0.06, 0.05, "mean"), _t9_drift(0.12, 0.0, "mean"),
         _t9_drift(0.06, 0.0, "mean")))),
    (RESULTS, "Machine: 2 vCPU, numba {}, numpy {}, float64",
     lambda: (js("table9/meta.json")["versions"]["numba"],
              js("table9/meta.json")["versions"]["numpy"])),
    (RESULTS, "eps_pre 2.08-12.9x (median {:.2f}), `eps_pre_l2n` 0.123-0.766x (median {:.3f}), "
              "`eps_pre_dom` 0.556-3.46x (median {:.2f})",
     lambda: tuple(float(csv("published/taguchi.csv")[f"ratio_{n}"].median())
                   for n in ("eps_pre", "eps_pre_l2n", "eps_pre_dom"))),
    (CSPH_DOC, "a 10 % error {:.1f} times its regular one at dx 0.06",
     lambda: (float(csv("published/trend.csv").query(
         "source == 'published sph_corrective' and time == 't1' and dx == 0.06")
         .over_regular_10.iloc[0]),)),
    (RESULTS, "12 of them, took {:.1f} min on 2 cores;", lambda: (minutes("published"),)),
    # durations of the committed runs
    (RESULTS, "(22 cases, {:.1f} min on 2 cores: `started`", lambda: (minutes("table9"),)),
    (RESULTS, "the 6 not shared with table9 in a run of {:.1f} min on 2 cores", lambda: (minutes("convergence"),)),
    (RESULTS, "the rbffd case added with issue 31 in {:.2f} min on 2 cores", lambda: (minutes("snapshots"),)),
    (RESULTS, "alone ({:.2f} min: `started`", lambda: (minutes("cputime"),)),
    (RESULTS, "add up to {:.1f} min", lambda: (csv("cputime/cputime.csv").wall_total_s.sum() / 60,)),
    (RESULTS, "(27 runs; {:.1f} min", lambda: (minutes("taguchi"),)),
    (RESULTS, "{:.1f} of the cases' {:.1f} min of `wall_s`",
     lambda: (_taguchi_minutes(5e-7), _taguchi_minutes())),
    (RESULTS, "added in a run of {:.1f} min on 2 cores: `started`", lambda: (minutes("sweep-cfl"),)),
    (RESULTS, "101 runs, {:.2f} min on 2 cores", lambda: (minutes("sweep-ratio"),)),
    (RESULTS, "C 0.35; {:.2f} min", lambda: (minutes("sweep-dx"),)),
    (RESULTS, "cases; {:.1f} min of the cases' `wall_s` on 2 cores", lambda: (_case_minutes("courant"),)),
    # cputime
    (RESULTS, "is {:.1f} % of its time at dx 0.08",
     lambda: (100 * cput("rbffd", "regular", 0.08, "wall_setup_s")
              / cput("rbffd", "regular", 0.08, "wall_total_s"),)),
    (RESULTS, "p = {:.2f}-{:.2f} for sph and csph on every layout and {:.2f} for fdtd",
     lambda: (*_exponent_range("p_per_step"), _exponent_range("p_per_step", ("fdtd",))[0])),
    (RESULTS, "like N^{:.2f}-{:.2f} for SPH", lambda: _exponent_range("p_total_wall")),
    (RESULTS, "sph {:.1f} ms/step regular, {:.1f} ms at 5 %, {:.1f} ms at 10 %; csph (consistent "
              "form) {:.1f} / {:.1f} / {:.1f} ms",
     lambda: tuple(1e3 * cput(m, lay, 0.08, "s_per_step")
                   for m in ("sph", "csph") for lay in ("regular", "5%", "10%"))),
    (RESULTS, "({:.2f}x sph regular, {:.2f}x at 10 %)",
     lambda: (cput("csph", "regular", 0.08, "s_per_step") / cput("sph", "regular", 0.08, "s_per_step"),
              cput("csph", "10%", 0.08, "s_per_step") / cput("sph", "10%", 0.08, "s_per_step"))),
    (RESULTS, "cost sph {:.2f}x (5 %) and {:.2f}x (10 %) the regular one at dx 0.08, csph {:.2f}x "
              "and {:.2f}x",
     lambda: tuple(cput(m, lay, 0.08, "s_per_step") / cput(m, "regular", 0.08, "s_per_step")
                   for m in ("sph", "csph") for lay in ("5%", "10%"))),
    (RESULTS, "at most {:.2f} % of an SPH case's wall time (at dx 0.32; {:.2f} % or less at dx 0.08)",
     lambda: (_neighbour_share(), _neighbour_share(0.08))),
    (RESULTS, "(`neighbour_builds` {:.0f} in `runs.csv`)",
     lambda: (csv("cputime/runs.csv").neighbour_builds.max(),)),
    (RESULTS, "runs to within {:.1f} % (`plane_wave_measured.csv`)",
     lambda: (100 * (csv("dispersion/plane_wave_measured.csv").eps_pre_measured
                     / csv("dispersion/plane_wave_measured.csv").eps_pre_predicted - 1)
              .abs().max(),)),
    # sweep-cfl
    (RESULTS, "Every run is stable up to C = {:.3f}, the top of the range (the lattice bound of "
              "`harness dispersion` for the cubic kernel at h/dx 2 is {:.2f}). eps_pre falls slowly "
              "with C, from {:.4f} at C {:.3f} to {:.4f} at {:.3f} (4-point moving average {:.4f} "
              "to {:.4f})",
     lambda: (_cfl().cfl.max(), _stability("sph", "cubic", 2.0), _cfl().eps_pre.iloc[0],
              _cfl().cfl.iloc[0], _cfl().eps_pre.iloc[-1], _cfl().cfl.iloc[-1],
              _cfl().eps_pre_ma4.dropna().iloc[0], _cfl().eps_pre_ma4.iloc[-1])),
    (USAGE, "above C = {:.3f}, the top of the sweep-cfl study's range", lambda: (_cfl().cfl.max(),)),
    (RESULTS, "its measured limit {:.2f} (30 runs", lambda: (_cfl("rbffd").cfl.max(),)),
    (RESULTS, "eps_pre falls from {:.2e} at C {:.4f} to {:.2e} at {:.2f}, about {:.0f} times below",
     lambda: (_cfl("rbffd").eps_pre.iloc[0], _cfl("rbffd").cfl.iloc[0],
              _cfl("rbffd").eps_pre.iloc[-1], _cfl("rbffd").cfl.iloc[-1],
              round(_cfl().eps_pre.iloc[-1] / _cfl("rbffd").eps_pre.iloc[-1], -3))),
    (RESULTS, "asks for `--force` above C = {:.3f}", lambda: (_cfl().cfl.max(),)),
    # sweep-ratio
    (RESULTS, "({:.1f} particles per wavelength", lambda: (_ppw(),)),
    # bench
    (RESULTS, "| {:.2f} s ({} steps; the published study reports 14 s)",
     lambda: (bench("plane_wave_published_case_s"), _published_steps())),
    (RESULTS, "{:.1f} % of the bandwidth (`fdtd_roofline_fraction` x 16/24)",
     lambda: (100 * bench("fdtd_roofline_fraction") * 16 / 24,)),
    (RESULTS, "| {:.2f}x ({} vs {} directed pair-visits/s; rates equal to {} relative)",
     lambda: (bench("sph_rhs_vs_pysph_ratio"), sci(bench("sph_pair_visits_per_s"), 2),
              sci(bench("pysph_rhs_pair_visits_per_s"), 2), sci(bench("pysph_rhs_max_rel_diff"), 1))),
    (RESULTS, "| {:.1f} % (roofline {} pair-visits/s)",
     lambda: (100 * bench("sph_rhs_roofline_fraction"),
              sci(bench("sph_roofline_pair_visits_per_s"), 2))),
    (RESULTS, "| {:.2f}x ({}; {} on 1 thread, regular)",
     lambda: (bench("sph_perturbed_over_regular"), sci(bench("sph_pair_visits_per_s_perturbed"), 2),
              sci(bench("sph_pair_visits_per_s_1_thread"), 2))),
    (RESULTS, "| {:.2f}x regular, {:.2f}x 10 % |",
     lambda: (bench("csph_cost", "regular", "consistent_over_sph"),
              bench("csph_cost", "perturbed", "consistent_over_sph"))),
    (RESULTS, "| {:.2f}x ({} over the {} movable particles' {:.1f} list entries)",
     lambda: (bench("plane_wave_published_rate_ratio"),
              sci(bench("plane_wave_published", "pair_visits_per_s"), 2),
              bench("plane_wave_published", "movable"),
              bench("plane_wave_published", "mean_neighbours"))),
    (RESULTS, "({:.1f} % of the gather-free roofline)",
     lambda: (100 * bench("sph_rhs_roofline_fraction"),)),
    (RESULTS, "({} particles, {} of them movable, {:.1f} mean neighbours",
     lambda: (int(csv("validation/plane-wave.csv").n_points.iloc[0]), _movable(),
              csv("validation/plane-wave.csv").mean_neighbours.iloc[0])),
    (RESULTS, "costs {:.2f} ms a step ({:.2f} s over {} steps)",
     lambda: (1e3 * bench("plane_wave_published_case_s") / _published_steps(),
              bench("plane_wave_published_case_s"), _published_steps())),
    (RESULTS, "cache {:.1f} s, warm {:.1f} s ({} cache files",
     lambda: (bench("start", "cold_start_s"), bench("start", "warm_start_s"),
              bench("start", "cold_start_cache_files"))),
]


@lru_cache(maxsize=None)
def _derived_spans(name: str) -> list[tuple[int, int]]:
    text, spans = doc(name), []
    for d, template, values in DERIVED:
        if d == name:
            expected = " ".join(template.format(*values()).split())
            i = text.find(expected)
            if i >= 0:
                spans.append((i, i + len(expected)))
    return spans


@pytest.mark.parametrize("name, template, values", DERIVED,
                         ids=[f"{d}: {t[:40]}" for d, t, _ in DERIVED])
def test_derived_number_matches_its_files(name, template, values):
    expected = " ".join(template.format(*values()).split())
    assert expected in doc(name), f"{name} should say {expected!r} (computed from results/)"


# ---------------------------------------------------------------- traceable passages

#: (document, start, end, files, parameters): every number of 3+ significant digits between
#: ``start`` and the end of ``end`` is in one of ``files`` (in any of ``scales``; a number
#: followed by % also as a fraction), except the parameters and the derived numbers above
TRACEABLE = [
    (README, "| finding | where |", "| FDTD converges at second order (1.96);",
     ["verdict/verdict.csv", "convergence/orders.csv"],
     ["0.1", "0.03", "0.01", "0.003", "1e-2", "3e-3", "1e-3", "0.001"], (1,)),
    (README, "| A rigid wall at 30 degrees to the lattice", "cut cells converges at 2.76 |",
     ["wall/cost.csv", "wall/orders.csv"], [], (1,)),
    (RESULTS, "## verdict/ — best against best", "a family that never reaches them.",
     ["verdict/verdict.csv"], ["0.1", "0.03", "0.01", "0.003", "1e-2", "3e-3", "1e-3", "0.001"],
     (1,)),
    (PM_DOC, "| `gaussian` |", "test_gaussian_exact.py`) |", [], ["0.5", "1e-9"], (1,)),
    (RESULTS, "- FDTD converges at order", "`results/convergence/orders.csv`);",
     ["convergence/orders.csv"], ["0.24", "0.015"], (1,)),
    (CSPH_DOC, "Measured on the Gaussian pulse (h/dx 1.44,", "test_consistent_pair_needs_its_diffusion`).",
     ["csph_forms/summary.csv"], ["1.44"], (1,)),
    (CSPH_DOC, "delta = 0.1 is the literature's standard value", "`results/table9/runs.csv`).",
     ["csph_forms/summary.csv", "convergence/convergence.csv"], [], (1,)),
    (RESULTS, "| run | dx | layout | E/E0 at 0.03 s |", "| 0.9390 | 0.9223 | 0.9147 | 0.01473 |",
     ["csph_forms/summary.csv"], [], (1,)),
    (RESULTS, "The correction everywhere (edges included", "from `convergence/convergence.csv`).",
     ["csph_forms/summary.csv", "csph_forms/orders.csv"], [], (1,)),
    (RESULTS, "- Speed (`harness bench`", "allocated per step.", ["bench/bench.json"],
     ["4.8.23"], (1,)),
    (RESULTS, "| eps_pre | eps_vel | eps_rho |", "| 5.524e-5 | 5.524e-5 | 5.524e-5 |",
     ["validation/plane-wave.csv"], [], (1, 50 / 340**2)),
    (RESULTS, "`harness validate` (plane wave", "`plane-wave.json`).",
     ["validation/plane-wave.csv", "validation/plane-wave.json"], [], (1,)),
    (RESULTS, "propagate the 800 rad/s wave about 1 % slow", "`dispersion/plane_wave_prediction.csv`)",
     ["dispersion/plane_wave_prediction.csv"], ["800"], (1,)),
    (RESULTS, "- `stability.csv`: the Courant limit", "(no committed run measures by how much).",
     ["dispersion/stability.csv"], ["400", "1.05"], (1,)),
    (RESULTS, "- `plane_wave_prediction.csv`, `plane_wave_h_ratio.png`", "csph and fdtd converge.",
     ["dispersion/plane_wave_prediction.csv", "dispersion/plane_wave_measured.csv"],
     ["800", "0.05", "0.35", "0.065", "0.015"], (1,)),
    (RESULTS, "csph beats sph by", "0.00716 at 0.06)", ["table9/table9.csv"], [], (1,)),
    (RESULTS, "**rbffd** (issue 31; degree 4,", "(7.841e-06 at dx 0.04).",
     ["table9/table9.csv", "convergence/orders.csv", "convergence/convergence.csv"],
     ["0.9", "0.24", "0.12", "0.06", "0.04"], (1,)),
    (RESULTS, "The csph records (`runs.csv`) also give", "at dx 0.06.", ["table9/runs.csv"], [],
     (1,)),
    (RESULTS, "Headlines: FDTD converges at second order", "not at 0.24 or 0.04.",
     ["convergence/convergence.csv", "convergence/orders.csv"], ["0.015", "1.44"], (1,)),
    (RESULTS, "eps_pre at 2000 steps (t = 7.06 ms)", "rbffd 8.05e-6.",
     ["snapshots/snapshots.csv"], ["1.44", "2000"], (1, 1e3)),
    (RESULTS, "At 160801 particles", "25.2 ms", ["cputime/cputime.csv"], [], (1, 1e3)),
    (RESULTS, "FDTD: 4.46 ms/step at 2563201 cells", "(2.47e8).", ["cputime/cputime.csv"],
     [], (1, 1e3)),
    (RESULTS, "rbffd's set-up (the weights:", "6.73e6 node-steps/s)", ["cputime/cputime.csv"],
     ["52", "65"], (1, 1e3)),
    (RESULTS, "| source | dof | F (eps_pre) |", "| Error | 8 | | | 2.0e-4 | |",
     ["taguchi/anova_eps_pre.csv"], [], (1,)),
    (RESULTS, "AxB table of mean eps_pre", "(0.127).", ["taguchi/two_way_AB.csv"],
     ["0.07", "0.06", "0.10", "0.05", "0.86", "1.43"], (1,)),
    (RESULTS, "the larger share (F share A", "`tests/unit/test_design.py`);",
     ["../harness/published/taguchi_table5_anova.csv"], [], (1,)),
    (RESULTS, "Our eps_pre are larger than the published ones", "taguchi_table4_pre.csv`),",
     ["../harness/published/taguchi_table4_pre.csv"], [], (1e-3,)),
    (RESULTS, "4-point moving average (`eps_pre_ma4`", "gives 0.127.",
     ["sweep-ratio/sweep_ratio.csv"], [], (1,)),
    (RESULTS, "eps_pre *grows* as dx shrinks", "(R^2 0.949).", ["sweep-dx/sweep_dx.csv",
                                                                "sweep-dx/sweep_dx.md"],
     ["0.015"], (1,)),
    (RESULTS, "(R^2 0.949). At fixed h/dx the", "`dispersion/plane_wave_prediction.csv`)",
     ["dispersion/plane_wave_prediction.csv"], [], (1,)),
    (RESULTS, "| target | measured | met? |", "| sph 0.997, csph 0.960, fdtd 1.00, rbffd 1.11 | no (rbffd) |",
     ["bench/bench.json"], ["1.44", "2000", "0.9", "1.1", "250", "0.85", "1.5"], (1, 1e-9)),
    (RESULTS, "| lever | regular | 10 % perturbed |", "| 296 M | 278 M |",
     ["bench/levers.json"], [], (1e-6,)),
    (RESULTS, "- Memory (fresh process", "`test_stepping_allocates_nothing`).",
     ["bench/bench.json"], ["190"], (1,)),
    (RESULTS, "| published | reproduced? | measured |", "the side by side reports all three.",
     ["published/agreement.csv", "published/sensitivity.csv", "published/trend.csv",
      "published/taguchi.csv", "published/anova.csv", "published/sweeps.csv",
      "published/table9.csv", "../harness/published/table9_published.csv",
      "../harness/published/taguchi_table5_anova.csv", "../harness/published/sweeps_published.csv"],
     ["1.5", "1.44", "1e-20", "4.90", "0.219", "1.24", "4.8"], (1,)),
    (CSPH_DOC, "The diagonal moments are positive", "(`results/published/trend.csv`).",
     ["csph_forms/summary.csv", "convergence/convergence.csv"], ["0.24", "0.06", "0.04", "0.045",
                                                                "0.03", "2e-4", "4.8"], (1,)),
    (RESULTS, "| method treatment, layout | observed order |", "No run diverged.",
     ["wall/orders.csv", "wall/wall.csv"], ["0.24", "0.03", "0.015", "1.25", "1.69", "1.0000"],
     (1,)),
    (RESULTS, "Accuracy against cost at theta 30", "that is left.",
     ["wall/cost.csv", "wall/orders.csv"], ["1e-2", "3e-3"], (1,)),
    (RESULTS, "rbffd (issues 31 and 32; [rbffd.md]", "does worse than the images.",
     ["wall/wall.csv", "wall/orders.csv", "wall/cost.csv"],
     ["104", "3.47e-04", "1.0332", "1e-2", "3e-3"], (1,)),
    (RESULTS, "## cylinder/ — the CAA workshop's rigid cylinder", "than at C 0.1, `cylinder/courant.md`).",
     ["cylinder/cylinder.csv", "cylinder/orders.csv", "courant/best.csv"],
     ["0.1", "0.05", "0.025", "0.0125", "0.00625", "0.3", "0.5", "236", "174", "160", "1.11"],
     (1,)),
    (RESULTS, "At D/20, the workshop's figure", "([wall-sph.md](../docs/wall-sph.md)).",
     ["cylinder/cylinder.csv"], ["1.8e3"], (1,)),
    (RESULTS, "Accuracy against cost (`cylinder/cost.md`)", "towards its limit.",
     ["cylinder/cost.csv", "cylinder/cylinder.csv", "cylinder/courant.csv",
      "cylinder/orders.csv"],
     ["1e-2", "3e-3", "160"],
     (1,)),
    (RESULTS, "rbffd (issue 32, [rbffd.md]", "(`bench/bench.json`).",
     ["cylinder/cost.csv", "cylinder/orders.csv", "cylinder/cylinder.csv",
      "cylinder/attribution.csv", "verdict/verdict.csv"], ["7.36", "1e-2", "3e-3", "1e-3", "160", "100"], (1,)),
    (README, "The CAA workshop's rigid cylinder", "(best: 0.0961) |",
     ["cylinder/cost.csv", "cylinder/orders.csv", "cylinder/cylinder.csv"], [], (1,)),
    (RESULTS, "## media/ — a plane pulse crossing", "the problem still runs oblique incidence.",
     ["media/media.csv", "media/orders.csv", "media/spurious.csv", "media/cost.csv"],
     ["434", "250", "0.24", "0.03", "0.06", "0.015", "0.0075", "3596"], (1,)),
    (RESULTS, "**The stress contrast**", "R and T within 0.01 %).",
     ["media/stability.csv", "media/media.csv"], ["0.24", "0.02", "0.6", "3596", "0.015"],
     (1, 1e3)),
    (RESULTS, "## fluid-cylinder/ — the workshop pulse", "says the time error is not.",
     ["fluid-cylinder/fluid-cylinder.csv", "fluid-cylinder/orders.csv",
      "fluid-cylinder/cost.csv", "courant/best.csv"],
     ["510", "0.025", "0.0125", "0.05", "0.3"], (1,)),
    (README, "Two fluids, moderate contrast", "wrong by hundreds of per cent |",
     ["media/cost.csv", "media/orders.csv"], ["0.06", "0.12", "0.03", "0.15"], (1,)),
    (README, "The workshop pulse and a penetrable cylinder", "fdtd4 1.00 s |",
     ["fluid-cylinder/cost.csv", "fluid-cylinder/orders.csv"], ["510"], (1,)),
    (RESULTS, "## courant/ — each scheme's best-practice", "last output time, not the cylinders' longer runs.",
     ["courant/best.csv", "courant/courant.csv"], ["906", "0.24", "0.12", "0.06", "0.0118", "1.01"],
     (1,)),
    (RESULTS, "- The CI speed guard", "against the 2x limit.", [],
     ["0.86", "0.98", "0.92", "1.84", "1.80", "1.85", "0.82", "1.31"], (1,)),
]


def _numbers(text: str, start: str, end: str):
    i = text.find(start)
    assert i >= 0, f"passage not found: {start!r}"
    j = text.find(end, i)
    assert j >= 0, f"end of passage not found: {end!r}"
    j += len(end)
    for m in NUMBER.finditer(text, i, j):
        yield m.start(), m.group(), text[m.end():m.end() + 2].strip().startswith("%")


@lru_cache(maxsize=None)
def _file_numbers(rel: str) -> np.ndarray:
    return np.abs(np.array([float(v) for v in FILE_NUMBER.findall((RES / rel).read_text())]))


def untraced(name: str, text: str, entry, checked: list | None = None) -> list[str]:
    """The numbers of a passage found in none of its files (``checked`` collects the others)."""
    _, start, end, files, params, scales = entry
    spans = _derived_spans(name) if text is doc(name) else []
    bad = []
    for pos, s, percent in _numbers(text, start, end):
        if significant_digits(s) < 3 or s in params or any(a <= pos < b for a, b in spans):
            continue
        target, tol = float(s), half_unit(s) * (1 + 1e-9)
        found = False
        for rel in files:
            vals = _file_numbers(rel)
            for k in scales + ((100,) if percent else ()):
                if np.any(np.abs(vals * k - target) <= tol):
                    found = True
        if not found:
            bad.append(s)
        elif checked is not None:
            checked.append(s)
    return bad


@pytest.mark.parametrize("entry", TRACEABLE, ids=[f"{e[0]}: {e[1][:40]}" for e in TRACEABLE])
def test_traceable_passage_numbers_are_in_their_files(entry):
    name = entry[0]
    checked: list[str] = []
    bad = untraced(name, doc(name), entry, checked)
    assert not bad, f"{name}, {entry[1]!r}: {bad} not in {entry[3]}"
    # a passage with files names numbers to check (the file-less ones guard against new ones)
    assert checked or not entry[3], f"{entry[1]!r}: no number of 3+ digits left to check"


def test_the_checks_catch_a_drifted_number():
    """A README number changed in memory is caught by the passage check and the derived check."""
    entry = next(e for e in TRACEABLE if e[1] == "- Memory (fresh process")
    text = doc(RESULTS)
    assert "peak 461 B/point" in text
    assert untraced(RESULTS, text.replace("peak 461 B/point", "peak 462 B/point"), entry) == ["462"]
    name, template, values = DERIVED[0]
    assert " ".join(template.format(*values()).split()) in doc(name)
    drifted = template.format(*(v + 0.002 for v in values()))
    assert drifted not in doc(name)


# ---------------------------------------------------------------- the tables

def _table(text: str, header_start: str) -> list[list[str]]:
    """Rows (cells stripped) of the markdown table whose header row starts with ``header_start``;
    read from the raw file, where a table is one line per row."""
    lines = text.splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith(header_start))
    rows = []
    for ln in lines[i:]:
        if not ln.startswith("|"):
            break
        rows.append([c.strip() for c in ln.strip().strip("|").split("|")])
    return [rows[0]] + rows[2:]


def _mean_sd(cell: str) -> tuple[str, str | None]:
    mean, _, sd = cell.partition("±")
    return mean.strip(), (sd.strip() or None)


README_ROWS = {"fdtd": ("fdtd", "regular"), "sph, regular": ("sph", "regular"),
               "sph, 10 % perturbed": ("sph", "10%"),
               "csph (consistent), regular": ("csph", "regular"),
               "csph (consistent), 10 % perturbed": ("csph", "10%")}


def test_readme_headline_table_is_table9():
    rows = _table((ROOT / RESULTS).read_text(), "| eps_pre at 0.04 s, Gaussian")
    header, body = rows[0], rows[1:]
    assert "results/table9/table9.csv" in header[0]
    t = float(re.search(r"eps_pre at ([\d.]+) s", header[0]).group(1))
    dxs = [float(h.split()[1]) for h in header[1:]]
    assert sorted(r[0] for r in body) == sorted(README_ROWS)
    for label, *cells in body:
        method, layout = README_ROWS[label]
        for dx, cell in zip(dxs, cells):
            mean, sd = _mean_sd(cell)
            assert shows(t9(method, t, dx, layout), mean), (label, dx, cell)
            if layout == "regular":
                assert sd is None, (label, dx)
            else:
                assert sd is not None and shows(t9(method, t, dx, layout, "eps_pre_std"), sd), \
                    (label, dx, cell, fmt_like(t9(method, t, dx, layout, "eps_pre_std"), sd))


def test_results_table9_table_is_table9_csv():
    rows = _table((ROOT / RESULTS).read_text(), "| method | t (s) | dx 0.12 regular")
    cols = [(0.12, "regular"), (0.12, "5%"), (0.12, "10%"),
            (0.06, "regular"), (0.06, "5%"), (0.06, "10%")]
    assert len(rows) == 11  # sph, csph, cspm, fdtd, rbffd at two times
    for method, t, *cells in rows[1:]:
        for (dx, layout), cell in zip(cols, cells):
            if cell == "n/a":
                assert method == "fdtd" and layout != "regular"
                continue
            mean, sd = _mean_sd(cell)
            assert shows(t9(method, float(t), dx, layout), mean), (method, t, dx, layout, cell)
            if sd is not None:
                assert shows(t9(method, float(t), dx, layout, "eps_pre_std"), sd), \
                    (method, t, dx, layout, cell)


def test_results_convergence_table_is_orders_and_convergence_csv():
    rows = _table((ROOT / RESULTS).read_text(), "| method | layout | order at 0.02 s")
    orders, conv = csv("convergence/orders.csv"), csv("convergence/convergence.csv")
    deltas = {"regular": 0.0, "5 %": 0.05, "10 %": 0.1}
    assert len(rows) == 14  # sph, csph, cspm, rbffd on 3 layouts, fdtd
    for method, layout, o2, o4, eps in rows[1:]:
        delta = deltas[layout]
        for t, printed in ((0.02, o2), (0.04, o4)):
            o = orders[(orders.method == method) & (orders.delta == delta) & (orders.t == t)]
            assert shows(float(o.order.iloc[0]), printed), (method, layout, t)
        c = conv[(conv.method == method) & (conv.delta == delta) & (conv.t == 0.04)]
        c = c.set_index("dx").eps_pre
        parts = [p.strip() for p in re.split(r"/", eps.replace("(", "").replace(")", ""))]
        dx_levels = [0.24, 0.12, 0.06, 0.04]
        for dx, part in zip(dx_levels, parts):
            if ":" in part or "," in part:  # fdtd's finer levels: "0.03: 0.00021, 0.015: 0.00005"
                for pair in part.split(","):
                    d, v = (x.strip() for x in pair.split(":"))
                    assert shows(float(c[float(d)]), v), (method, d, v)
            elif part == "diverged":
                assert np.isnan(c[dx]), (method, layout, dx)
            else:
                assert shows(float(c[dx]), part), (method, layout, dx, part)


def test_results_taguchi_table_is_anova_csv():
    rows = _table((ROOT / RESULTS).read_text(), "| source | dof | F (eps_pre)")
    a = csv("taguchi/anova_eps_pre.csv").set_index("source")
    names = {"A (dx)": "A", "B (h)": "B", "C (dt)": "C", "AB": "AB", "AC": "AC", "BC": "BC",
             "Error": "Error"}
    assert len(rows) == 8
    for src, dof, F, p, contrib, share in rows[1:]:
        r = a.loc[names[src]]
        assert int(dof) == int(r.dof)
        for printed, col in ((F, "F"), (p, "p_value"), (contrib, "contribution_pct"),
                             (share, "f_share_pct")):
            if printed:
                assert shows(float(r[col]), printed), (src, col, printed)


def test_results_sweep_ratio_claims_are_sweep_ratio_csv():
    """The moving-average statements of the sweep-ratio section, value by value."""
    d = csv("sweep-ratio/sweep_ratio.csv")
    ma = d.set_index(d.h_ratio.round(2)).eps_pre_ma4
    text = doc(RESULTS)
    assert (f"it is {ma[3.0]:.3f} at h/dx 3, {ma[4.0]:.3f} at 4 and {ma[4.8]:.3f} at 4.8"
            in text)
    low = ma[ma <= 0.15].index
    runs = [[low[0]]]
    for h in low[1:]:
        (runs[-1].append(h) if abs(h - runs[-1][-1] - 0.04) < 1e-9 else runs.append([h]))
    spans = [(r[0], r[-1]) for r in runs]
    assert spans[:2] == [(1.04, 1.64), (2.0, 2.52)], spans
    assert "at or below 0.15 for h/dx 1.04-1.64 and 2.00-2.52" in text
    best = ma.idxmin()
    assert f"(minimum {ma[best]:.4f} at {best:.2f};" in text
    raw = d.set_index(d.h_ratio.round(2)).eps_pre
    assert f"the single smallest run, {raw.min():.5f} at {raw.idxmin():.2f}," in text
    below = raw[raw.index < 0.92]
    assert below.min() > 0.4
    assert f"are above 0.4 ({below.min():.3f}-{below.max():.3f})" in text

"""Curated mutation check: each mutant is a one-line 1 % change of a physical coefficient, a
flipped sign or an off-by-one, applied in a temporary copy of the repository; the fast tests
that should catch it are run there, and the outcome goes to ``results/quality/mutants.md``.

    python -m tests.mutants [--only NAME,...] [--out results/quality/mutants.md]

Every numerical module has at least one mutant; a mutant that survives its tests is a gap in
the suite. Not part of CI (each mutant recompiles the numba kernels it touches); the run time
is written into the report.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str
    old: str
    new: str
    tests: tuple[str, ...]
    what: str


M = Mutant
MUTANTS = (
    M("norm-eps_pre", "harness/analysis/norms.py",
      '"eps_pre": float(np.sqrt(np.mean(dp**2)) / problem.amplitude)',
      '"eps_pre": float(np.sqrt(np.mean(dp**2)) / (1.01 * problem.amplitude))',
      ("tests/unit/test_norms.py",), "eps_pre normalisation 1 % off"),
    M("norm-eps_vel_max", "harness/analysis/norms.py", '"eps_vel_max": float(vel_max / med.c0)',
      '"eps_vel_max": float(vel_max / (1.01 * med.c0))', ("tests/unit/test_norms.py",),
      "eps_vel_max normalisation 1 % off"),
    M("csph-diffusion-coefficient", "methods/sph/csph_ops.py", "* div - 2.0 * nuw[i] * sd",
      "* div - 2.02 * nuw[i] * sd", ("tests/accuracy/test_csph_diffusion.py",),
      "density-diffusion coefficient 1 % off"),
    M("csph-diffusion-delta", "methods/sph/csph.py",
      "nu = self.opts.diffusion_delta * self.disc.h",
      "nu = 1.01 * self.opts.diffusion_delta * self.disc.h",
      ("tests/accuracy/test_csph_diffusion.py",), "diffusion nu = delta h c0 1 % off"),
    M("csph-inverse-sign", "methods/sph/correction.py", "lxy = -mxy / det", "lxy = mxy / det",
      ("tests/accuracy/test_csph.py::test_corrected_operators_exact_for_linear_fields",),
      "off-diagonal of L = M^-1 with the wrong sign"),
    M("sph-continuity-1pct", "methods/sph/ops.py",
      "out[i] = (rho0 + rho[i]) * s if form_rho else rho0 * s",
      "out[i] = 1.01 * (rho0 + rho[i]) * s if form_rho else rho0 * s",
      ("tests/accuracy/test_sph.py",), "SPH continuity rate 1 % off"),
    M("sph-momentum-sign", "methods/sph/ops.py", "ax[i] = -sx", "ax[i] = sx",
      ("tests/accuracy/test_sph.py",), "x-acceleration with the wrong sign"),
    M("sph-leapfrog-half-kick", "methods/sph/solver.py",
      "sph_ops.kick(self.u, self.v, self.ax, self.ay, 0.5 * d.dt)",
      "sph_ops.kick(self.u, self.v, self.ax, self.ay, 0.505 * d.dt)",
      ("tests/accuracy/test_sph.py", "tests/perf/test_bench.py::test_small_run"),
      "leap-frog start-up half kick 1 % long"),
    M("kernel-cubic-norm", "methods/sph/kernels.py", "a = 10.0 / (7.0 * math.pi * h * h)\n",
      "a = 10.1 / (7.0 * math.pi * h * h)\n", ("tests/unit/test_kernels.py",),
      "cubic spline normalisation 1 % off"),
    M("kernel-wendland-norm", "methods/sph/kernels.py",
      "return 7.0 / (4.0 * math.pi * h * h) * t * t * t * t * (1.0 + 2.0 * q)",
      "return 7.07 / (4.0 * math.pi * h * h) * t * t * t * t * (1.0 + 2.0 * q)",
      ("tests/unit/test_kernels.py",), "Wendland C2 normalisation 1 % off"),
    M("kernel-f-blend", "methods/sph/kernels.py",
      "+ (1.0 - inner) * (-0.75 * a * t * t / max(q, 1.0)))",
      "+ (1.01 - inner) * (-0.75 * a * t * t / max(q, 1.0)))",
      ("tests/unit/test_kernels.py",), "branch-free F: 1 % of the outer piece leaks inside q < 1"),
    M("csph-edge-momentum-sign", "methods/sph/csph_ops.py", "acc[0, i] = -tx", "acc[0, i] = tx",
      ("tests/accuracy/test_csph.py",), "csph: the standard momentum at truncated edges reversed"),
    M("neighbours-cell-range", "methods/sph/neighbours.py",
      "for ax in range(max(cx - 1, 0), min(cx + 2, ncx)):",
      "for ax in range(max(cx - 1, 0), min(cx + 1, ncx)):",
      ("tests/unit/test_neighbours.py",), "cell search misses the next column (off by one)"),
    M("layout-perturbation-amplitude", "methods/layouts.py",
      "off = rng.uniform(-delta * dx, delta * dx, size=(2, x.size))",
      "off = rng.uniform(-1.01 * delta * dx, 1.01 * delta * dx, size=(2, x.size))",
      ("tests/unit/test_layouts_and_fits.py",), "perturbation amplitude 1 % large"),
    M("fdtd-pressure-coefficient", "methods/fdtd/solver.py",
      "self.cp = med.rho0 * med.c0**2 * d.dt / d.dx",
      "self.cp = 1.01 * med.rho0 * med.c0**2 * d.dt / d.dx",
      ("tests/accuracy/test_fdtd.py",), "FDTD pressure coefficient 1 % off"),
    M("fdtd-stencil", "methods/fdtd/ops.py",
      "p[i, j] -= cp * (u[i + 1, j] - u[i, j] + v[i, j + 1] - v[i, j])",
      "p[i, j] -= cp * (u[i + 1, j] - u[i, j] + v[i, j + 1] - v[i, j - 1])",
      ("tests/accuracy/test_fdtd.py",), "divergence stencil off by one in y"),
    M("gaussian-alpha", "problems/gaussian.py", "alpha = math.log(2.0) / b**2",
      "alpha = 1.01 * math.log(2.0) / b**2", ("tests/accuracy/test_gaussian_exact.py",),
      "exact solution's alpha 1 % off"),
    M("plane-wave-wavenumber", "problems/plane_wave.py", "return self.omega / self.c0",
      "return 1.01 * self.omega / self.c0", ("tests/accuracy/test_plane_wave_exact.py",),
      "plane wave's k 1 % off"),
    M("geometry-disc", "problems/geometry.py",
      "return Projection(rho - self.radius,", "return Projection(rho - 1.01 * self.radius,",
      ("tests/unit/test_geometry.py",), "disc signed distance with a 1 % radius"),
    M("anova-column-ss", "harness/analysis/design.py",
      "return (k**2).sum(axis=1) / (N_RUNS // N_LEVELS) - cf",
      "return 1.01 * (k**2).sum(axis=1) / (N_RUNS // N_LEVELS) - cf",
      ("tests/unit/test_design.py",), "ANOVA column sums of squares 1 % off"),
    M("fits-slope", "harness/analysis/fits.py",
      "return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])",
      "return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0]) * 1.01",
      ("tests/unit/test_layouts_and_fits.py",), "observed-order fit 1 % off"),
    M("dispersion-leapfrog", "harness/analysis/dispersion.py",
      "omega = np.where(stable, 2.0 / disc.dt * np.arcsin(np.minimum(w / 2, 1.0)), np.nan)",
      "omega = np.where(stable, 2.02 / disc.dt * np.arcsin(np.minimum(w / 2, 1.0)), np.nan)",
      ("tests/unit/test_dispersion.py",), "leap-frog dispersion relation 1 % off"),
    M("domain-lattice", "problems/base.py",
      "ix = np.arange(np.ceil((self.xmin - eps) / dx), np.floor((self.xmax + eps) / dx) + 1)",
      "ix = np.arange(np.ceil((self.xmin - eps) / dx), np.floor((self.xmax + eps) / dx))",
      ("tests/accuracy/test_fdtd.py", "tests/unit"), "lattice misses its last column"),
    M("discretisation-cfl", "methods/base.py", "return c0 * self.dt / self.dx",
      "return 1.01 * c0 * self.dt / self.dx", ("tests/unit", "tests/accuracy/test_fdtd.py"),
      "Courant number 1 % off"),
)


def _pytest(copy: Path, targets: tuple[str, ...]) -> tuple[bool, str]:
    """Run pytest in ``copy`` on the copy's own code (the editable install's finder removed)."""
    code = ("import sys; sys.meta_path = [f for f in sys.meta_path if 'editable' not in "
            "type(f).__module__]; sys.path.insert(0, '.'); import pytest; "
            f"sys.exit(pytest.main(['-q', '-x', '-p', 'no:cacheprovider', *{list(targets)!r}]))")
    r = subprocess.run([sys.executable, "-c", code], cwd=copy, capture_output=True, text=True)
    failed = [ln.split(" ")[1] for ln in r.stdout.splitlines() if ln.startswith("FAILED ")]
    return r.returncode != 0, (failed[0] if failed else r.stdout.strip().splitlines()[-1:][0]
                               if r.stdout.strip() else r.stderr.strip()[-200:])


def run(mutants, out: Path) -> int:
    t0 = time.perf_counter()
    rows = []
    for m in mutants:
        with tempfile.TemporaryDirectory() as tmp:
            copy = Path(tmp) / "repo"
            shutil.copytree(ROOT, copy, ignore=shutil.ignore_patterns(".git", "results", "__pycache__",
                                                                    "*.egg-info", "build"))
            src = copy / m.file
            text = src.read_text()
            if text.count(m.old) != 1:
                rows.append((m, False, f"the line to mutate occurs {text.count(m.old)} times"))
                continue
            src.write_text(text.replace(m.old, m.new))
            t1 = time.perf_counter()
            caught, by = _pytest(copy, m.tests)
            rows.append((m, caught, by))
            print(f"{m.name}: {'caught' if caught else 'SURVIVED'} ({by}) "
                  f"{time.perf_counter() - t1:.0f} s", flush=True)
    minutes = (time.perf_counter() - t0) / 60
    lines = ["# Mutation check", "", f"`python -m tests.mutants`: {len(rows)} mutants, "
             f"{sum(c for _, c, _ in rows)} caught, {minutes:.0f} min on this machine "
             "(each mutant runs in a fresh copy, recompiling its numba kernels).", "",
             "| mutant | file | change | tests run | caught by |", "|---|---|---|---|---|"]
    for m, caught, by in rows:
        lines.append(f"| {m.name} | `{m.file}` | {m.what} | {', '.join(m.tests)} | "
                     f"{by if caught else '**survived**: ' + by} |")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return 0 if all(c for _, c, _ in rows) else 1


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.mutants", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", help="comma-separated mutant names")
    ap.add_argument("--out", default=str(ROOT / "results" / "quality" / "mutants.md"))
    args = ap.parse_args(argv)
    chosen = [m for m in MUTANTS if not args.only or m.name in args.only.split(",")]
    return run(chosen, Path(args.out))


if __name__ == "__main__":
    sys.exit(main())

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
      ("tests/perf/test_bench.py::test_small_run", "tests/accuracy/test_sph.py"),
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
    M("csph-edge-momentum-sign", "methods/sph/csph_ops.py",
      "acc[0, i] = -tx\n            acc[1, i] = -ty\n\n",
      "acc[0, i] = tx\n            acc[1, i] = -ty\n\n",
      ("tests/accuracy/test_csph.py::test_long_run_energy_bounded",),
      "csph: the standard momentum at truncated edges reversed"),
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
    M("fdtd4-wide-weight", "methods/fdtd/ops4.py", "C24 = 1.0 / 24.0", "C24 = 1.01 / 24.0",
      ("tests/accuracy/test_fdtd_order4.py::test_symbol_predicts_the_gaussian_error",),
      "(2,4): the wide stencil's weight 1/24 1 % off"),
    M("fdtd4-time-correction", "methods/fdtd/ops4.py",
      "pressure4(ph, p, tu, tv, cp, cx, cy, 1.0 / 12.0)",
      "pressure4(ph, p, tu, tv, cp, cx, cy, 1.01 / 12.0)",
      ("tests/accuracy/test_fdtd_order4.py::test_symbol_predicts_the_gaussian_error",),
      "(2,4) dablain: the dt^2/12 correction 1 % off"),
    M("fdtd4-limit", "methods/fdtd/solver.py",
      'K_MAX_DX = {2: 2.0 * math.sqrt(2.0), 4: 7.0 * math.sqrt(2.0) / 3.0}',
      'K_MAX_DX = {2: 2.0 * math.sqrt(2.0), 4: 7.07 * math.sqrt(2.0) / 3.0}',
      ("tests/accuracy/test_fdtd_order4.py::test_documented_limits_are_the_symbols_and_refused_beyond",),
      "(2,4): the Courant limit 1 % low"),
    M("rbffd-stage-gradient", "methods/rbffd/ops.py", "gx += wx[i, s] * pj",
      "gx += 1.01 * wx[i, s] * pj",
      ("tests/accuracy/test_rbffd.py::test_dispersion_analysis_predicts_a_standing_mode_to_round_off",),
      "rbffd: the stage's dp/dx 1 % off"),
    M("rbffd-bulk-modulus", "methods/rbffd/solver.py",
      "K, ir = med.rho0 * med.c0**2, 1.0 / med.rho0",
      "K, ir = 1.01 * med.rho0 * med.c0**2, 1.0 / med.rho0",
      ("tests/accuracy/test_rbffd.py::test_dispersion_analysis_predicts_a_standing_mode_to_round_off",),
      "rbffd: rho0 c0^2 in dp/dt 1 % off"),
    M("rbffd-dx-weights", "methods/rbffd/weights_ops.py", "b[o, n + 1] = 1.0",
      "b[o, n + 1] = 1.01",
      ("tests/accuracy/test_rbffd.py::test_derivatives_of_every_monomial_exact",),
      "rbffd: d/dx weights' polynomial right-hand side 1 % off"),
    M("rbffd-lapk-monomials", "methods/rbffd/weights.py",
      "out[row] = math.comb(k, a // 2) * math.factorial(a) * math.factorial(b)",
      "out[row] = 1.01 * math.comb(k, a // 2) * math.factorial(a) * math.factorial(b)",
      ("tests/accuracy/test_rbffd.py::test_hyperviscosity_weights_apply_lap3_exactly_to_polynomials",),
      "rbffd: Lap^k of the monomials (hyperviscosity weights) 1 % off"),
    M("rbffd-folded-ghost", "methods/rbffd/closure.py",
      "fx = np.delete(a_x, 1, axis=1) + a_x[:, 1:2] * e",
      "fx = np.delete(a_x, 1, axis=1) + 1.01 * a_x[:, 1:2] * e",
      ("tests/accuracy/test_rbffd_walls.py::test_folded_gradient_is_exact_for_a_field_with_zero_normal_derivative",),
      "rbffd: the pressure ghost's weight in the wall nodes' d/dx 1 % off"),
    M("rbffd-wall-nodes-off-the-wall", "methods/rbffd/layouts.py",
      "walls = [_layers(ob.shape, domain, dx, np.zeros(1), i)",
      "walls = [_layers(ob.shape, domain, dx, np.full(1, 0.01 * dx), i)",
      ("tests/accuracy/test_rbffd_walls.py::test_nodes_on_the_wall_half_a_spacing_apart",),
      "rbffd: the wall nodes 1 % of dx off the wall"),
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
      "omega = np.where(stable, 2.0 / disc.dt * np.arcsin(np.sqrt(np.clip(W, 0.0, 4.0)) / 2),",
      "omega = np.where(stable, 2.02 / disc.dt * np.arcsin(np.sqrt(np.clip(W, 0.0, 4.0)) / 2),",
      ("tests/unit/test_dispersion.py",), "leap-frog dispersion relation 1 % off"),
    M("domain-lattice", "problems/base.py",
      "ix = np.arange(np.ceil((self.xmin - eps) / dx), np.floor((self.xmax + eps) / dx) + 1)",
      "ix = np.arange(np.ceil((self.xmin - eps) / dx), np.floor((self.xmax + eps) / dx))",
      ("tests/accuracy/test_fdtd.py", "tests/unit"), "lattice misses its last column"),
    M("discretisation-cfl", "methods/base.py", "return c0 * self.dt / self.dx",
      "return 1.01 * c0 * self.dt / self.dx", ("tests/accuracy/test_fdtd.py", "tests/unit"),
      "Courant number 1 % off"),
    M("fdtd-cutcell-quadrature-weight", "methods/fdtd/cutcell.py",
      "w = (0.5 * (hi - lo))[:, :, None] * weights",
      "w = (0.505 * (hi - lo))[:, :, None] * weights",
      ("tests/accuracy/test_fdtd_walls.py::test_half_plane_fractions_are_exact",),
      "cut-cell fluid fraction: Gauss weights 1 % large"),
    M("fdtd-cutcell-small-cell-bound", "methods/fdtd/cutcell.py",
      "bound = np.where(w.fluid, 0.25 * s, 0.0)", "bound = np.where(w.fluid, 0.2525 * s, 0.0)",
      ("tests/accuracy/test_fdtd_walls.py::test_small_cell_rule_keeps_the_bound",),
      "small-cell rule's bound (sum A)/4 1 % high"),
    M("fdtd-media-cell-modulus", "methods/fdtd/media.py",
      "inv_k = inv_k + share / (r.medium.rho0 * r.medium.c0**2)",
      "inv_k = inv_k + 1.01 * share / (r.medium.rho0 * r.medium.c0**2)",
      ("tests/accuracy/test_media.py::test_fdtd_face_density_and_cell_modulus_are_the_averages_over_the_square",),
      "harmonic cell modulus: the region's compliance 1 % off"),
    M("fdtd-media-face-density", "methods/fdtd/media.py",
      "rho = rho + share * r.medium.rho0", "rho = rho + 1.01 * share * r.medium.rho0",
      (("tests/accuracy/test_media.py::"
        "test_fdtd_face_density_and_cell_modulus_are_the_averages_over_the_square"),),
      "region's density in the arithmetic face average 1 % off"),
    M("sph-walls-half-plane-row", "methods/sph/walls.py",
      "rows.append([wall_ops.HALF_PLANE, *s.point, *s.normal])",
      "rows.append([wall_ops.HALF_PLANE, 1.01 * s.point[0], s.point[1], *s.normal])",
      (("tests/accuracy/test_sph_walls.py::test_mirror_wall_equals_the_symmetric_free_run"
        "[25.5-sph-None]"),), "the kernels' half-plane wall 1 % farther out (ghost positions)"),
    M("sph-wall-mirror-velocity", "methods/sph/wall_ops.py", "u[g] = u[s] - 2.0 * un * nx",
      "u[g] = u[s] - 2.02 * un * nx",
      (("tests/accuracy/test_sph_walls.py::test_mirror_wall_equals_the_symmetric_free_run"
        "[25.5-sph-None]"),), "ghost's reflected normal velocity 1 % off"),
    M("sph-fitted-layer-depths", "methods/sph/wall_layouts.py",
      "depths = (np.arange(n_layers) + 0.5) * dx", "depths = (np.arange(n_layers) + 0.505) * dx",
      (("tests/accuracy/test_sph_walls.py::test_layouts_keep_the_fluid_out_of_the_solid"
        "[dummy-fitted-0.0]"),), "body-fitted layers 1 % of dx off (k + 1/2) dx"),
    M("sph-media-c2", "methods/sph/media.py", "self.c2 = self.c0**2",
      "self.c2 = 1.01 * self.c0**2",
      ("tests/accuracy/test_media.py::test_perturbed_particles_stay_in_their_medium",),
      "per-particle c0^2 1 % off"),
    M("sph-media-nd-continuity-swap", "methods/sph/ops.py",
      "dens[j] = mass[j] if form_rho else rho0[j] * vol[j]",
      "dens[j] = rho0[j] * vol[j] if form_rho else mass[j]",
      (("tests/accuracy/test_continuity_forms.py::"
        "test_sph_media_continuity_forms_differ_by_the_density_factor[number-density]"),),
      "number-density continuity: rho and rho0 forms swapped"),
    M("csph-continuity-form-swap", "methods/sph/csph_ops.py",
      "out[i] = -((pm[i, 0] + ri) if form_rho else pm[i, 0]) * div",
      "out[i] = -(pm[i, 0] if form_rho else (pm[i, 0] + ri)) * div",
      (("tests/accuracy/test_continuity_forms.py::"
        "test_csph_continuity_forms_differ_by_the_density_factor[divergence]"),),
      "csph continuity_rate: rho and rho0 forms swapped"),
    M("csph-adjoint-continuity-form-swap", "methods/sph/csph_ops.py",
      "out[i] = -((pm[i, 0] + rho[i]) if form_rho else pm[i, 0]) * s",
      "out[i] = -(pm[i, 0] if form_rho else (pm[i, 0] + rho[i])) * s",
      (("tests/accuracy/test_continuity_forms.py::"
        "test_csph_continuity_forms_differ_by_the_density_factor[gradient]"),),
      "csph continuity_adjoint: rho and rho0 forms swapped"),
    M("sph-probe-constant", "methods/sph/probe.py",
      "c = np.linalg.solve(M, np.array([1.0, 0.0, 0.0]))",
      "c = np.linalg.solve(M, np.array([1.01, 0.0, 0.0]))",
      ("tests/accuracy/test_probes.py::test_kernel_probe_is_exact_for_linear_fields",),
      "kernel probe reproduces constants 1 % high"),
    M("wall-image-centre", "problems/wall.py", "return 2 * self.d * nx, 2 * self.d * ny",
      "return 2.02 * self.d * nx, 2.02 * self.d * ny",
      ("tests/accuracy/test_wall_exact.py::test_normal_velocity_vanishes_on_the_wall",),
      "image source 1 % beyond 2 d n"),
    M("interface-transmission", "problems/interface.py",
      "return 2.0 * self.Z2 * ci / (self.Z2 * ci + self.Z1 * ct)",
      "return 2.02 * self.Z2 * ci / (self.Z2 * ci + self.Z1 * ct)",
      ("tests/accuracy/test_interface_exact.py::test_pulse_shapes_after_the_crossing",),
      "transmission coefficient T 1 % off"),
    M("cylinder-velocity-scale", "problems/cylinder.py",
      "z = self.rho0 * self.c0 * (1.0 if t >= 0 else -1.0)",
      "z = 1.01 * self.rho0 * self.c0 * (1.0 if t >= 0 else -1.0)",
      (("tests/accuracy/test_cylinder_problem.py::"
        "test_exact_is_the_nondimensional_solution_scaled"),),
      "velocity scale rho0 c0 of the exact solution 1 % off"),
    M("cylinder-exact-j-moments", "problems/cylinder_exact.py",
      "GJ = np.exp(-omega**2 / (4 * alpha))[:, None] * Jd / (2 * alpha)",
      "GJ = np.exp(-omega**2 / (4 * alpha))[:, None] * Jd / (2.02 * alpha)",
      ("tests/accuracy/test_cylinder_exact.py::test_initial_pulse_is_reproduced",),
      "closed-form J part of the data moments [E41] 1 % off"),
    M("cylinder-kernels-radial-velocity", "problems/cylinder_kernels.py",
      "out[i, k, 4] += b * w * ps[k, 1]", "out[i, k, 4] += 1.01 * b * w * ps[k, 1]",
      ("tests/accuracy/test_cylinder_exact.py::test_pde_residuals",),
      "per-mode S_k' (the radial velocity) 1 % off"),
    M("fluid-cylinder-velocity-scale", "problems/fluid_cylinder.py",
      "z = self.rho0 * self.c0 * sign", "z = 1.01 * self.rho0 * self.c0 * sign",
      ("tests/accuracy/test_fluid_cylinder_exact.py::test_problem_exact_is_the_nondimensional_solution_scaled",),
      "fluid cylinder: the velocity scale rho0 c0 1 % off"),
    M("fluid-cylinder-time", "problems/fluid_cylinder.py", "tau = self.c0 * abs(float(t))",
      "tau = 1.01 * self.c0 * abs(float(t))",
      ("tests/accuracy/test_fluid_cylinder_exact.py::test_problem_wrapper",),
      "exact() at c0 t 1 % late"),
    M("fluid-cylinder-exact-impedance", "problems/fluid_cylinder_exact.py",
      'Z = c if variant == "dpdr" else rho * c', 'Z = c if variant == "dpdr" else 1.01 * rho * c',
      ("tests/accuracy/test_fluid_cylinder_exact.py::test_interface_conditions[default]",),
      "impedance ratio of the matching [E55] 1 % off"),
    M("fluid-cylinder-kernels-inner-derivative", "problems/fluid_cylinder_kernels.py",
      "dpsi = q * t * (lead - bk * z * S[k + 1] / (2.0 * (k + 1)))",
      "dpsi = q * t * (lead - bk * z * S[k + 1] / (2.02 * (k + 1)))",
      ("tests/accuracy/test_fluid_cylinder_exact.py::test_interface_conditions[default]",),
      "inner mode's dpsi/dr: the J_{k+1} term 1 % off"),
    M("captures-interface-sides", "harness/study/captures.py",
      "for side in (~two & left, two):", "for side in (two, ~two & left):",
      (("tests/accuracy/test_media.py::"
        "test_fdtd_reflection_and_transmission_within_one_percent_at_dx_006"),),
      "interface capture: medium-1 and medium-2 rows swapped"),
    M("candidate-norms-l2n", "harness/analysis/candidate_norms.py",
      '"eps_pre_l2n": eps / math.sqrt(n),', '"eps_pre_l2n": eps / (1.01 * math.sqrt(n)),',
      (("tests/integration/test_published.py::"
        "test_gaussian_domain_norm_is_eps_pre_and_l2n_divides_by_sqrt_n"),),
      "eps_pre_l2n 1 % off"),
    M("anova-table-significance", "harness/analysis/anova_table.py",
      'return df.loc[df["p_value"] < alpha, "source"].tolist()',
      'return df.loc[df["p_value"] >= alpha, "source"].tolist()',
      ("tests/integration/test_reliability.py::test_anova_on_the_fixture_and_on_bad_files",),
      "significance test reversed (p >= alpha)"),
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

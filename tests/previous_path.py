"""Fields of short runs of the particle solvers, saved once from a previous code path.

A speed change that keeps the arithmetic must reproduce them to round-off: the test
``tests/accuracy/test_previous_path.py`` reruns these cases and compares. The file
``tests/fixtures/previous_path_fields.npz`` was written by::

    python -m tests.previous_path --write tests/fixtures/previous_path_fields.npz

at the commit named in ``tests/fixtures/README.md`` (before the SPH speed work).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from methods import get_method, resolve_discretisation
from problems import GaussianPulse, PlaneWave

STEPS = 40
#: (name, method, problem, discretisation arguments): both layouts, every csph form, and the
#: plane wave's driven and copied particles
CASES = [
    ("sph_regular", "sph", "gaussian", {}),
    ("sph_perturbed", "sph", "gaussian", {"layout": "perturbed", "delta": 0.1, "seed": 3}),
    ("sph_rho0", "sph", "gaussian", {"continuity": "rho0", "layout": "perturbed", "delta": 0.05}),
    ("sph_wendland", "sph", "gaussian", {"kernel": "wendland", "layout": "perturbed", "delta": 0.1}),
    ("csph_consistent", "csph", "gaussian", {"layout": "perturbed", "delta": 0.1}),
    ("csph_gradient", "csph", "gaussian", {"correction": "gradient", "layout": "perturbed",
                                           "delta": 0.1}),
    ("csph_divergence", "csph", "gaussian", {"correction": "divergence", "layout": "perturbed",
                                             "delta": 0.1}),
    ("sph_plane_wave", "sph", "plane_wave", {"layout": "perturbed", "delta": 0.05}),
    ("csph_plane_wave", "csph", "plane_wave", {}),
]


def run(method: str, problem: str, args: dict) -> dict[str, np.ndarray]:
    """The case's fields after :data:`STEPS` steps (a small Gaussian: 41 x 41 particles)."""
    if problem == "gaussian":
        pb, disc = GaussianPulse(half_width=2.0), dict(dx=0.1, cfl=0.2)
    else:
        pb, disc = PlaneWave(), dict(dx=0.05, h=0.10, cfl=0.35)
    m = get_method(method)(pb, resolve_discretisation(pb, **disc, **args))
    f = m.advance_to(STEPS * m.disc.dt)
    return {"p": f.p.values, "u": f.u.values, "v": f.v.values}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--write", type=Path, required=True)
    a = ap.parse_args(argv)
    out = {f"{name}.{k}": v for name, meth, pb, args in CASES
           for k, v in run(meth, pb, args).items()}
    np.savez_compressed(a.write, **out)
    print(f"wrote {a.write}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The speed work keeps the arithmetic: short runs reproduce the previous code path's fields.

The fixture was written before the SPH speed work (``tests/previous_path.py``; provenance in
``tests/fixtures/README.md``). The kernels now evaluate each pair's kernel once per step,
branch-free and vectorised, with the same floating-point operations in the same order, so the
fields agree to round-off; 1e-12 relative to the field's largest value leaves room for a
compiler that contracts differently, and is far below any 1 % bug (or a wrong kernel piece).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.previous_path import CASES, run

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "previous_path_fields.npz"
RTOL = 1e-12


@pytest.fixture(scope="module")
def previous():
    return np.load(FIXTURE)


@pytest.mark.parametrize("name, method, problem, args", CASES, ids=[c[0] for c in CASES])
def test_fields_match_the_previous_path(previous, name, method, problem, args):
    now = run(method, problem, args)
    for k, v in now.items():
        ref = previous[f"{name}.{k}"]
        assert v.shape == ref.shape
        scale = np.max(np.abs(ref))
        assert scale > 0, f"{name}.{k}: the fixture field is zero, the check would be empty"
        err = np.max(np.abs(v - ref)) / scale
        assert err <= RTOL, f"{name}.{k}: relative difference {err:.2e} > {RTOL:g}"

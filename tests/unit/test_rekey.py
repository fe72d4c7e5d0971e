"""The re-key migration's comparison: exact by default, within N ulps when asked."""
from __future__ import annotations

import math

import numpy as np

from harness.study.rekey import _same_array, compare_rows, ulps_apart


def test_ulps_apart_counts_units_in_the_last_place():
    a = 0.1
    assert ulps_apart(a, a) == 0 and ulps_apart(math.nan, math.nan) == 0
    assert ulps_apart(a, math.nextafter(a, 1.0)) == 1
    b = math.nextafter(math.nextafter(a, 0.0), 0.0)
    assert ulps_apart(a, b) == 2 and ulps_apart(b, a) == 2
    assert ulps_apart(1.0, math.nan) == math.inf and ulps_apart(1.0, math.inf) == math.inf


def test_compare_rows_exact_unless_told_otherwise():
    a = 0.010712733113296284
    near = math.nextafter(math.nextafter(a, 1.0), 1.0)
    stored = [{"eps_pre": a, "n_points": 10, "wall_s": 1.0, "status": "done"}]
    fresh = [{"eps_pre": near, "n_points": 10, "wall_s": 9.0, "status": "done"}]
    assert len(compare_rows(stored, fresh)) == 1          # exact: 2 ulps is a difference
    assert compare_rows(stored, fresh, ulps=2) == []      # timings never compared
    assert len(compare_rows(stored, fresh, ulps=1)) == 1
    assert len(compare_rows(stored, [{**fresh[0], "n_points": 11}], ulps=2)) == 1
    assert len(compare_rows(stored, [{**fresh[0], "eps_pre": a * (1 + 1e-12)}], ulps=64)) == 1


def test_arrays_within_ulps_and_nan_as_equal():
    x = np.array([1.0, np.nan, 3.0], dtype=np.float32)
    y = x.copy()
    y[0] = np.nextafter(np.float32(1.0), np.float32(2.0))
    assert not _same_array(x, y) and _same_array(x, y, ulps=1)
    assert not _same_array(x, x[:2]) and _same_array(np.arange(3), np.arange(3))

"""CSR neighbour list [E11] equals a brute-force all-pair search."""
import numpy as np
from hypothesis import given, settings, strategies as st

from methods.sph.neighbours import NeighbourList, build_csr


def brute(x, y, radius):
    d2 = (x[:, None] - x[None, :])**2 + (y[:, None] - y[None, :])**2
    np.fill_diagonal(d2, np.inf)
    return [set(np.flatnonzero(row < radius**2)) for row in d2]


def as_sets(offsets, nbrs):
    return [set(nbrs[offsets[i]:offsets[i + 1]]) for i in range(offsets.size - 1)]


@settings(derandomize=True, max_examples=40, deadline=None)
@given(n=st.integers(1, 400), seed=st.integers(0, 2**32 - 1), h=st.floats(0.01, 0.3),
       skin=st.floats(0.0, 0.1), spread=st.floats(0.05, 3.0))
def test_matches_brute_force(n, seed, h, skin, spread):
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-spread, spread, (2, n))
    nl = NeighbourList(x, y, 2 * h, skin)
    got = as_sets(nl.offsets, nl.nbrs)
    assert got == brute(x, y, 2 * h + skin)
    assert all(len(s) == nl.offsets[i + 1] - nl.offsets[i] for i, s in enumerate(got))  # no repeats
    # move the particles: rebuilt exactly when someone moved more than skin/2, and then exact
    step = rng.uniform(-1, 1, (2, n)) * (skin + 0.01)
    x2, y2 = x + step[0], y + step[1]
    moved = np.max(np.hypot(*step))
    rebuilt = nl.update(x2, y2)
    assert rebuilt == (moved > skin / 2)
    # a valid list (rebuilt or not) contains every pair within the cutoff
    got = as_sets(nl.offsets, nl.nbrs)
    want = brute(x2, y2, 2 * h)
    assert all(w <= g for w, g in zip(want, got))
    if rebuilt:
        assert got == brute(x2, y2, 2 * h + skin)


def test_regular_lattice_counts():
    dx, h = 0.1, 0.144
    i = np.arange(-20, 21) * dx
    X, Y = np.meshgrid(i, i, indexing="ij")
    off, _ = build_csr(X.ravel(), Y.ravel(), 2 * h)
    centre = (X.ravel() == 0) & (Y.ravel() == 0)
    k = np.flatnonzero(centre)[0]
    # lattice points with 0 < |n| < 2.88: 8 + 4*... counted by hand: 24
    assert off[k + 1] - off[k] == 24

"""Rigid walls of any shape for ``rbffd`` by wall nodes and pressure ghosts [E72].

Nodes on the wall carry p and u. Each wall node w has one ghost inside the solid, at
``x_w - dx n_w`` (n the unit normal into the fluid), which carries a pressure only: the
normal derivative of p, collocated at w with w's own stencil (w, its ghost and its nearest
nodes), is set to 0, and that equation gives the ghost's pressure as a combination of the
stencil's nodes, folded into w's pressure gradient once, when the weights are built, so
the stepping sees only real nodes. That gradient uses the very stencil of the Neumann
condition, so its normal component vanishes and ``u . n`` stays 0 at the wall without being
imposed. Every other stencil (gradients off the wall, divergences, the hyperviscosity) uses
the real nodes only: beside the wall they are one-sided (docs/rbffd.md, [E72], says why the
ghosts are not folded into them too).

The folded gradient is stored as a correction to the shared stencil's weights, in CSR over
the wall nodes (:func:`pressure_ghost_correction`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .weights import stencil_weights


@dataclass(frozen=True)
class GradientCorrection:
    """``grad p`` at node i = the shared stencil's sum + ``sum_e (cx[e], cy[e]) p[col[e]]``
    over ``ptr[i] <= e < ptr[i + 1]``; ``rows``: the nodes with a correction."""

    ptr: np.ndarray
    col: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    rows: np.ndarray

    @staticmethod
    def none(n_nodes: int) -> GradientCorrection:
        z = np.zeros(0)
        return GradientCorrection(np.zeros(n_nodes + 1, np.int64), np.zeros(0, np.uint32), z, z,
                                  np.zeros(0, np.int64))


def gradient_stencils(X: np.ndarray, Y: np.ndarray, st: np.ndarray, wall: np.ndarray,
                      normal: np.ndarray, dx: float
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nodes with the pressure ghosts appended (``x_w - dx n_w``, after the M = X.size
    nodes and images) and the wall nodes' gradient stencils (W, n) into them: the wall node,
    its own ghost and its shared stencil's nearest n - 2 others (column 0 stays the centre)."""
    n = st.shape[1]
    M = X.size
    XX = np.concatenate([X, X[wall] - dx * normal[:, 0]])
    YY = np.concatenate([Y, Y[wall] - dx * normal[:, 1]])
    sw = np.column_stack([st[wall, :1], M + np.arange(wall.size), st[wall, 1:n - 1]])
    return XX, YY, sw


def pressure_ghost_correction(X: np.ndarray, Y: np.ndarray, n_real: int, src: np.ndarray,
                              st: np.ndarray, wx: np.ndarray, wy: np.ndarray,
                              wall: np.ndarray, normal: np.ndarray, dx: float, degree: int,
                              phs: int) -> tuple[GradientCorrection, np.ndarray]:
    """The wall nodes' folded pressure gradient, as a correction to their shared stencils'
    weights, and the ghosts' positions (W, 2).

    ``X, Y``: the real nodes (the first ``n_real``) and their mirror images (source nodes
    ``src``: p is even across a mirror, so an image's pressure is its source's); ``st`` (N, n)
    the shared stencils into X, Y with their ``d/dx``, ``d/dy`` weights ``wx``, ``wy``;
    ``wall`` the wall nodes and ``normal`` (W, 2) their unit normals into the fluid."""
    N, n = st.shape
    M = X.size
    XX, YY, sw = gradient_stencils(X, Y, st, wall, normal, dx)
    a_x, a_y = stencil_weights(XX, YY, sw, dx, degree, phs, ("x", "y"))
    # D_n p = sum_j d_j p_j + d_g p_g = 0 gives the ghost's p_g = sum_j e_j p_j
    d = normal[:, :1] * a_x + normal[:, 1:] * a_y
    e = -np.delete(d, 1, axis=1) / d[:, 1:2]
    cols = np.delete(sw, 1, axis=1)
    cols = np.where(cols < n_real, cols, src[np.clip(cols - n_real, 0, None)])
    fx = np.delete(a_x, 1, axis=1) + a_x[:, 1:2] * e  # the ghost folded in
    fy = np.delete(a_y, 1, axis=1) + a_y[:, 1:2] * e
    # less the shared stencil's own weights (its images' pressure is their sources')
    base = st[wall]
    base = np.where(base < n_real, base, src[np.clip(base - n_real, 0, None)])
    r = np.repeat(wall, cols.shape[1] + base.shape[1])
    c = np.concatenate([cols, base], axis=1).ravel()
    Cx = sp.csr_matrix((np.concatenate([fx, -wx[wall]], axis=1).ravel(), (r, c)),
                       shape=(N, n_real))
    Cy = sp.csr_matrix((np.concatenate([fy, -wy[wall]], axis=1).ravel(), (r, c)),
                       shape=(N, n_real))
    Cx.sort_indices()
    Cy.sort_indices()
    if not (np.array_equal(Cx.indptr, Cy.indptr) and np.array_equal(Cx.indices, Cy.indices)):
        raise AssertionError("the two corrections' patterns differ")
    corr = GradientCorrection(Cx.indptr.astype(np.int64), Cx.indices.astype(np.uint32),
                              Cx.data.copy(), Cy.data.copy(), np.sort(wall))
    return corr, np.column_stack([XX[M:], YY[M:]])

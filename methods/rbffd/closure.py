"""Rigid walls of any shape for ``rbffd`` by wall nodes and pressure ghosts [E72].

Nodes on the wall carry p and u. Each wall node w has one ghost inside the solid, at
``x_w - dx n_w`` (n the unit normal into the fluid), which carries a pressure only: the
normal derivative of p, collocated at w with w's own stencil (w, its ghost and its nearest
nodes), is set to 0, and that equation gives the ghost's pressure as a combination of the
stencil's nodes. Every pressure-gradient stencil that reaches a ghost is folded with it, once,
when the weights are built, so the stepping sees only real nodes. The wall node's gradient
uses the very stencil of its Neumann condition, so its normal component vanishes and
``u . n`` stays 0 at the wall without being imposed. Divergences and the hyperviscosity use
the real nodes only (a ghost has no velocity): near the wall their stencils are one-sided.

The folded gradient is stored as a correction to the shared stencil's weights, in CSR over
the few nodes it touches (:func:`pressure_ghost_correction`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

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
    nodes and images) and the pressure-gradient stencils (N, n) into them: the nearest n
    with the ghosts among the candidates, and for a wall node its own ghost with its shared
    stencil's nearest n - 2 others (column 0 stays the centre), so that its Neumann condition
    holds one ghost only."""
    N, n = st.shape
    M = X.size
    XX = np.concatenate([X, X[wall] - dx * normal[:, 0]])
    YY = np.concatenate([Y, Y[wall] - dx * normal[:, 1]])
    _, sp_ = cKDTree(np.column_stack([XX, YY])).query(np.column_stack([X[:N], Y[:N]]), k=n)
    sp_ = sp_.astype(np.int64)
    sp_[wall] = np.column_stack([st[wall, :1], M + np.arange(wall.size), st[wall, 1:n - 1]])
    return XX, YY, sp_


def pressure_ghost_correction(X: np.ndarray, Y: np.ndarray, n_real: int, src: np.ndarray,
                              st: np.ndarray, wx: np.ndarray, wy: np.ndarray,
                              wall: np.ndarray, normal: np.ndarray, dx: float, degree: int,
                              phs: int) -> tuple[GradientCorrection, np.ndarray]:
    """The folded pressure gradient's correction and the ghosts' positions (W, 2).

    ``X, Y``: the real nodes (the first ``n_real``) and their mirror images (source nodes
    ``src``: p is even across a mirror, so an image's pressure is its source's); ``st`` (N, n)
    the shared stencils into X, Y with their ``d/dx``, ``d/dy`` weights ``wx``, ``wy``;
    ``wall`` the wall nodes and ``normal`` (W, 2) their unit normals into the fluid."""
    N, n = st.shape
    M = X.size
    XX, YY, sp_ = gradient_stencils(X, Y, st, wall, normal, dx)
    G = np.column_stack([XX[M:], YY[M:]])
    rows = np.flatnonzero((sp_ >= M).any(axis=1))
    a_x, a_y = stencil_weights(XX, YY, sp_[rows], dx, degree, phs, ("x", "y"))
    pos = np.full(N, -1)
    pos[rows] = np.arange(rows.size)
    # the ghost of wall node k: p_g = sum_j e_kj p_j over its stencil's other columns
    kw = pos[wall]
    d = normal[:, :1] * a_x[kw] + normal[:, 1:] * a_y[kw]
    e_val = -np.delete(d, 1, axis=1) / d[:, 1:2]
    e_col = np.delete(sp_[wall], 1, axis=1)

    def source(c: np.ndarray) -> np.ndarray:
        return np.where(c < n_real, c, src[np.clip(c - n_real, 0, None)])

    if (e_col >= M).any():
        raise AssertionError("a wall node's Neumann stencil holds another wall node's ghost")
    e_col = source(e_col)
    cols = sp_[rows]
    ghost = cols >= M
    rr = np.broadcast_to(rows[:, None], cols.shape)
    gi, gs = np.nonzero(ghost)  # (stencil row, column) of each ghost entry
    k = cols[gi, gs] - M
    m = e_col.shape[1]
    r_list = [rr[~ghost], np.repeat(rows[gi], m)]
    c_list = [source(cols[~ghost]), e_col[k].ravel()]
    vx = [a_x[~ghost], (a_x[gi, gs][:, None] * e_val[k]).ravel()]
    vy = [a_y[~ghost], (a_y[gi, gs][:, None] * e_val[k]).ravel()]
    # less the shared stencil's own weights at those rows
    base = st[rows]
    r_list.append(np.broadcast_to(rows[:, None], base.shape).ravel())
    c_list.append(source(base).ravel())
    vx.append(-wx[rows].ravel())
    vy.append(-wy[rows].ravel())
    r, c = np.concatenate(r_list), np.concatenate(c_list)
    Cx = sp.csr_matrix((np.concatenate(vx), (r, c)), shape=(N, n_real))
    Cy = sp.csr_matrix((np.concatenate(vy), (r, c)), shape=(N, n_real))
    Cx.sort_indices()
    Cy.sort_indices()
    if not (np.array_equal(Cx.indptr, Cy.indptr) and np.array_equal(Cx.indices, Cy.indices)):
        raise AssertionError("the two corrections' patterns differ")
    corr = GradientCorrection(Cx.indptr.astype(np.int64), Cx.indices.astype(np.uint32),
                              Cx.data.copy(), Cy.data.copy(), rows)
    return corr, G

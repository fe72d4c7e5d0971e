"""Wall fractions of the Yee cells for rigid obstacles [E32]-[E34] (docs/wall-fdtd.md).

Set-up only (vectorised numpy, once per run); the time stepping is in :mod:`.ops`. Every
fraction is computed from the geometry's signed distance ``sd`` (positive in the fluid,
1-Lipschitz), so any :class:`problems.geometry.Shape` works:

- a face's open fraction ``A_f``: the fluid part of the face segment, from the roots of ``sd``
  along it (bisection in each of ``PIECES`` sub-segments, each assumed to hold at most one
  root: boundary features smaller than ``dx / PIECES`` are not resolved);
- a cell's fluid fraction ``V_c``: the integral over the cell of the open length of lines
  across it, by Gauss-Legendre quadrature on sub-intervals split where the boundary crosses
  the two sides the lines end on, so that the open length is smooth on each (linear for a
  straight boundary: the quadrature is then exact). The lines run along the axis closer to
  the boundary's normal at the cell centre, so they cross the boundary at 45 degrees or more
  and never touch it tangentially inside the cell (curvature radius >> dx), where the open
  length would have a square-root kink that Gauss quadrature integrates poorly.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from problems.geometry import Geometry

SignedDistance = Callable[[np.ndarray, np.ndarray], np.ndarray]

#: sub-segments per segment, each assumed to hold at most one boundary crossing
PIECES = 4
#: Gauss-Legendre points per quadrature sub-interval of a cell
GAUSS_POINTS = 8
#: bisection steps: a piece of length dx/4 shrinks below 2^-56 dx/4, under one ulp of dx
BISECTIONS = 56
#: fractions within this of 0 or 1 are set to 0 or 1: the computed fractions carry round-off
#: of ~1e-15 (coordinates ~10 m, dx >= 0.01 m); a 1e-12 sliver carries nothing
SNAP = 1e-12


@dataclass(frozen=True)
class WallFractions:
    """Fluid fractions of a Yee grid: ``V`` of the cells (nx, ny), ``Au`` of the x-faces
    (nx+1, ny), ``Av`` of the y-faces (nx, ny+1), each in [0, 1]; the outer faces are closed."""

    V: np.ndarray
    Au: np.ndarray
    Av: np.ndarray

    @property
    def fluid(self) -> np.ndarray:
        """Cells that take part in the scheme (V > 0)."""
        return self.V > 0

    @property
    def n_solid(self) -> int:
        return int(np.count_nonzero(self.V == 0))

    @property
    def n_cut(self) -> int:
        return int(np.count_nonzero((self.V > 0) & (self.V < 1)))


def _roots(sd: SignedDistance, ax, ay, bx, by, pieces: int = PIECES):
    """sd at the piece nodes (m, pieces+1) and the root parameter t in [0, 1] of each piece
    (m, pieces; NaN where sd keeps its sign) along the segments a -> b."""
    t = np.linspace(0.0, 1.0, pieces + 1)
    ex, ey = (bx - ax)[:, None], (by - ay)[:, None]
    f = sd(ax[:, None] + t * ex, ay[:, None] + t * ey)
    pos = f > 0
    change = pos[:, :-1] != pos[:, 1:]
    roots = np.full((ax.size, pieces), np.nan)
    m, k = np.nonzero(change)
    if m.size:
        # keep lo on the fluid side (sd > 0) and hi on the other
        lo = np.where(pos[m, k], t[k], t[k + 1])
        hi = np.where(pos[m, k], t[k + 1], t[k])
        sax, say, sex, sey = ax[m], ay[m], ex[m, 0], ey[m, 0]
        for _ in range(BISECTIONS):
            mid = 0.5 * (lo + hi)
            fluid = sd(sax + mid * sex, say + mid * sey) > 0
            lo = np.where(fluid, mid, lo)
            hi = np.where(fluid, hi, mid)
        roots[m, k] = 0.5 * (lo + hi)
    return f, roots


def _open_from_roots(f: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """Open (sd > 0) fraction of each segment from its node values and piece roots."""
    pieces = roots.shape[1]
    t = np.linspace(0.0, 1.0, pieces + 1)
    pos = f > 0
    both = pos[:, :-1] & pos[:, 1:]
    length = np.where(both, 1.0 / pieces, 0.0)
    cut = ~np.isnan(roots)
    r = np.where(cut, roots, 0.0)
    # a cut piece is open from its start to the root (fluid at the start) or from the root on
    length += np.where(cut & pos[:, :-1], r - t[:-1], 0.0)
    length += np.where(cut & pos[:, 1:], t[1:] - r, 0.0)
    return length.sum(axis=1)


def segment_open_fraction(sd: SignedDistance, ax, ay, bx, by) -> np.ndarray:
    """Fraction of each segment a -> b where ``sd > 0`` (vectorised over segments)."""
    ax, ay, bx, by = (np.asarray(a, dtype=float).ravel() for a in (ax, ay, bx, by))
    return _open_from_roots(*_roots(sd, ax, ay, bx, by))


def cell_fluid_fraction(sd: SignedDistance, x0, y0, h: float,
                        gauss_points: int = GAUSS_POINTS) -> np.ndarray:
    """Fraction of each square ``[x0, x0+h] x [y0, y0+h]`` where ``sd > 0``: Gauss quadrature in
    y of the open fraction of horizontal lines, split at the crossings of the vertical sides."""
    x0 = np.asarray(x0, dtype=float).ravel()
    y0 = np.asarray(y0, dtype=float).ravel()
    m = x0.size
    if m == 0:
        return np.zeros(0)
    _, left = _roots(sd, x0, y0, x0, y0 + h)
    _, right = _roots(sd, x0 + h, y0, x0 + h, y0 + h)
    brk = np.concatenate([np.zeros((m, 1)), np.ones((m, 1)), left, right], axis=1)
    brk = np.sort(np.where(np.isnan(brk), 1.0, brk), axis=1)  # absent roots: empty intervals
    lo, hi = brk[:, :-1], brk[:, 1:]
    nodes, weights = np.polynomial.legendre.leggauss(gauss_points)
    eta = (0.5 * (lo + hi))[:, :, None] + (0.5 * (hi - lo))[:, :, None] * nodes  # (m, k, g)
    w = (0.5 * (hi - lo))[:, :, None] * weights
    yy = y0[:, None, None] + eta * h
    xa = np.broadcast_to(x0[:, None, None], yy.shape)
    frac = segment_open_fraction(sd, xa, yy, xa + h, yy).reshape(yy.shape)
    return np.sum(w * frac, axis=(1, 2))


def _snap(a: np.ndarray) -> np.ndarray:
    return np.where(a < SNAP, 0.0, np.where(a > 1.0 - SNAP, 1.0, a))


def _close_outer_and_dead(V: np.ndarray, Au: np.ndarray, Av: np.ndarray) -> WallFractions:
    """Outer faces rigid; faces touching a cell without fluid closed; cells left with no open
    face dropped (an isolated pocket below the grid's resolution)."""
    Au[0, :] = Au[-1, :] = 0.0
    Av[:, 0] = Av[:, -1] = 0.0
    dead = V == 0
    Au[1:-1, :][dead[:-1, :] | dead[1:, :]] = 0.0
    Av[:, 1:-1][dead[:, :-1] | dead[:, 1:]] = 0.0
    s = Au[:-1, :] + Au[1:, :] + Av[:, :-1] + Av[:, 1:]
    V = np.where(s > 0, V, 0.0)
    return WallFractions(V=V, Au=Au, Av=Av)


def staircase_fractions(geometry: Geometry, xc: np.ndarray, yc: np.ndarray) -> WallFractions:
    """[E32]: a cell is fluid (V = 1) iff its centre is outside every obstacle, else removed
    (V = 0); a face is open (A = 1) iff both its cells are fluid."""
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    V = np.where(geometry.in_solid(X, Y), 0.0, 1.0)
    Au = np.ones((xc.size + 1, yc.size))
    Av = np.ones((xc.size, yc.size + 1))
    return _close_outer_and_dead(V, Au, Av)


def conformal_fractions(geometry: Geometry, xc: np.ndarray, yc: np.ndarray,
                        dx: float) -> WallFractions:
    """[E34]: cut-cell fractions from the signed distance. Only faces and cells within reach
    of the boundary (|sd| below half a face or half a diagonal at their centre; sd is
    1-Lipschitz) are cut; the others are wholly fluid or wholly solid."""
    sd = geometry.distance_to_solid
    h = 0.5 * dx
    margin = 1e-9 * dx  # round-off of sd at the centre must not hide a grazing boundary

    def faces(mx: np.ndarray, my: np.ndarray, along_y: bool) -> np.ndarray:
        s = sd(mx, my)
        a = np.where(s > 0, 1.0, 0.0)
        near = np.abs(s) < h + margin
        if np.any(near):
            fx, fy = mx[near], my[near]
            if along_y:
                a[near] = segment_open_fraction(sd, fx, fy - h, fx, fy + h)
            else:
                a[near] = segment_open_fraction(sd, fx - h, fy, fx + h, fy)
        return _snap(a)

    xf = np.concatenate([xc - h, [xc[-1] + h]])
    yf = np.concatenate([yc - h, [yc[-1] + h]])
    Au = faces(*np.meshgrid(xf, yc, indexing="ij"), along_y=True)
    Av = faces(*np.meshgrid(xc, yf, indexing="ij"), along_y=False)
    V = square_fractions(sd, *np.meshgrid(xc, yc, indexing="ij"), dx)
    return _close_outer_and_dead(V, Au, Av)


def square_fractions(sd: SignedDistance, X: np.ndarray, Y: np.ndarray, dx: float) -> np.ndarray:
    """Fraction of each square of side dx centred at (X, Y) where ``sd > 0``: 0 or 1 unless
    the boundary passes within half a diagonal of the centre, else the quadrature of
    :func:`cell_fluid_fraction` with lines along the axis closer to the boundary's normal."""
    h = 0.5 * dx
    margin = 1e-9 * dx  # round-off of sd at the centre must not hide a grazing boundary
    s = sd(X, Y)
    V = np.where(s > 0, 1.0, 0.0)
    near = np.abs(s) < math.sqrt(2.0) * h + margin
    if np.any(near):
        cx, cy = X[near], Y[near]
        # sd's gradient (the boundary normal) by central differences; exact for a line
        e = 1e-3 * dx
        gx = sd(cx + e, cy) - sd(cx - e, cy)
        gy = sd(cx, cy + e) - sd(cx, cy - e)
        horiz = np.abs(gx) >= np.abs(gy)  # boundary closer to vertical: horizontal lines
        vals = np.empty(cx.size)
        vals[horiz] = cell_fluid_fraction(sd, cx[horiz] - h, cy[horiz] - h, dx)
        # vertical lines: the same quadrature with the axes swapped
        vals[~horiz] = cell_fluid_fraction(lambda a, b: sd(b, a), cy[~horiz] - h,
                                           cx[~horiz] - h, dx)
        V[near] = vals
    return _snap(V)


def open_grid(nx: int, ny: int) -> WallFractions:
    """The fractions of a grid without obstacles: every cell whole, every inner face open."""
    return _close_outer_and_dead(np.ones((nx, ny)), np.ones((nx + 1, ny)), np.ones((nx, ny + 1)))


def _open_sum(Au: np.ndarray, Av: np.ndarray) -> np.ndarray:
    """Sum of each cell's four face fractions."""
    return Au[:-1, :] + Au[1:, :] + Av[:, :-1] + Av[:, 1:]


def _neighbour(a: np.ndarray, di: int, dj: int) -> np.ndarray:
    """``out[i, j] = a[i + di, j + dj]``, 0 outside the grid."""
    nx, ny = a.shape
    out = np.zeros_like(a)
    out[max(-di, 0):nx - max(di, 0), max(-dj, 0):ny - max(dj, 0)] = \
        a[max(di, 0):nx - max(-di, 0), max(dj, 0):ny - max(-dj, 0)]
    return out


#: the compensation of the small-cell rule looks this many cells away at most
RING_RADIUS = 3


def _ring(r: int) -> list[tuple[int, int]]:
    """Offsets at Chebyshev distance exactly r."""
    return [(di, dj) for di in range(-r, r + 1) for dj in range(-r, r + 1)
            if max(abs(di), abs(dj)) == r]


@dataclass(frozen=True)
class EffectiveVolume:
    """[E33] small-cell rule: the weights ``V_eff`` of the cells and what the rule changed."""

    V_eff: np.ndarray
    n_bounded: int  #: cells raised to their bound
    n_donors: int  #: cells that gave volume back
    excess: float  #: sum(V_eff - V) left after the compensation, in cell areas


def effective_volume(w: WallFractions) -> EffectiveVolume:
    """``V_eff >= (sum of the cell's four A_f)/4`` on every fluid cell, the bound under which the
    energy argument gives the regular Courant limit ([E33], docs/wall-fdtd.md).

    A small cell (``V < sum A/4``) is raised to its bound. The added volume alone would act
    like moving the wall into the solid by a fixed fraction of dx (a first-order error), so
    the same volume is taken back from cells whose volume exceeds their own bound (their slack
    ``V - sum A/4``): first from the 3x3 neighbourhood, then from rings farther out (up to
    :data:`RING_RADIUS`), each donor in proportion to its slack and never below its bound. So
    the bound holds everywhere and the fluid volume is kept wherever there is slack nearby."""
    s = _open_sum(w.Au, w.Av)
    V = np.where(w.fluid, w.V, 0.0)
    bound = np.where(w.fluid, 0.25 * s, 0.0)
    raised = np.maximum(V, bound)
    debt = raised - V
    slack = np.where(w.fluid & (debt == 0), V - bound, 0.0)
    given = np.zeros_like(V)
    for r in range(1, RING_RADIUS + 1):
        ring = _ring(r)
        offered = sum(_neighbour(slack, di, dj) for di, dj in ring)
        # each indebted cell asks the ring for its debt, spread in proportion to slack
        ask = np.where(offered > 0,
                       np.minimum(debt, offered) / np.where(offered > 0, offered, 1.0), 0.0)
        demand = sum(_neighbour(ask, -di, -dj) for di, dj in ring) * slack
        scale = np.where(demand > slack, slack / np.where(demand > 0, demand, 1.0), 1.0)
        # what each indebted cell actually receives from each donor (donors scaled to slack)
        got = sum(ask * _neighbour(slack * scale, di, dj) for di, dj in ring)
        give = demand * scale
        debt = np.maximum(debt - got, 0.0)
        slack = np.maximum(slack - give, 0.0)
        given += give
    V_eff = raised - given
    return EffectiveVolume(V_eff=V_eff, n_bounded=int(np.count_nonzero(raised > V)),
                           n_donors=int(np.count_nonzero(given > 0)),
                           excess=float(np.sum(V_eff) - np.sum(V)))

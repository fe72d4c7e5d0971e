"""``rbffd``: polyharmonic-spline RBF-FD on fixed nodes, RK4, hyperviscosity once per step.

Linear acoustics moves no node measurably, so the nodes stay where the layout puts them and
the weights are computed once [E68]-[E71]. Truncated edges are rigid walls realised by mirror
ghosts (p even, the normal velocity odd), as FDTD realises them.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from problems.base import Problem

from ..base import Discretisation, Fields, Method, Samples
from ..layouts import perturb, regular_lattice
from ..options import MethodOptions, option
from ..sph.solver import ParticleBoundary
from . import ops
from .weights import n_monomials, stencil_weights

#: the largest Courant number at which one step's amplification stays within 1e-8 of 1 on
#: 25 x 25 patches (regular and 25 % perturbed, seed 0; docs/rbffd.md), rounded down, for the
#: default stencil, spline and hyperviscosity of each degree
MEASURED_LIMIT = {2: 1.39, 4: 1.12, 6: 0.94}
#: width (in dx) and peak rate (in c0/dx) of the relaxation band beside a driven strip
RELAX, RELAX_RATE = 4.0, 0.5
#: degree -> (stencil nodes, spline power, hyperviscosity k, gamma); the hyperviscosity
#: stencil carries polynomials of degree min(2k, what the stencil holds) with the spline
#: r^(2k+3): then its symbol on the lattice is sign-definite (docs/rbffd.md)
DEFAULTS = {2: (21, 3, 2, 4e-3), 4: (37, 5, 3, 5e-4), 6: (61, 7, 3, 1e-5)}


@dataclass(frozen=True)
class RBFFDOptions(MethodOptions):
    """Options of ``rbffd``; 0 means the degree's default."""

    degree: int = option(4, "rbffd polynomial degree [E69]: 2, 4 or 6", type=int)
    stencil: int = option(0, "rbffd stencil nodes (0: 21 / 37 / 61 by degree)", type=int)
    phs: int = option(0, "rbffd polyharmonic spline power, odd (0: 3 / 5 / 7 by degree)",
                      type=int)
    hyperviscosity: str = option("on", "rbffd hyperviscosity once per step [E70]: on or off",
                                 choices=("on", "off"))

    def validate(self) -> None:
        super().validate()
        if self.degree not in DEFAULTS:
            raise ValueError(f"unknown --degree {self.degree!r}; valid choices: 2, 4, 6")
        n, m, _, _ = self.resolved()
        if n < n_monomials(self.degree):
            raise ValueError(f"--stencil {n} is too small for degree {self.degree}: the "
                             f"minimum is {n_monomials(self.degree)} nodes")
        if m % 2 == 0 or m < 1:
            raise ValueError(f"--phs {m}: the spline power must be odd and positive")

    def resolved(self) -> tuple[int, int, int, float]:
        """(stencil nodes, spline power, hyperviscosity k, gamma) with defaults filled."""
        n, m, k, g = DEFAULTS[self.degree]
        return (self.stencil or n, self.phs or m, k, g)


class RBFFD(Method):
    """RBF-FD (PHS + polynomials) for ``dp/dt = -rho0 c0^2 div u``, ``du/dt = -grad p/rho0``."""

    name = "rbffd"
    layouts = ("regular", "perturbed")
    Options = RBFFDOptions
    family = "particle"
    style = {"color": "C4", "marker": "D"}
    check_every = 20

    @classmethod
    def check(cls, problem: Problem, disc: Discretisation) -> None:
        super().check(problem, disc)
        geo, b = problem.geometry, problem.boundary
        if geo.obstacles or geo.regions:
            raise ValueError(f"method {cls.name!r} does not support obstacles or material "
                             f"regions yet (problem {problem.name!r})")

    def _setup(self) -> None:
        pb, d = self.problem, self.disc
        med, dom = pb.medium, pb.domain
        n, m, k, gamma = self.opts.resolved()
        x, y = regular_lattice(dom, d.dx)
        # driven and copied nodes as the particle methods classify them (they stay regular)
        self.bnd = ParticleBoundary(pb, x, y, d.dx)
        if d.layout == "perturbed":
            x, y = perturb(x, y, self.bnd.movable, d.delta, d.dx, d.seed)
        tol = 1e-9 * d.dx
        # nodes of the edge rows stay on their edge (moved along it only), so that their
        # mirror images coincide with them
        xs, ys = regular_lattice(dom, d.dx)
        on_x = (np.abs(xs - dom.xmin) < tol) | (np.abs(xs - dom.xmax) < tol)
        on_y = (np.abs(ys - dom.ymin) < tol) | (np.abs(ys - dom.ymax) < tol)
        x, y = np.where(on_x, xs, x), np.where(on_y, ys, y)
        self.x, self.y = x, y
        N = x.size
        # driven nodes are held (rate 0; the boundary sets them after each stage); the side
        # rows a problem copies stay on the lattice, as for the particle methods, but are
        # computed: the mirror edges keep a wave along x planar exactly, and copying values
        # onto a perturbed layout's neighbours would couple the operator to the copy map
        # (a 10 % layout diverged that way within 80 steps)
        self._driven = self.bnd.driven
        held = self.bnd.driven_mask
        # a relaxation band of RELAX dx beside the driven strip pulls the fields towards the
        # exact solution once a step: the strip imposes all three fields, and on strongly
        # perturbed layouts the nodes beside it carry growing modes of the operator itself
        # (docs/rbffd.md, Driven nodes)
        self._relax = np.zeros(0, np.int64)
        xd = pb.boundary.driven_x_max
        if xd is not None:
            dist = x - xd
            band = (dist > 0) & (dist < RELAX * d.dx)
            self._relax = np.flatnonzero(band)
            sigma = RELAX_RATE * med.c0 / d.dx * (1 - dist[band] / (RELAX * d.dx)) ** 2
            self._relax_w = (1.0 - np.exp(-sigma * d.dt))[:, None]
        gx, gy, src, sgu, sgv = _mirror_ghosts(x, y, dom, (math.sqrt(n / math.pi) + 3) * d.dx,
                                                d.dx)
        X, Y = np.concatenate([x, gx]), np.concatenate([y, gy])
        _, st = cKDTree(np.column_stack([X, Y])).query(np.column_stack([x, y]), k=n)
        st = st.astype(np.int64)
        wx, wy = stencil_weights(X, Y, st, d.dx, self.opts.degree, m, ("x", "y"))
        ghost = st >= N
        g = np.where(ghost, st - N, 0)
        self.idx = np.where(ghost, src[g], st).astype(np.int32)
        # bit 0: the mirror reverses u; bit 1: it reverses v
        self.flip = np.where(ghost, (sgu[g] < 0) * 1 + (sgv[g] < 0) * 2, 0).astype(np.int8)
        self.wx, self.wy = wx, wy
        K, ir = med.rho0 * med.c0**2, 1.0 / med.rho0
        # the rates' scales; the normal velocity of a wall node stays 0
        self.c = np.column_stack([np.full(N, -K), np.where(on_x, 0.0, -ir),
                                  np.where(on_y, 0.0, -ir)]) * ~held[:, None]
        self.hv = self.opts.hyperviscosity == "on"
        if self.hv:
            hv_deg = max(q for q in range(0, 2 * k + 1, 2) if n_monomials(q) <= n)
            self.wh, = stencil_weights(X, Y, st, d.dx, hv_deg, 2 * k + 3, ("lap",), k)
            self.m = np.column_stack([np.ones(N), (~on_x) * 1.0, (~on_y) * 1.0]) * ~held[:, None]
            # (-1)^(k+1) gamma c0 dx^(2k-1) Lap^k is dissipative; applied once per step
            self.hv_coef = (-1.0) ** (k + 1) * gamma * med.c0 * d.dx ** (2 * k - 1) * d.dt
        e = pb.exact(x, y, 0.0)
        self.q = np.ascontiguousarray(np.column_stack([e.p, e.u, e.v]))
        self.acc, self.sa, self.sb = (np.zeros((N, 3)) for _ in range(3))
        self.info = {"n_points": int(N), "n_ghosts": int(gx.size), "stencil": int(n),
                     "phs": int(m), "degree": int(self.opts.degree),
                     "n_driven": int(self._driven.size)}

    @classmethod
    def bytes_per_point(cls, disc: Discretisation) -> float:
        """Per node and stencil entry: three float64 weight arrays, the int32 index and the
        int8 flags kept, and the set-up's int64 stencil and its temporaries (the peak); plus
        fields, RK4 buffers and scales. Errs high (``harness bench``'s memory probe measures
        the peak)."""
        n = cls.Options.from_mapping(dict(disc.options)).resolved()[0]
        return 90.0 * n + 400.0

    @classmethod
    def cfl_limit(cls, disc: Discretisation) -> float:
        """The measured limit of the default stencils (:data:`MEASURED_LIMIT`); otherwise
        RK4's reach on the imaginary axis over the lattice symbol, ``2 sqrt(2) / max |K| dx``
        (without hyperviscosity a perturbed layout is unstable at any C)."""
        o = cls.Options.from_mapping(dict(disc.options))
        if not (o.stencil or o.phs) and o.hyperviscosity == "on":
            return MEASURED_LIMIT[o.degree]
        k = np.linspace(-math.pi, math.pi, 129)
        KX, KY = np.meshgrid(k, k)
        K = cls.symbol(KX, KY, Discretisation.make(dx=1.0, h=1.0, dt=1.0, **o.as_dict()))
        return float(2 * math.sqrt(2) / np.max(np.hypot(K[0], K[1])))

    @classmethod
    def symbol(cls, kx, ky, disc: Discretisation) -> np.ndarray:
        """``K(k) = sum_s w(s) sin(k.s)`` of the lattice stencil's first-derivative weights
        (odd on the lattice, so ``D exp(i k.x) = i K exp(i k.x)``)."""
        o = cls.Options.from_mapping(dict(disc.options))
        n, m, _, _ = o.resolved()
        wx, wy, s = _lattice_stencil(o.degree, n, m)
        phase = np.sin(np.multiply.outer(np.asarray(kx, float), s[:, 0] * disc.dx)
                       + np.multiply.outer(np.asarray(ky, float), s[:, 1] * disc.dx))
        return np.stack([phase @ wx, phase @ wy]) / disc.dx

    @property
    def p(self) -> np.ndarray:
        return self.q[:, 0]

    @property
    def u(self) -> np.ndarray:
        return self.q[:, 1]

    @property
    def v(self) -> np.ndarray:
        return self.q[:, 2]

    def _advance(self, nsteps: int) -> None:
        dt = self.disc.dt
        w = (self.idx, self.wx, self.wy, self.flip, self.c)
        q, acc, sa, sb = self.q, self.acc, self.sa, self.sb
        bc = self._impose if self._driven.size else lambda a, t: None
        for _ in range(nsteps):
            t = self.step * dt
            ops.rk4_stage(q, *w, q, acc, sa, dt / 6, dt / 2, True)
            bc(sa, t + dt / 2)  # each stage's state at its own time
            ops.rk4_stage(sa, *w, q, acc, sb, dt / 3, dt / 2, False)
            bc(sb, t + dt / 2)
            ops.rk4_stage(sb, *w, q, acc, sa, dt / 3, dt, False)
            bc(sa, t + dt)
            ops.rk4_stage(sa, *w, q, acc, sb, dt / 6, 0.0, False)
            bc(acc, t + dt)  # before the hyperviscosity, which must see one time level
            if self.hv:
                ops.hyperviscosity(acc, self.idx, self.wh, self.flip, self.hv_coef, self.m, q)
            else:
                q[:] = acc
            bc(q, t + dt)
            if self._relax.size:
                self._relax_band(t + dt)
            self.step += 1

    def _impose(self, a: np.ndarray, t: float) -> None:
        """The driven nodes of a state at time t, from the exact solution [E20]."""
        dr = self._driven
        e = self.problem.exact(self.x[dr], self.y[dr], t)
        a[dr, 0], a[dr, 1], a[dr, 2] = e.p, e.u, e.v

    def _relax_band(self, t: float) -> None:
        """``q += (1 - exp(-sigma dt)) (q_exact - q)`` in the band beside the driven strip."""
        r = self._relax
        e = self.problem.exact(self.x[r], self.y[r], t)
        self.q[r] += self._relax_w * (np.column_stack([e.p, e.u, e.v]) - self.q[r])

    def _max_pressure(self) -> float:
        return float(np.max(np.abs(self.p)))

    def fields(self) -> Fields:
        t = self.step * self.disc.dt
        x, y = self.x.copy(), self.y.copy()
        c2 = self.problem.medium.c0 ** 2
        return Fields(step=self.step, t=t, p=Samples(x, y, t, self.p.copy()),
                      u=Samples(x, y, t, self.u.copy()), v=Samples(x, y, t, self.v.copy()),
                      rho=Samples(x, y, t, self.p / c2))


@functools.lru_cache(maxsize=16)
def _lattice_stencil(degree: int, n: int, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unit lattice's stencil of the origin: d/dx and d/dy weights and offsets (n, 2)."""
    r = int(math.ceil(math.sqrt(n))) + 1
    g = np.arange(-r, r + 1, dtype=float)
    X, Y = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    _, st = cKDTree(np.column_stack([X, Y])).query([[0.0, 0.0]], k=n)  # the origin first
    wx, wy = stencil_weights(X, Y, st, 1.0, degree, m, ("x", "y"))
    return wx[0], wy[0], np.column_stack([X[st[0]], Y[st[0]]])


def _mirror_ghosts(x, y, dom, reach, dx):
    """Mirror images of the nodes within ``reach`` of each edge (and of each corner, mirrored
    twice), without those that fall on a node (nodes on an edge) or on one another: positions,
    source node, and the sign of u and of v in each image."""
    lines = [("x", dom.xmin), ("x", dom.xmax), ("y", dom.ymin), ("y", dom.ymax)]
    out = []
    for axis, c in lines:
        near = np.flatnonzero(np.abs((x if axis == "x" else y) - c) < reach)
        gx = 2 * c - x[near] if axis == "x" else x[near]
        gy = y[near] if axis == "x" else 2 * c - y[near]
        out.append((gx, gy, near, -1.0 if axis == "x" else 1.0, 1.0 if axis == "x" else -1.0))
    for cx in (dom.xmin, dom.xmax):
        for cy in (dom.ymin, dom.ymax):
            near = np.flatnonzero((np.abs(x - cx) < reach) & (np.abs(y - cy) < reach))
            out.append((2 * cx - x[near], 2 * cy - y[near], near, -1.0, -1.0))
    gx = np.concatenate([o[0] for o in out])
    gy = np.concatenate([o[1] for o in out])
    src = np.concatenate([o[2] for o in out])
    su = np.concatenate([np.full(o[2].size, o[3]) for o in out])
    sv = np.concatenate([np.full(o[2].size, o[4]) for o in out])
    # drop images that coincide with a node or with an earlier image
    key = np.round(np.column_stack([gx, gy]) / (1e-6 * dx)).astype(np.int64)
    nodes = {tuple(r) for r in np.round(np.column_stack([x, y]) / (1e-6 * dx)).astype(np.int64)
             [(np.abs(x - dom.xmin) < reach) | (np.abs(x - dom.xmax) < reach)
              | (np.abs(y - dom.ymin) < reach) | (np.abs(y - dom.ymax) < reach)]}
    keep, seen = np.zeros(gx.size, bool), set()
    for i, r in enumerate(map(tuple, key)):
        if r not in nodes and r not in seen:
            keep[i] = True
            seen.add(r)
    return gx[keep], gy[keep], src[keep], su[keep], sv[keep]


def operator_matrices(m: RBFFD) -> tuple[np.ndarray, np.ndarray]:
    """Dense ``L`` (3N, 3N) of the semi-discrete system ``d(p, u, v)/dt = L (p, u, v)`` and
    ``H`` of the hyperviscosity step (identity when it is off), for spectra of small clouds."""
    N, n = m.idx.shape
    L = np.zeros((3 * N, 3 * N))
    H = np.eye(3 * N)
    rows = np.repeat(np.arange(N), n)
    cols = m.idx.ravel().astype(np.int64)
    f = m.flip.ravel()
    su, sv = 1.0 - 2.0 * (f & 1), 1.0 - 2.0 * ((f >> 1) & 1)
    rep = lambda a: np.repeat(a, n)  # noqa: E731
    np.add.at(L, (rows, N + cols), rep(m.c[:, 0]) * m.wx.ravel() * su)
    np.add.at(L, (rows, 2 * N + cols), rep(m.c[:, 0]) * m.wy.ravel() * sv)
    np.add.at(L, (N + rows, cols), rep(m.c[:, 1]) * m.wx.ravel())
    np.add.at(L, (2 * N + rows, cols), rep(m.c[:, 2]) * m.wy.ravel())
    if m.hv:
        w = m.hv_coef * m.wh.ravel()
        np.add.at(H, (rows, cols), rep(m.m[:, 0]) * w)
        np.add.at(H, (N + rows, N + cols), rep(m.m[:, 1]) * w * su)
        np.add.at(H, (2 * N + rows, 2 * N + cols), rep(m.m[:, 2]) * w * sv)
    return L, H


def step_matrix(m: RBFFD) -> np.ndarray:
    """One step as a matrix: ``H`` after classical RK4 of ``dt L``, then the relaxation band's
    ``(1 - w)`` (its pull towards the exact solution is the affine part), over the nodes that
    are not driven (the driven ones are data)."""
    L, H = operator_matrices(m)
    A = m.disc.dt * L
    A2 = A @ A
    R = np.eye(A.shape[0]) + A + A2 / 2 + A2 @ A / 6 + A2 @ A2 / 24
    G = H @ R
    N = m.x.size
    if m._relax.size:
        for f in range(3):
            G[f * N + m._relax] *= 1.0 - m._relax_w
    act = np.flatnonzero(~m.bnd.driven_mask)
    ix = np.concatenate([act, N + act, 2 * N + act])
    return G[np.ix_(ix, ix)]

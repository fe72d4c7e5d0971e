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
from problems.geometry import Disc, HalfPlane

from ..base import Discretisation, Fields, Method, Samples
from ..layouts import perturb, regular_lattice
from ..options import MethodOptions, option
from ..sph.solver import ParticleBoundary
from ..sph.wall_layouts import cut_lattice, fitted, perturb_in_fluid
from . import ops
from .closure import GradientCorrection, pressure_ghost_correction
from .layouts import add_wall_nodes
from .weights import interpolation_weights, n_monomials, stencil_weights

#: the largest Courant number at which one step's amplification stays within 1e-8 of 1 on
#: 25 x 25 patches (regular and 25 % perturbed, seed 0; docs/rbffd.md), rounded down, for the
#: default stencil, spline and hyperviscosity of each degree
MEASURED_LIMIT = {2: 1.39, 4: 1.12, 6: 0.94}
#: rbffd's rigid-wall treatments (the studies' treatments): mirror images across straight
#: walls, or wall nodes with pressure ghosts [E72] on walls of any shape
WALLS = ("mirror", "ghost")
#: a study's case of rbffd that gives no Courant number runs at this fraction of the limit
DEFAULT_CFL_FRACTION = 0.8
#: radius, in stencil radii, of the sponge (peak rate RELAX_RATE) where an oblique wall meets
#: a truncated edge
CORNER_SPONGE = 2.0
#: with mirror images on a curved wall, cut-lattice points nearer to it than this (in dx) are
#: dropped: their images would crowd them (within dx/4) and they cannot hold u . n = 0
CURVED_GAP = 0.125
#: width (in dx) and peak rate (in c0/dx) of the relaxation band beside a driven strip
RELAX, RELAX_RATE = 4.0, 0.5
#: degree -> (stencil nodes, spline power, hyperviscosity k, gamma); the hyperviscosity
#: stencil carries polynomials of degree min(2k, what the stencil holds) with the spline
#: r^(2k+3): then its symbol on the lattice is sign-definite (docs/rbffd.md)
DEFAULTS = {2: (21, 3, 2, 4e-3), 4: (37, 5, 3, 5e-4), 6: (61, 7, 3, 1e-5)}
#: a hyperviscosity stencil is ill-posed when its weights' 1-norm exceeds this many times the
#: median stencil's: well-posed ones stay within 3x on 25 % layouts and beside oblique walls;
#: one-sided ones beside a curved wall reach 3-10x and make the step grow (docs/rbffd.md)
HV_ILL = 3.0


@dataclass(frozen=True)
class RBFFDOptions(MethodOptions):
    """Options of ``rbffd``; 0 means the degree's default."""

    degree: int = option(4, "rbffd polynomial degree [E69]: 2, 4 or 6", type=int)
    stencil: int = option(0, "rbffd stencil nodes (0: 21 / 37 / 61 by degree)", type=int)
    phs: int = option(0, "rbffd polyharmonic spline power, odd (0: 3 / 5 / 7 by degree)",
                      type=int)
    hyperviscosity: str = option("on", "rbffd hyperviscosity once per step [E70]: on or off",
                                 choices=("on", "off"))
    rbffd_wall: str = option("mirror", "rbffd rigid walls [E72]: mirror (images of the nodes "
                             "across each wall's tangent, p even, normal velocity odd: exact "
                             "for a straight wall, second order on a curved one) or ghost "
                             "(nodes on the wall, one pressure ghost each eliminated by "
                             "dp/dn = 0)", choices=WALLS)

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
    #: fitted: layers parallel to the walls of the problem's obstacles [E37]
    layouts = ("regular", "perturbed", "fitted")
    Options = RBFFDOptions
    #: the option that selects how rigid walls are realised, and its choices (studies read it)
    wall_option = ("rbffd_wall", WALLS)
    family = "particle"
    style = {"color": "C4", "marker": "D"}
    check_every = 20

    @classmethod
    def scheme_label(cls, options: dict) -> str:
        """``rbffd`` (degree 4), ``rbffd-d2``, ``rbffd-d6``."""
        degree = int(options.get("degree") or 4)
        return cls.name if degree == 4 else f"{cls.name}-d{degree}"

    @classmethod
    def check(cls, problem: Problem, disc: Discretisation) -> None:
        super().check(problem, disc)
        geo = problem.geometry
        if geo.regions:
            raise ValueError(f"method {cls.name!r} has no material interfaces; problem "
                             f"{problem.name!r} has material regions: use fdtd, fdtd4, sph or "
                             "csph")
        other = [type(o.shape).__name__ for o in geo.obstacles
                 if not isinstance(o.shape, (HalfPlane, Disc))]
        if other:
            raise ValueError(f"method {cls.name!r} realises walls of half-planes and discs; "
                             f"problem {problem.name!r} has {', '.join(other)}")
        o = dict(disc.options)
        if o.get("rbffd_wall", "mirror") == "mirror":
            degree = int(o.get("degree") or 4)
            reach = math.sqrt(int(o.get("stencil") or DEFAULTS[degree][0]) / math.pi) * disc.dx
            small = [ob.shape.radius for ob in geo.obstacles
                     if isinstance(ob.shape, Disc) and ob.shape.radius < reach]
            if small:
                # the images of a stencil's reach crowd towards the centre (at D/5 the cut
                # lattice gained 4.9x its energy by c0 t = 10, the fitted layout diverged)
                raise ValueError(f"rbffd's mirror images of a disc need its radius "
                                 f"({small[0]:g} m) to hold a stencil's reach, sqrt(n / pi) dx "
                                 f"= {reach:g} m: use a smaller dx or --rbffd-wall ghost")
        if disc.layout == "fitted" and not geo.obstacles:
            raise ValueError(f"the fitted layout follows walls; problem {problem.name!r} has "
                             "none (use regular or perturbed)")

    def _setup(self) -> None:
        pb, d = self.problem, self.disc
        med, dom = pb.medium, pb.domain
        n, m, k, gamma = self.opts.resolved()
        geo = pb.geometry
        tol = 1e-9 * d.dx
        on = None  # lattice points kept on a wall (their own mirror images)
        # wall nodes with pressure ghosts [E72]: every wall; mirror images: straight walls
        ghosts = self.opts.rbffd_wall == "ghost" and bool(geo.obstacles)
        curved = [o for o in geo.obstacles if isinstance(o.shape, Disc)]
        if not geo.obstacles:
            x, y = regular_lattice(dom, d.dx)
        elif d.layout == "fitted":
            # nodes on the wall, then layers k dx from it over a stencil's reach; with mirror
            # images, layers at (k + 1/2) dx (a node on a curved wall could not hold its
            # normal velocity, and its images lie dx from it across the wall)
            c = fitted(dom, geo, d.dx, 1 + math.ceil(math.sqrt(n / math.pi)),
                       on_wall=ghosts or not curved)[0]
            x, y, vol = c.x, c.y, c.vol
        else:
            x, y, on = cut_lattice(dom, geo, d.dx, keep_boundary=True)
        if d.layout != "fitted" or not geo.obstacles:
            vol = np.full(x.size, d.dx**2)
        mirrors = self.mirrors = _mirrors(dom, geo, d.dx, walls=not ghosts)
        inside = np.all([(x - p[0]) * nrm[0] + (y - p[1]) * nrm[1] >= -tol
                         for p, nrm in mirrors[:4]], axis=0)  # a fitted layer's ends
        x, y, vol = x[inside], y[inside], vol[inside]
        if on is not None:
            on = on[inside]
        # driven and copied nodes as the particle methods classify them (they stay regular)
        self.bnd = ParticleBoundary(pb, x, y, d.dx)
        if d.layout == "perturbed":
            # the same perturbation as the particle methods' [E23]; nodes on a mirror line stay
            # on it (moved along it only), so that their images coincide with them
            x0, y0 = x, y
            x, y = (perturb_in_fluid(x, y, self.bnd.movable, d.delta, d.dx, d.seed, geo, on)
                    if geo.obstacles else perturb(x, y, self.bnd.movable, d.delta, d.dx, d.seed))
            for p, nrm in mirrors:
                s0 = (x0 - p[0]) * nrm[0] + (y0 - p[1]) * nrm[1]
                s1 = (x - p[0]) * nrm[0] + (y - p[1]) * nrm[1]
                line = np.abs(s0) < tol
                if abs(nrm[0]) == 1.0:
                    x = np.where(line, x0, x)
                elif abs(nrm[1]) == 1.0:
                    y = np.where(line, y0, y)
                else:
                    x, y = np.where(line, x - s1 * nrm[0], x), np.where(line, y - s1 * nrm[1], y)
        if curved and not ghosts and d.layout != "fitted":
            # a node (nearly) on a curved wall would be its own image without holding its
            # normal velocity: dropped, its neighbours' images take its place
            far = np.min([o.shape.signed_distance(x, y) for o in curved], axis=0)
            far = far > CURVED_GAP * d.dx
            x, y, vol = x[far], y[far], vol[far]
            self.bnd = ParticleBoundary(pb, x, y, d.dx)
        if ghosts and d.layout != "fitted":  # the cut lattice with nodes on its walls
            x, y, vol, _ = add_wall_nodes(dom, geo, d.dx, x, y, vol)
            keep = np.all([(x - p[0]) * nrm[0] + (y - p[1]) * nrm[1] >= -tol
                           for p, nrm in mirrors[:4]], axis=0)
            x, y, vol = x[keep], y[keep], vol[keep]
            self.bnd = ParticleBoundary(pb, x, y, d.dx)
        # nodes on a mirror line along an axis hold their normal velocity at 0 (an oblique
        # line's nodes see a mirror-symmetric stencil, whose normal rate vanishes)
        on_x, on_y = np.zeros(x.size, bool), np.zeros(x.size, bool)
        for a, (p, nrm) in enumerate(mirrors):
            line = np.abs((x - p[0]) * nrm[0] + (y - p[1]) * nrm[1]) < tol
            on_x |= line & (abs(nrm[0]) == 1.0)
            on_y |= line & (abs(nrm[1]) == 1.0)
            if a < 4 or d.layout != "fitted":  # the fitted wall layer's volumes are halved
                vol = np.where(line, 0.5 * vol, vol)  # the half on the fluid side
        self.x, self.y, self.vol = x, y, vol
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
        # a sponge where an oblique wall meets a truncated edge (docs/rbffd.md, Edges)
        rad = CORNER_SPONGE * math.sqrt(n / math.pi) * d.dx
        dist = _oblique_corner_distance(mirrors[:4], _walls(geo), x, y)
        self._sponge = np.flatnonzero(dist < rad)
        sigma = RELAX_RATE * med.c0 / d.dx * (1 - dist[self._sponge] / rad) ** 2
        self._sponge_keep = np.exp(-sigma * d.dt)
        gx, gy, src, mk, self.R = _mirror_ghosts(x, y, mirrors,
                                                 (math.sqrt(n / math.pi) + 3) * d.dx, d.dx,
                                                 [] if ghosts else [o.shape for o in curved])
        X, Y = np.concatenate([x, gx]), np.concatenate([y, gy])
        _, st = cKDTree(np.column_stack([X, Y])).query(np.column_stack([x, y]), k=n)
        st = st.astype(np.int64)
        wx, wy = stencil_weights(X, Y, st, d.dx, self.opts.degree, m, ("x", "y"))
        ghost = st >= N
        g = np.where(ghost, st - N, 0)
        self.idx = np.where(ghost, src[g], st).astype(np.uint32)
        self.mirror = np.where(ghost, mk[g], 0).astype(mk.dtype)
        self.wx, self.wy = wx, wy
        self.wall = np.zeros(0, np.int64)
        self.corr = GradientCorrection.none(N)
        if ghosts:
            sd = np.array([o.shape.signed_distance(x, y) for o in geo.obstacles])
            self.wall = np.flatnonzero(np.abs(sd).min(axis=0) <= tol)
            near = np.argmin(np.abs(sd[:, self.wall]), axis=0)
            normal = np.zeros((self.wall.size, 2))
            for i, o in enumerate(geo.obstacles):
                sel = near == i
                nx_, ny_ = o.shape.outward_normal(x[self.wall[sel]], y[self.wall[sel]])
                normal[sel] = np.column_stack([nx_, ny_])
            self.normal = normal
            self.corr, self.pressure_ghosts = pressure_ghost_correction(
                X, Y, N, src, st, wx, wy, self.wall, normal, d.dx, self.opts.degree, m)
        self.flags = ((self.mirror != 0).any(axis=1).astype(np.uint8)
                      | (2 * np.isin(np.arange(N), self.corr.rows)).astype(np.uint8))
        K, ir = med.rho0 * med.c0**2, 1.0 / med.rho0
        # the rates' scales; the normal velocity of a wall node stays 0
        self.c = np.column_stack([np.full(N, -K), np.where(on_x, 0.0, -ir),
                                  np.where(on_y, 0.0, -ir)]) * ~held[:, None]
        self.hv = self.opts.hyperviscosity == "on"
        if self.hv:
            self.wh = _hyperviscosity_weights(X, Y, st, d.dx, k)
            self.m = np.column_stack([np.ones(N), (~on_x) * 1.0, (~on_y) * 1.0]) * ~held[:, None]
            # a wall node takes no hyperviscosity: Lap^k u is not tangential, and the one-sided
            # Lap^k stencils there are 10-13x the interior's 1-norm, which broke the explicit
            # step at D/40 (docs/rbffd.md, [E72])
            self.m[self.wall, :] = 0.0
            # (-1)^(k+1) gamma c0 dx^(2k-1) Lap^k is dissipative; applied once per step
            self.hv_coef = (-1.0) ** (k + 1) * gamma * med.c0 * d.dx ** (2 * k - 1) * d.dt
        e = self._exact(x, y, 0.0)
        self.q = np.ascontiguousarray(np.column_stack([e.p, e.u, e.v]))
        self.acc, self.sa, self.sb = (np.zeros((N, 3)) for _ in range(3))
        self.info = {"n_points": int(N), "n_ghosts": int(gx.size), "stencil": int(n),
                     "phs": int(m), "degree": int(self.opts.degree),
                     "n_driven": int(self._driven.size), "n_wall_nodes": int(self.wall.size)}
        if geo.obstacles:
            self._energy0 = self.energy()

    def energy(self) -> float:
        """Acoustic energy ``sum V_i (p'_i^2/(2 rho0 c0^2) + rho0 |u_i|^2/2)`` in the layout's
        volumes (the particle methods' quadrature: dx^2 a lattice or perturbed node, half that
        on a wall, the fitted layers' own), what a wall must not create."""
        med = self.problem.medium
        q = self.q
        return float(np.sum(self.vol * (q[:, 0]**2 / (2 * med.rho0 * med.c0**2)
                                        + 0.5 * med.rho0 * (q[:, 1]**2 + q[:, 2]**2))))

    def _after_advance(self) -> None:
        if self.problem.geometry.obstacles:  # what the walls do to the energy
            self.info["energy_rel"] = self.energy() / self._energy0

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
    def default_cfl(cls, disc: Discretisation) -> float:
        """:data:`DEFAULT_CFL_FRACTION` of :meth:`cfl_limit`: RK4's time error is then well
        below the degree's space error at every level the studies run (docs/rbffd.md)."""
        return round(DEFAULT_CFL_FRACTION * cls.cfl_limit(disc), 2)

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

    #: RK4's reach on the imaginary axis: ``|G(i w)| <= 1`` for ``w = omega_s dt <= 2 sqrt 2``
    @classmethod
    def stable_w(cls, disc: Discretisation) -> float:
        return 2.0 * math.sqrt(2.0)

    @staticmethod
    def _rk4_gain(w2) -> np.ndarray:
        """RK4's factor ``G(i w)`` a step on a mode ``d/dt = i omega_s``, ``w = omega_s dt``."""
        z = 1j * np.sqrt(np.asarray(w2, float))
        return 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24

    @classmethod
    def time_symbol(cls, w2, disc: Discretisation):
        """RK4 [E71]: the phase ``theta = arg G(i w)`` of a step is its ``omega dt``, so the
        dispersion analysis' ``sin^2(omega dt/2) = W/4`` holds with ``W = 4 sin^2(theta/2)``."""
        return 4.0 * np.sin(np.angle(cls._rk4_gain(w2)) / 2) ** 2

    @classmethod
    def step_gain(cls, w2, disc: Discretisation):
        """``|G(i w)| = 1 - w^6/144 + ...``: RK4's damping a step."""
        return np.abs(cls._rk4_gain(w2))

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
        cr = self.corr
        w = (self.idx, self.wx, self.wy, self.mirror, self.flags, cr.ptr, cr.col, cr.cx, cr.cy,
             self.R, self.c)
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
                ops.hyperviscosity(acc, self.idx, self.wh, self.mirror, self.flags, self.R,
                                  self.hv_coef,
                                  self.m, q)
            else:
                q[:] = acc
            bc(q, t + dt)
            if self._relax.size:
                self._relax_band(t + dt)
            if self._sponge.size:
                ops.scale_rows(q, self._sponge, self._sponge_keep)
            self.step += 1

    def _impose(self, a: np.ndarray, t: float) -> None:
        """The driven nodes of a state at time t, from the exact solution [E20]."""
        dr = self._driven
        e = self._exact(self.x[dr], self.y[dr], t)
        a[dr, 0], a[dr, 1], a[dr, 2] = e.p, e.u, e.v

    def _relax_band(self, t: float) -> None:
        """``q += (1 - exp(-sigma dt)) (q_exact - q)`` in the band beside the driven strip."""
        r = self._relax
        e = self._exact(self.x[r], self.y[r], t)
        self.q[r] += self._relax_w * (np.column_stack([e.p, e.u, e.v]) - self.q[r])

    def probe(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """p' at (x, y) by the RBF-FD interpolant of the nearest stencil of nodes (weights
        built on the first call for a set of points)."""
        key = (np.asarray(x, float).tobytes(), np.asarray(y, float).tobytes())
        if getattr(self, "_probe_key", None) != key:
            n, m = self.idx.shape[1], self.opts.resolved()[1]
            _, st = cKDTree(np.column_stack([self.x, self.y])).query(np.column_stack([x, y]), k=n)
            self._probe_st = np.atleast_2d(st)
            self._probe_w = interpolation_weights(self.x, self.y, self._probe_st,
                                                  np.atleast_1d(x), np.atleast_1d(y),
                                                  self.disc.dx, self.opts.degree, m)
            self._probe_key = key
        return np.sum(self._probe_w * self.q[self._probe_st, 0], axis=1)

    def _max_pressure(self) -> float:
        return float(np.max(np.abs(self.p)))

    def fields(self) -> Fields:
        t = self.step * self.disc.dt
        x, y = self.x.copy(), self.y.copy()
        c2 = self.problem.medium.c0 ** 2
        return Fields(step=self.step, t=t, p=Samples(x, y, t, self.p.copy()),
                      u=Samples(x, y, t, self.u.copy()), v=Samples(x, y, t, self.v.copy()),
                      rho=Samples(x, y, t, self.p / c2))


def _hyperviscosity_weights(X, Y, st, dx, k: int) -> np.ndarray:
    """``Lap^k`` weights with polynomials of degree min(2k, what the stencil holds) and the
    spline r^(2k+3) (sign-definite on the lattice, docs/rbffd.md). A stencil that cannot carry
    that degree takes the next lower even degree: one whose system is singular or nearly so
    (where the lattice meets its mirror images off-lattice, the nodes of an edge stencil lie
    close to 2k lines), told by its weights' 1-norm above :data:`HV_ILL` times the median
    stencil's. One still above it at degree 0 (two nodes much closer than dx: a node beside a
    curved wall and its own image) is scaled down to that norm, a weaker dissipation there;
    one that is singular is refused."""
    n = st.shape[1]
    deg = max(q for q in range(0, 2 * k + 1, 2) if n_monomials(q) <= n)
    w, = stencil_weights(X, Y, st, dx, deg, 2 * k + 3, ("lap",), k, singular="nan")
    norm = np.abs(w).sum(axis=1)
    ref = np.nanmedian(norm)
    bad = np.flatnonzero(~(norm <= HV_ILL * ref))
    while bad.size and deg > 0:
        deg -= 2
        w[bad], = stencil_weights(X, Y, st[bad], dx, deg, 2 * k + 3, ("lap",), k, singular="nan")
        bad = bad[~(np.abs(w[bad]).sum(axis=1) <= HV_ILL * ref)]
    singular = bad[~np.isfinite(w[bad]).all(axis=1)]
    if singular.size:
        raise ValueError(f"{singular.size} hyperviscosity stencils stay singular at degree 0 "
                         f"(first: node {singular[0]})")
    if bad.size:
        w[bad] *= (HV_ILL * ref / np.abs(w[bad]).sum(axis=1))[:, None]
    return w


@functools.lru_cache(maxsize=16)
def _lattice_stencil(degree: int, n: int, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unit lattice's stencil of the origin: d/dx and d/dy weights and offsets (n, 2)."""
    r = int(math.ceil(math.sqrt(n))) + 1
    g = np.arange(-r, r + 1, dtype=float)
    X, Y = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    _, st = cKDTree(np.column_stack([X, Y])).query([[0.0, 0.0]], k=n)  # the origin first
    wx, wy = stencil_weights(X, Y, st, 1.0, degree, m, ("x", "y"))
    return wx[0], wy[0], np.column_stack([X[st[0]], Y[st[0]]])


def _walls(geometry) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each half-plane obstacle's wall as (point, unit normal into the fluid)."""
    return [(np.array(ob.shape.point), np.array(ob.shape.normal)) for ob in geometry.obstacles
            if isinstance(ob.shape, HalfPlane)]


def _mirrors(dom, geometry, dx: float, walls: bool = True) -> list[tuple[np.ndarray, np.ndarray]]:
    """The mirror lines as (point, unit normal into the fluid): the four truncated edges, then
    each half-plane obstacle's wall. A truncated edge is put through the outermost lattice
    row, not the domain's edge: a gap of nearly dx between the two would leave a hole of
    nearly 2 dx between the last row and its images along the whole edge, and the
    hyperviscosity stencils there near-singular (the Gaussian at dx 0.09 on a 16 m square
    diverged so); the error region excludes whatever an edge sends either way."""
    xs, ys = dom.lattice(dx)
    out = [(np.array([xs[0], 0.0]), np.array([1.0, 0.0])),
           (np.array([xs[-1], 0.0]), np.array([-1.0, 0.0])),
           (np.array([0.0, ys[0]]), np.array([0.0, 1.0])),
           (np.array([0.0, ys[-1]]), np.array([0.0, -1.0]))]
    return out + (_walls(geometry) if walls else [])


def _oblique_corner_distance(edges, walls, x, y) -> np.ndarray:
    """Distance of each node to the nearest point where a straight wall meets a truncated
    edge's mirror line at an angle other than 90 degrees (+inf if there is none): there the
    edge's images do not close into a layout of the symmetric problem (the wedge is no pi/k),
    and the folded operator has growing modes (docs/rbffd.md, Edges)."""
    dist = np.full(x.size, np.inf)
    for pw, nw in walls:
        for pe, ne in edges:
            c = abs(nw @ ne)
            if c < 1e-12 or c > 1 - 1e-12:
                continue
            corner = np.linalg.solve(np.array([nw, ne]), np.array([pw @ nw, pe @ ne]))
            dist = np.minimum(dist, np.hypot(x - corner[0], y - corner[1]))
    return dist


def _mirror_ghosts(x, y, mirrors, reach, dx, discs=()):
    """Mirror images of the nodes within ``reach`` of each mirror line, and of those near two
    lines mirrored in both (corners), and of those within ``reach`` of each disc's wall, in
    it along the normal (the second-order closure of a curved wall [E72]): positions, source
    node, and the velocity map of each image (index into the returned (M, 4) table of
    row-major 2 x 2 maps, 0 the identity; int8 while the table is short, so that straight
    walls keep their kernels' footprint).

    An image is kept where its mirror is the only line it lies beyond (two lines for a double
    image), so that the images of different mirrors do not overlap, and only when no node or
    earlier image lies within dx/4 of it: a node on a wall is its own image, and one much
    nearer to a wall than dx/8 would put its image so close as to spoil the local systems
    (dropping an image keeps the weights exact for polynomials; it only loses symmetry)."""
    P = np.column_stack([x, y])
    side = np.column_stack([(P - p) @ n for p, n in mirrors])  # > 0 in the fluid
    maps = [np.eye(2)] + [np.eye(2) - 2 * np.outer(n, n) for _, n in mirrors]
    cand = []  # (positions, sources, map index), single images first

    def beyond(G, lines):
        s = np.column_stack([(G - p) @ n for p, n in mirrors])
        others = np.delete(s, lines, axis=1)
        return (others >= -1e-9 * dx).all(axis=1) & (s[:, lines] <= 1e-9 * dx).all(axis=1)

    for a, (p, n) in enumerate(mirrors):
        near = np.flatnonzero(side[:, a] < reach)
        G = P[near] - 2 * np.outer(side[near, a], n)
        ok = beyond(G, [a])
        cand.append((G[ok], near[ok], np.full(int(ok.sum()), a + 1)))
    for a, (pa, na) in enumerate(mirrors):
        for b, (pb, nb) in enumerate(mirrors):
            if a == b or abs(na @ nb) > 1 - 1e-12:  # parallel lines have no corner
                continue
            near = np.flatnonzero((side[:, a] < reach) & (side[:, b] < reach))
            G = P[near] - 2 * np.outer(side[near, a], na)
            G = G - 2 * np.outer((G - pb) @ nb, nb)
            ok = beyond(G, [a, b])
            maps.append(maps[b + 1] @ maps[a + 1])
            cand.append((G[ok], near[ok], np.full(int(ok.sum()), len(maps) - 1)))
    for disc in discs:
        # the node at distance d from the wall has its image at d inside it, on its normal:
        # p even and the normal velocity odd across the wall, one map per image
        pr = disc.project(P[:, 0], P[:, 1])
        near = np.flatnonzero((pr.sd > 0) & (pr.sd < min(reach, disc.radius)))
        nrm = np.column_stack([pr.nx[near], pr.ny[near]])
        G = P[near] - 2 * pr.sd[near, None] * nrm
        ok = beyond(G, [])
        first = len(maps)
        maps.extend(np.eye(2) - 2 * np.einsum("ki,kj->kij", nrm[ok], nrm[ok]))
        cand.append((G[ok], near[ok], first + np.arange(int(ok.sum()))))
    G = np.concatenate([c[0] for c in cand])
    src = np.concatenate([c[1] for c in cand]).astype(np.int64)
    mk = np.concatenate([c[2] for c in cand]).astype(np.int64)
    tol = 0.25 * dx
    keep = cKDTree(P).query(G, distance_upper_bound=tol)[0] > tol
    G, src, mk = G[keep], src[keep], mk[keep]
    keep = np.ones(src.size, bool)
    pairs = cKDTree(G).query_pairs(tol, output_type="ndarray")
    for i, j in pairs[np.argsort(pairs[:, 1], kind="stable")]:
        if keep[i]:
            keep[j] = False
    # the maps actually used, renumbered (a domain without obstacles needs four)
    used, mk = np.unique(np.concatenate([[0], mk[keep]]), return_inverse=True)
    table = np.array([maps[k].ravel() for k in used])
    kind = np.int8 if len(used) <= np.iinfo(np.int8).max else np.int32
    return G[keep, 0], G[keep, 1], src[keep], mk[1:].astype(kind), table


def operator_matrices(m: RBFFD) -> tuple[np.ndarray, np.ndarray]:
    """Dense ``L`` (3N, 3N) of the semi-discrete system ``d(p, u, v)/dt = L (p, u, v)`` and
    ``H`` of the hyperviscosity step (identity when it is off), for spectra of small clouds."""
    N, n = m.idx.shape
    L = np.zeros((3 * N, 3 * N))
    H = np.eye(3 * N)
    rows = np.repeat(np.arange(N), n)
    cols = m.idx.ravel().astype(np.int64)
    R = m.R[m.mirror.ravel()]  # the entry's velocity map: (u, v)_entry = R (u, v)_source
    rep = lambda a: np.repeat(a, n)  # noqa: E731
    wx, wy = m.wx.ravel(), m.wy.ravel()
    for col, (ru, rv) in ((N, (R[:, 0], R[:, 2])), (2 * N, (R[:, 1], R[:, 3]))):
        # d(div u)/d(source velocity component) through the map
        np.add.at(L, (rows, col + cols), rep(m.c[:, 0]) * (wx * ru + wy * rv))
    np.add.at(L, (N + rows, cols), rep(m.c[:, 1]) * wx)
    np.add.at(L, (2 * N + rows, cols), rep(m.c[:, 2]) * wy)
    cr = m.corr  # the folded pressure ghosts' part of grad p
    r = np.repeat(np.arange(N), np.diff(cr.ptr))
    np.add.at(L, (N + r, cr.col.astype(np.int64)), m.c[r, 1] * cr.cx)
    np.add.at(L, (2 * N + r, cr.col.astype(np.int64)), m.c[r, 2] * cr.cy)
    if m.hv:
        w = m.hv_coef * m.wh.ravel()
        np.add.at(H, (rows, cols), rep(m.m[:, 0]) * w)
        for f, g, r in ((1, 1, 0), (1, 2, 1), (2, 1, 2), (2, 2, 3)):
            np.add.at(H, (f * N + rows, g * N + cols), rep(m.m[:, f]) * w * R[:, r])
    return L, H


def step_matrix(m: RBFFD) -> np.ndarray:
    """One step as a matrix: ``H`` after classical RK4 of ``dt L``, then the relaxation band's
    ``(1 - w)`` (its pull towards the exact solution is the affine part) and the corner
    sponge's ``exp(-sigma dt)``, over the nodes that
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
    for f in range(3):
        G[f * N + m._sponge] *= m._sponge_keep[:, None]
    act = np.flatnonzero(~m.bnd.driven_mask)
    ix = np.concatenate([act, N + act, 2 * N + act])
    return G[np.ix_(ix, ix)]

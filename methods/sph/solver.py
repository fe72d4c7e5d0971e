"""Standard SPH for linear acoustics [E4]-[E12] behind the Method interface.

The Python class owns set-up, boundaries and the leap-frog loop [E10]; the arithmetic is in
numba (:mod:`methods.sph.ops`). Corrective SPH reuses all of it and overrides the two rates.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from problems.base import Problem

from . import ops as sph_ops
from ..base import Discretisation, Fields, Method, Samples, timed
from ..options import MethodOptions, option
from .kernels import KERNELS, get_kernel
from ..layouts import perturb, regular_lattice
from . import wall_ops
from .neighbours import NeighbourList, cell_order
from .media import FORMS as MEDIA_FORMS, ParticleMedia
from .probe import KernelProbe
from .wall_layouts import Cloud, cut_lattice, fitted, perturb_in_fluid, wall_layers
from .walls import WALLS, Walls, lattice_kernel_sum, mirror_sources, shape_rows

CONTINUITY_FORMS = ("rho", "rho0")


@dataclass(frozen=True)
class SPHOptions(MethodOptions):
    """Options of standard SPH."""

    kernel: str = option("cubic", "SPH kernel", choices=tuple(KERNELS))
    continuity: str = option("rho", "SPH continuity form: rho or rho0", choices=CONTINUITY_FORMS)
    sph_wall: str = option("dummy", "SPH/CSPH rigid walls: dummy (fixed wall particles, Adami et "
                           "al. 2012) or mirror (ghost particles)", choices=WALLS)
    momentum: str = option("standard", "SPH momentum-continuity pair: standard [E8]/[E6] or "
                           "number-density (Hu & Adams 2006, keeps a density jump sharp) [E51]",
                           choices=MEDIA_FORMS)


class ParticleBoundary:
    """The problem's declarative boundary realised on particles (docs/problems-and-methods.md).

    Classified on the regular lattice (driven and copied particles stay regular [E23]):
    driven: particles with ``x <= driven_x_max`` (fields set from the exact solution);
    ghosts: copied side particles beyond the copy rows; movable: all others.
    After :meth:`pair_ghosts`, ghost ``dst[k]`` copies the fields of ``src[k]``: on the regular
    lattice the partner in the same column on the bottom (top) interior row; on perturbed
    layouts the interior particle nearest to that lattice point.
    """

    def __init__(self, problem: Problem, x: np.ndarray, y: np.ndarray, dx: float):
        b = problem.boundary
        tol = 1e-9 * dx
        n = x.size
        self.driven_mask = (x <= b.driven_x_max + tol) if b.driven_x_max is not None else np.zeros(n, bool)
        self.ghost_mask = np.zeros(n, bool)
        self.target_y = np.zeros(n)
        if b.copy_rows is not None:
            lo, hi = b.copy_rows
            top = np.max(y[y <= hi + tol])
            below, above = (y < lo - tol), (y > hi + tol)
            self.ghost_mask = (below | above) & ~self.driven_mask
            self.target_y = np.where(below, lo, top)
        self.src = np.zeros(0, np.int64)

    def permute(self, order: np.ndarray) -> None:
        """Follow a reordering of the particles (``new[k] = old[order[k]]``)."""
        self.driven_mask = self.driven_mask[order]
        self.ghost_mask = self.ghost_mask[order]
        self.target_y = self.target_y[order]

    @property
    def movable(self) -> np.ndarray:
        return ~(self.driven_mask | self.ghost_mask)

    @property
    def driven(self) -> np.ndarray:
        return np.flatnonzero(self.driven_mask)

    @property
    def dst(self) -> np.ndarray:
        return np.flatnonzero(self.ghost_mask).astype(np.int64)

    def pair_ghosts(self, x: np.ndarray, y: np.ndarray) -> None:
        """Partner of each ghost: the interior particle nearest to (x_ghost, copy row)."""
        dst = self.dst
        if dst.size == 0:
            return
        interior = np.flatnonzero(self.movable)
        tree = cKDTree(np.column_stack([x[interior], y[interior]]))
        _, k = tree.query(np.column_stack([x[dst], self.target_y[dst]]))
        self.src = interior[k].astype(np.int64)


class SPH(Method):
    """Standard SPH: continuity [E6]/[E7], symmetric momentum [E8], leap-frog [E10].

    Truncated edges are free surfaces (no treatment); particles move with the flow [E4].
    """

    name = "sph"
    #: fitted: layers parallel to the walls of the problem's obstacles [E37]
    layouts = ("regular", "perturbed", "fitted")
    Options = SPHOptions
    #: the option that selects how rigid walls are realised, and its choices (studies read it)
    wall_option = ("sph_wall", WALLS)
    #: the option that selects the momentum-continuity pair across media, and its choices,
    #: the baseline (the standard weights m_j/rho_j^2) first: studies measure the others
    #: against it
    media_option = ("momentum", MEDIA_FORMS)
    style = {"color": "C0", "marker": "o"}
    #: skin of the neighbour list in units of dx [E11]
    skin_factor = 0.05
    #: float64 arrays per particle at the run's peak (fields, rates, set-up temporaries)
    arrays_per_point = 14

    @classmethod
    def bytes_per_point(cls, disc: Discretisation) -> float:
        """float64 arrays per particle plus, per neighbour-list entry (support + skin, in dx),
        its int32 index and its stored float64 ``F_ij``."""
        kernel = get_kernel(cls.Options.from_mapping(dict(disc.options)).kernel)
        radius = kernel.support * (disc.h / disc.dx) + cls.skin_factor
        if not radius < 1e100:  # absurd h: no finite answer, and refused as too big
            return math.inf
        return 8.0 * cls.arrays_per_point + 12.0 * math.pi * (radius + 0.5) ** 2

    @classmethod
    def check(cls, problem: Problem, disc: Discretisation) -> None:
        """Also refuse what the walls cannot realise: material regions beside obstacles,
        obstacle shapes other than half-planes and discs, and the fitted layout without
        obstacles."""
        super().check(problem, disc)
        geo = problem.geometry
        if geo.regions and geo.obstacles:
            raise ValueError(f"method {cls.name!r} does not support material regions together "
                             f"with rigid obstacles (problem {problem.name!r} has both); it "
                             "supports either alone")
        shape_rows(geo)
        if disc.layout == "fitted" and not geo.obstacles:
            raise ValueError(f"the fitted layout follows walls; problem {problem.name!r} has "
                             "none (use regular or perturbed)")

    @classmethod
    def lattice_gradient_symbol(cls, kx, ky, disc: Discretisation) -> np.ndarray:
        """``K(k) = -sum_s dx^2 sin(k.s) F(|s|) s`` over the lattice vectors s in the support:
        the symbol of both [E6] and [E8] linearised on the regular lattice (there
        ``sum_s grad W = 0``, so sum and difference forms agree). ``K -> M k`` as ``k -> 0``."""
        kern = get_kernel(cls.Options.from_mapping(dict(disc.options)).kernel)
        n = int(np.ceil(kern.support * disc.h / disc.dx))
        i = np.arange(-n, n + 1) * disc.dx
        sx, sy = (a.ravel() for a in np.meshgrid(i, i, indexing="ij"))
        r = np.hypot(sx, sy)
        keep = (r > 0) & (r < kern.support * disc.h)
        sx, sy, r = sx[keep], sy[keep], r[keep]
        w = disc.dx**2 * kern.dwdr(r, disc.h) / r
        kx, ky = np.asarray(kx, float), np.asarray(ky, float)
        phase = np.sin(np.multiply.outer(kx, sx) + np.multiply.outer(ky, sy)) * w
        return -np.stack([phase @ sx, phase @ sy])

    @classmethod
    def symbol(cls, kx, ky, disc: Discretisation) -> np.ndarray:
        return cls.lattice_gradient_symbol(kx, ky, disc)

    # -- set-up ---------------------------------------------------------------------------
    def _setup(self) -> None:
        pb, d = self.problem, self.disc
        med = pb.medium
        self.kernel = KERNELS[self.opts.kernel]
        geo = pb.geometry
        on = None  # lattice points kept on a mirror wall
        if not geo.obstacles:
            x, y = regular_lattice(pb.domain, d.dx)
            vol, band = np.full(x.size, d.dx**2), np.zeros(x.size, bool)
        elif d.layout == "fitted":
            cloud, band = fitted(pb.domain, geo, d.dx)
            x, y, vol = cloud.x, cloud.y, cloud.vol
        else:
            x, y, on = cut_lattice(pb.domain, geo, d.dx, self.opts.sph_wall == "mirror")
            vol, band = np.where(on, 0.5 * d.dx**2, d.dx**2), np.zeros(x.size, bool)
        self.bnd = ParticleBoundary(pb, x, y, d.dx)
        if d.layout == "perturbed":
            x0, y0 = x, y
            x, y = (perturb_in_fluid(x, y, self.bnd.movable, d.delta, d.dx, d.seed, geo, on)
                    if geo.obstacles else perturb(x, y, self.bnd.movable, d.delta, d.dx, d.seed))
            if geo.regions:  # no particle is perturbed into another medium
                x, y = ParticleMedia.keep_sides(geo, med, x0, y0, x, y)
        # cell order gives memory locality in the pair loops
        order = cell_order(x, y, self.kernel.support * d.h)
        x, y = np.ascontiguousarray(x[order]), np.ascontiguousarray(y[order])
        vol, band = vol[order], band[order]
        self.bnd.permute(order)
        self.bnd.pair_ghosts(x, y)
        self.n_fluid = x.size
        self.walls = self._wall_particles(x, y, vol) if geo.obstacles else None
        if self.walls is not None:
            x = np.concatenate([x, self.walls.x0])
            y = np.concatenate([y, self.walls.y0])
            vol = np.concatenate([vol, self._wall_vol])
        self._driven, self._src, self._dst = self.bnd.driven, self.bnd.src, self.bnd.dst
        # rates only where the boundaries do not overwrite them (ghosts are half a plane wave)
        self._active = np.flatnonzero(self.bnd.movable).astype(np.int64)
        self.x, self.y = x, y
        n = x.size
        e0 = self._exact(x, y, 0.0)
        self.rho = np.ascontiguousarray(e0.rho)
        self.u, self.v = np.ascontiguousarray(e0.u), np.ascontiguousarray(e0.v)
        self.drho = np.zeros(n)
        self.vol, self.pterm = np.zeros(n), np.zeros(n)
        self.acc = np.zeros((2, n))  # one array: csph's pass is near numba's argument limit
        self.ax, self.ay = self.acc
        with timed(self.timings, "neighbour"):
            self.nl = NeighbourList(x, y, self.kernel.support * d.h, self.skin_factor * d.dx)
        if band.any():  # the fitted layout's blend band: volumes from the number density
            self._blend_volumes(vol, np.flatnonzero(band).astype(np.int64))
        self.media = None
        if geo.regions or self.opts.momentum != "standard":
            self.media = ParticleMedia(*ParticleMedia.classify(geo, med, x, y),
                                       self.opts.momentum, self.opts.continuity == "rho")
            self.mass = self.media.rho0 * vol
            self._inv_mass = 1.0 / self.mass
        else:
            self.mass = med.rho0 * vol if geo.obstacles else np.full(n, med.rho0 * d.dx**2)
        self._on_rebuild()
        self._walls_density()
        self._walls_velocity()
        # [E10] Euler half step: u^{1/2} = u^0 + dt/2 a(rho'^0, x^0)
        self._acceleration()
        sph_ops.kick(self.u, self.v, self.ax, self.ay, 0.5 * d.dt)
        self._impose_velocity(0.5 * d.dt)
        self.info = {"n_points": int(self.n_fluid), "mean_neighbours": self.nl.mean_neighbours,
                     "pairs": int(self.nl.offsets[-1]), "n_driven": int(self._driven.size),
                     "n_copied": int(self._dst.size)}
        if self.walls is not None:
            self.info["n_wall"] = self.walls.size
        if self.walls is not None or self.media is not None:
            self._energy0 = self.energy()

    def _wall_particles(self, x: np.ndarray, y: np.ndarray, vol: np.ndarray) -> Walls:
        """The walls of the option ``sph_wall`` for the fluid particles (x, y); their volumes
        in ``_wall_vol`` (a ghost has its fluid particle's)."""
        pb, d = self.problem, self.disc
        geo = pb.geometry
        reach = self.kernel.support * d.h + self.skin_factor * d.dx
        if self.opts.sph_wall == "mirror":
            src, of = mirror_sources(geo, x, y, reach)
            gx, gy = np.empty(src.size), np.empty(src.size)
            for i, ob in enumerate(geo.obstacles):
                sel = of == i
                gx[sel], gy[sel] = ob.shape.mirror(x[src[sel]], y[src[sel]])
            cloud = Cloud(gx, gy, vol[src], of)
        else:
            cloud = wall_layers(pb.domain, geo, d.dx, reach, d.layout == "fitted")
            src = None
        order = cell_order(cloud.x, cloud.y, self.kernel.support * d.h) if cloud.x.size else \
            np.zeros(0, np.int64)
        cloud = cloud.take(order)
        self._wall_vol = cloud.vol
        return Walls(self.opts.sph_wall, geo, x.size, cloud, None if src is None else src[order])

    def _blend_volumes(self, vol: np.ndarray, band: np.ndarray) -> None:
        """``V_i = dx^2 S_lattice / S_i`` in the blend band, ``S_i = sum_j W_ij`` over every
        particle (walls included) and ``S_lattice`` its value on the regular lattice, so that
        the estimate is dx^2 where the layout is regular [E37]; ghosts take their fluid
        particle's new volume."""
        d = self.disc
        s = np.empty(band.size)
        wall_ops.kernel_sums(self.x, self.y, self.nl.offsets, self.nl.nbrs, self.kernel.kid,
                             d.h, band, s)
        vol[band] = d.dx**2 * lattice_kernel_sum(self.kernel, d.h, d.dx) / s
        if self.walls is not None and self.walls.kind == "mirror":
            vol[self.walls.idx] = vol[self.walls.src]

    def _walls_density(self) -> None:
        if self.walls is not None:
            self.walls.density(self.x, self.y, self.rho, self.nl, self.kernel.kid, self.disc.h)

    def _walls_velocity(self) -> None:
        if self.walls is not None:
            self.walls.velocity(self.x, self.y, self.u, self.v, self.nl, self.kernel.kid,
                                self.disc.h)

    def _on_rebuild(self) -> None:
        """Quantities that live with the neighbour list: ``F_ij`` per entry (8 B a pair,
        written by each momentum pass, read by the next continuity pass); csph adds its
        matrices."""
        self.fpair = np.zeros(int(self.nl.offsets[-1]))

    # -- the two rates: the physics a subclass may replace ---------------------------------
    def _continuity(self) -> None:
        """drho = D(u, x) [E6]/[E7]; uses vol and F_ij from the last :meth:`_acceleration`
        (same rho', same positions)."""
        med, m = self.problem.medium, self.media
        if m is None:
            sph_ops.continuity_rate(self.x, self.y, self.u, self.v, self.rho, self.vol,
                                    self.nl.offsets, self.nl.nbrs, self.fpair, med.rho0,
                                    self.opts.continuity == "rho", self._active, self.drho)
        else:  # [E51]: out_i = dens_i * sum_j w_j u_ij . grad_i W_ij
            sph_ops.continuity_rate(self.x, self.y, self.u, self.v, m.dens,
                                    m.continuity_volume(self.vol), self.nl.offsets, self.nl.nbrs,
                                    self.fpair, 0.0, True, self._active, self.drho)

    def _acceleration(self) -> None:
        """(ax, ay) = a(rho', x) [E8]; refreshes the per-particle terms for rho' and F_ij."""
        d, med, m = self.disc, self.problem.medium, self.media
        if m is None:
            sph_ops.particle_terms(self.rho, self.mass, med.rho0, med.c0**2, self.vol,
                                   self.pterm)
            sph_ops.acceleration(self.x, self.y, self.pterm, self.mass, self.nl.offsets,
                                 self.nl.nbrs, self.kernel.kid, d.h, self._active, self.fpair,
                                 self.ax, self.ay)
            return
        m.terms(self.rho, self.mass, self.vol, self.pterm)
        sph_ops.acceleration(self.x, self.y, self.pterm, m.momentum_mass(self.mass),
                             self.nl.offsets, self.nl.nbrs, self.kernel.kid, d.h, self._active,
                             self.fpair, self.ax, self.ay)
        if m.number_density:
            sph_ops.scale_rows(self.ax, self.ay, self._inv_mass, self._active)

    # -- boundaries -----------------------------------------------------------------------
    def _impose_density(self, t: float) -> None:
        dr = self._driven
        if dr.size:
            self.rho[dr] = self._exact(self.x[dr], self.y[dr], t).rho
        sph_ops.copy_from(self.rho, self._src, self._dst)

    def _impose_velocity(self, t: float, u: np.ndarray | None = None,
                         v: np.ndarray | None = None) -> None:
        u = self.u if u is None else u
        v = self.v if v is None else v
        dr = self._driven
        if dr.size:
            e = self._exact(self.x[dr], self.y[dr], t)
            u[dr], v[dr] = e.u, e.v
        sph_ops.copy_from(u, self._src, self._dst)
        sph_ops.copy_from(v, self._src, self._dst)

    # -- time stepping --------------------------------------------------------------------
    def _step(self) -> None:
        """rho'^{n+1} = rho'^n + dt D(u^{n+1/2}, x^n); x^{n+1} = x^n + dt u^{n+1/2};
        u^{n+3/2} = u^{n+1/2} + dt a(rho'^{n+1}, x^{n+1})  [E10]."""
        dt = self.disc.dt
        self._walls_velocity()
        self._continuity()
        sph_ops.drift(self.x, self.y, self.rho, self.u, self.v, self.drho, dt)
        if self.walls is not None:
            self.walls.place(self.x, self.y)
        self.step += 1
        t1 = self.step * dt
        self._impose_density(t1)
        if self.nl.stale(self.x, self.y):
            # acoustic displacements are tiny: a stale list usually means a blow-up
            self._check_finite(self.rho * self._c2(self.rho.size))
            with timed(self.timings, "neighbour"):
                self.nl.build(self.x, self.y)
            self._on_rebuild()
        self._walls_density()
        self._acceleration()
        sph_ops.kick(self.u, self.v, self.ax, self.ay, dt)
        self._impose_velocity(t1 + 0.5 * dt)

    def _advance(self, n: int) -> None:
        for _ in range(n):
            self._step()

    def _max_pressure(self) -> float:
        if self.media is not None:
            return sph_ops.max_abs_product(self.rho, self.media.c2)
        return sph_ops.max_abs(self.rho) * self.problem.medium.c0**2

    def _c2(self, n: int) -> np.ndarray | float:
        """c0^2 of the first n particles (one number in a single medium)."""
        return self.problem.medium.c0**2 if self.media is None else self.media.c2[:n]

    def _rho0(self, n: int) -> np.ndarray | float:
        return self.problem.medium.rho0 if self.media is None else self.media.rho0[:n]

    def _after_advance(self) -> None:
        self.info["neighbour_builds"] = self.nl.builds
        if self.walls is not None or self.media is not None:  # walls', interfaces' energy
            self.info["energy_rel"] = self.energy() / self._energy0

    def fields(self) -> Fields:
        """Fields of the fluid particles at t_n with synchronised velocities
        ``u^n = u^{n+1/2} - dt/2 a^n`` [E10] (wall particles are not part of the answer)."""
        dt, c0, nf = self.disc.dt, self.problem.medium.c0, self.n_fluid
        tn = self.step * dt
        u = self.u - 0.5 * dt * self.ax
        v = self.v - 0.5 * dt * self.ay
        self._impose_velocity(tn, u, v)
        u, v = u[:nf], v[:nf]
        x, y = self.x[:nf].copy(), self.y[:nf].copy()
        p = self.rho[:nf] * (c0**2 if self.media is None else self.media.c2[:nf])
        return Fields(step=self.step, t=tn, p=Samples(x, y, tn, p), u=Samples(x, y, tn, u),
                      v=Samples(x, y, tn, v), rho=Samples(x, y, tn, self.rho[:nf].copy()))

    _probe: KernelProbe | None = None

    def probe(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """p' at the points by the corrected kernel interpolation [E42] over the fluid
        particles (exact for linear fields), volumes ``m_j/rho_j``, at t_n."""
        nf, med = self.n_fluid, self.problem.medium
        if self._probe is None or not self._probe.matches(x, y):
            self._probe = KernelProbe(self.kernel, self.disc.h, self.x[:nf], self.y[:nf], x, y,
                                      self.skin_factor * self.disc.dx)
        n = self.x.size
        return self._probe(self.x, self.y, self.mass, self.rho, self._rho0(n), self._c2(n))

    def energy(self) -> float:
        """Acoustic energy of the fluid ``sum V_i (p'_i^2/(2 rho0 c0^2) + rho0 |u_i|^2/2)`` at
        t_n (synchronised velocities), what the adjoint pair [E6]/[E8] conserves up to O(dt^2)."""
        nf = self.n_fluid
        f = self.fields()
        rho0, c2 = self._rho0(nf), self._c2(nf)
        vol = self.mass[:nf] / (rho0 + self.rho[:nf])
        return float(np.sum(vol * (f.p.values**2 / (2 * rho0 * c2)
                                   + 0.5 * rho0 * (f.u.values**2 + f.v.values**2))))

    def momentum(self) -> np.ndarray:
        """Total momentum of the fluid ``sum m_i u_i`` at the half step (what [E8] conserves
        exactly without walls)."""
        nf = self.n_fluid
        return np.array([np.sum(self.mass[:nf] * self.u[:nf]),
                         np.sum(self.mass[:nf] * self.v[:nf])])

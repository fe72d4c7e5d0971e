"""Yee staggered-grid FDTD [E17]-[E19], and its fourth-order staggered form (2,4)
[E64]-[E67], behind the Method interface."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from problems.base import Problem

from . import ops as fdtd_ops
from . import ops4
from .cutcell import (WallFractions, conformal_fractions, effective_volume, open_grid,
                      staircase_fractions)
from .media import CellMedia, cell_media
from ..base import Discretisation, Fields, Method, Samples
from ..options import MethodOptions, option

WALLS = ("conformal", "staircase")
ORDERS = (2, 4)
TIMES = ("leapfrog", "dablain")
#: ``max |K| dx`` of the staggered difference of each order over the Brillouin zone [E67]:
#: at k = (pi, pi)/dx, ``2 sqrt(2)`` for Yee, ``(9/4 + 1/12) sqrt(2) = 7 sqrt(2)/3`` for (2,4)
K_MAX_DX = {2: 2.0 * math.sqrt(2.0), 4: 7.0 * math.sqrt(2.0) / 3.0}
#: the largest stable ``omega_s dt`` of each time update [E67]: leap-frog 2; the correction of
#: [E66] keeps ``w2 (1 - w2/12)`` in [0, 4] while ``w2 <= 12``
STABLE_W = {"leapfrog": 2.0, "dablain": math.sqrt(12.0)}


@dataclass(frozen=True)
class FDTDOptions(MethodOptions):
    """Options of the Yee FDTD."""

    fdtd_wall: str = option("conformal", "how FDTD realises rigid obstacles: conformal cut "
                            "cells [E33] or staircased cells [E32] (docs/wall-fdtd.md)",
                            choices=WALLS)
    fdtd_order: int = option(2, "FDTD spatial order: 2 (Yee [E17]-[E18]) or 4 (staggered "
                             "(2,4), Levander 1988 [E64]-[E65]; docs/fdtd-order4.md) (one of: "
                             "2, 4; default 2)", type=int)
    fdtd_time: str = option("leapfrog", "FDTD time update: leapfrog, or dablain (fourth order "
                            "in time by the modified-equation correction, Dablain 1986 [E66])",
                            choices=TIMES)

    def validate(self) -> None:
        super().validate()
        if self.fdtd_order not in ORDERS:  # an int: the choices machinery names strings
            raise ValueError(f"unknown --fdtd-order {self.fdtd_order!r}; valid choices: "
                             f"{', '.join(map(str, ORDERS))}")


def side_row_pairs(y: np.ndarray, copy_rows: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray]:
    """Indices (src, dst) of lattice rows: rows below y_lo copy the row at y_lo, rows above
    y_hi copy the top interior row (largest y <= y_hi) ([E20])."""
    if copy_rows is None:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo, hi = copy_rows
    tol = 1e-9 * (y[1] - y[0])
    interior = np.flatnonzero((y >= lo - tol) & (y <= hi + tol))
    bottom, top = interior[0], interior[-1]
    below = np.flatnonzero(y < lo - tol)
    above = np.flatnonzero(y > hi + tol)
    src = np.concatenate([np.full(below.size, bottom), np.full(above.size, top)]).astype(np.int64)
    dst = np.concatenate([below, above]).astype(np.int64)
    return src, dst


class FDTD(Method):
    """Yee scheme: p' at cell centres (integer times), u, v on faces (half times).

    Cell centres sit on the problem's lattice ``i*dx``. Edges of the medium are rigid walls.
    A driven region (``x <= driven_x_max``) takes the exact p' at integer and the exact u at
    half times every step; copied side rows copy p' and u of their partner row.

    Rigid obstacles of ``problem.geometry`` are realised by the weighted scheme [E33] with the
    fractions of ``fdtd_wall`` (conformal cut cells or staircased cells, [E32]-[E34]), material
    regions by per-cell media in the same scheme [E50]; without either the plain Yee kernels
    run, untouched.
    """

    name = "fdtd"
    #: the option that selects how rigid walls are realised, and its choices (studies read it)
    wall_option = ("fdtd_wall", WALLS)
    layouts = ("regular",)
    Options = FDTDOptions
    style = {"color": "C2", "marker": "^"}
    family = "grid"
    #: the grid at its best [E64]-[E66]: the forms a comparison runs beside the default (2,2)
    best_forms = ({"fdtd_order": 4}, {"fdtd_order": 4, "fdtd_time": "dablain"})
    #: line styles of those forms where studies show them as schemes of their own
    scheme_styles = {"fdtd4": {"color": "C8", "marker": "v"},
                     "fdtd4-dablain": {"color": "C9", "marker": "P"},
                     "fdtd-dablain": {"color": "C7", "marker": "x"}}

    @classmethod
    def scheme_label(cls, options: dict) -> str:
        """``fdtd`` (Yee), ``fdtd4`` ((2,4) leap-frog), ``fdtd4-dablain``, ``fdtd-dablain``."""
        order = int(options.get("fdtd_order") or 2)
        time = options.get("fdtd_time") or "leapfrog"
        name = cls.name + ("4" if order == 4 else "")
        return name if time == "leapfrog" else f"{name}-{time}"

    @classmethod
    def bytes_per_point(cls, disc: Discretisation) -> float:
        """p, u, v, their coordinate meshes and set-up temporaries: 16 float64 per cell."""
        return 8.0 * 16

    @classmethod
    def cfl_limit(cls, disc: Discretisation) -> float:
        """[E19], [E67]: ``C <= stable_w / max|K| dx``: Yee leap-frog ``1/sqrt(2)``, (2,4)
        leap-frog ``6/(7 sqrt(2))``, with the time correction ``sqrt(6)/2`` and ``3 sqrt(6)/7``."""
        o = cls.Options.from_mapping(dict(disc.options))
        return STABLE_W[o.fdtd_time] / K_MAX_DX[o.fdtd_order]

    @classmethod
    def symbol(cls, kx, ky, disc: Discretisation) -> np.ndarray:
        """Staggered central differences [E17]-[E18]: ``K_a = (2/dx) sin(k_a dx/2)``; of
        fourth order [E64]: ``(2/dx) (9/8 sin(k_a dx/2) - 1/24 sin(3 k_a dx/2))``."""
        k = 0.5 * disc.dx * np.stack([np.asarray(kx), np.asarray(ky)])
        if cls.Options.from_mapping(dict(disc.options)).fdtd_order == 2:
            return 2.0 / disc.dx * np.sin(k)
        return 2.0 / disc.dx * (9.0 / 8.0 * np.sin(k) - 1.0 / 24.0 * np.sin(3.0 * k))

    @classmethod
    def time_symbol(cls, w2, disc: Discretisation):
        """The fully discrete scheme is a leap-frog in which ``(omega_s dt)^2`` (``w2``,
        ``omega_s = c0 |K|``) is replaced by this: ``sin^2(omega dt/2) = time_symbol/4``.
        Leap-frog: ``w2``; with the correction of [E66]: ``w2 (1 - w2/12)``."""
        if cls.Options.from_mapping(dict(disc.options)).fdtd_time == "leapfrog":
            return w2
        return w2 * (1.0 - w2 / 12.0)

    @classmethod
    def stable_w(cls, disc: Discretisation) -> float:
        """The largest ``omega_s dt`` the time update is stable for [E67]."""
        return STABLE_W[cls.Options.from_mapping(dict(disc.options)).fdtd_time]

    def _setup(self) -> None:
        pb, d = self.problem, self.disc
        med = pb.medium
        xc, yc = pb.domain.lattice(d.dx)
        self.xc, self.yc = xc, yc
        self.xf = np.concatenate([xc - 0.5 * d.dx, [xc[-1] + 0.5 * d.dx]])
        self.yf = np.concatenate([yc - 0.5 * d.dx, [yc[-1] + 0.5 * d.dx]])
        self.P = np.meshgrid(xc, yc, indexing="ij")
        self.U = np.meshgrid(self.xf, yc, indexing="ij")
        self.V = np.meshgrid(xc, self.yf, indexing="ij")
        t_half = -0.5 * d.dt
        self.p = np.ascontiguousarray(self._exact(*self.P, 0.0).p)
        self.u = np.ascontiguousarray(self._exact(*self.U, t_half).u)
        self.v = np.ascontiguousarray(self._exact(*self.V, t_half).v)
        self.u[0, :] = self.u[-1, :] = 0.0  # rigid walls
        self.v[:, 0] = self.v[:, -1] = 0.0
        self.cu = d.dt / (med.rho0 * d.dx)
        self.cp = med.rho0 * med.c0**2 * d.dt / d.dx
        self.copy_src, self.copy_dst = side_row_pairs(yc, pb.boundary.copy_rows)
        xd = pb.boundary.driven_x_max
        self.driven_cells = np.flatnonzero(xc <= xd + 1e-9 * d.dx) if xd is not None else np.zeros(0, int)
        self.driven_faces = np.flatnonzero(self.xf <= xd + 1e-9 * d.dx) if xd is not None else np.zeros(0, int)
        self.info = {"n_points": int(self.p.size), "nx": int(xc.size), "ny": int(yc.size),
                     "n_solid_cells": 0, "n_cut_cells": 0}
        self.walls: WallFractions | None = None
        geo = pb.geometry
        self.media: CellMedia | None = cell_media(geo, med, xc, yc, d.dx) if geo.regions else None
        self.weighted = bool(geo.obstacles or geo.regions)
        self.order, self.dablain = self.opts.fdtd_order, self.opts.fdtd_time == "dablain"
        if self.weighted:
            self._setup_weighted()
        if self.order == 4 or self.dablain:
            self._setup_order4()
        if self.weighted:
            self._energy0 = self.energy()

    def _setup_weighted(self) -> None:
        """The weighted scheme [E33] for obstacles (fractions [E34]; removed cells start and
        stay at p = 0, closed faces at u = 0) and per-cell media [E50]:
        ``gu = dt/(rho_face dx)`` on open faces, ``cpv = K dt/(V_eff dx)`` on fluid cells."""
        pb, d = self.problem, self.disc
        med = pb.medium
        if not pb.geometry.obstacles:
            w = open_grid(self.xc.size, self.yc.size)
        elif self.opts.fdtd_wall == "staircase":
            w = staircase_fractions(pb.geometry, self.xc, self.yc)
        else:
            w = conformal_fractions(pb.geometry, self.xc, self.yc, d.dx)
        if pb.geometry.obstacles:
            self.walls = w
        ev = effective_volume(w)
        self.Veff = np.ascontiguousarray(ev.V_eff)
        self.Au, self.Av = np.ascontiguousarray(w.Au), np.ascontiguousarray(w.Av)
        m = self.media
        if m is None:
            self.gu = np.where(w.Au > 0, self.cu, 0.0)
            self.gv = np.where(w.Av > 0, self.cu, 0.0)
            cp = self.cp
        else:
            self.gu = np.where(w.Au > 0, d.dt / (m.rho_u * d.dx), 0.0)
            self.gv = np.where(w.Av > 0, d.dt / (m.rho_v * d.dx), 0.0)
            cp = m.K * d.dt / d.dx
        # cp / V_eff: cp itself where V_eff = 1, so the regular cells' update is Yee's
        self.cpv = np.where(w.fluid, cp / np.where(w.fluid, self.Veff, 1.0), 0.0)
        self.p[~w.fluid] = 0.0
        self.u[w.Au == 0] = 0.0
        self.v[w.Av == 0] = 0.0
        self.regular = _regular_cells(w, self.Veff, m)
        if self.walls is not None:
            self.info.update({"fdtd_wall": self.opts.fdtd_wall, "n_solid_cells": w.n_solid,
                              "n_cut_cells": w.n_cut, "n_bounded_cells": ev.n_bounded,
                              "n_donor_cells": ev.n_donors, "volume_excess": ev.excess})

    def _setup_order4(self) -> None:
        """(2,4) [E65]: the masks (1 where the row's five cells, two each side, are regular
        cells of one medium: never within two cells of the domain's edge, a solid, a cut cell
        or an interface) as per-face and per-cell taps; work arrays of [E66]."""
        nx, ny = self.p.shape
        if not self.weighted:  # (2,2) with the time correction: mask 0, Yee's taps
            mx = _inner(nx) * float(self.order == 4)
            my = _inner(ny) * float(self.order == 4)
            self.fx, self.fy = ops4.face_taps(mx), ops4.face_taps(my)
            self.cx, self.cy = ops4.cell_taps(mx), ops4.cell_taps(my)
            fallback = ~(mx[:, None] * my[None, :]).astype(bool) if self.order == 4 else None
        elif self.order == 4:
            self.sx = _row_mask(self.regular, _inner(nx)[:, None])
            self.sy = _row_mask(self.regular.T, _inner(ny)[:, None]).T.copy()
            fallback = (self.cpv > 0) & ((self.sx == 0) | (self.sy == 0))
        else:
            self.sx = self.sy = np.zeros((nx, ny))
            fallback = None
        self.info["n_fallback_cells"] = 0 if fallback is None else int(np.count_nonzero(fallback))
        self.tu, self.tv = np.zeros_like(self.u), np.zeros_like(self.v)
        self.ph = np.zeros_like(self.p)

    @property
    def four(self) -> bool:
        """Whether the (2,4) kernels run: fourth order in space, or the time correction."""
        return self.order == 4 or self.dablain

    def _velocity(self, u: np.ndarray, v: np.ndarray, p: np.ndarray | None = None) -> None:
        p = self.p if p is None else p
        if self.four:
            if not self.weighted:
                ops4.velocity4(p, u, v, self.cu, self.fx, self.fy, 1.0)
            else:
                ops4.velocity4_walls(p, u, v, self.gu, self.gv, self.sx, self.sy, 1.0)
        elif not self.weighted:
            fdtd_ops.update_velocity(p, u, v, self.cu)
        else:
            fdtd_ops.update_velocity_walls(p, u, v, self.gu, self.gv)

    def _pressure(self) -> None:
        if self.four:
            if not self.weighted:
                ops4.pressure4(self.p, self.p, self.u, self.v, self.cp, self.cx, self.cy, 1.0)
            else:
                ops4.pressure4_walls(self.p, self.p, self.u, self.v, self.Au, self.Av,
                                     self.cpv, self.sx, self.sy, 1.0)
        elif not self.weighted:
            fdtd_ops.update_pressure(self.p, self.u, self.v, self.cp)
        else:
            fdtd_ops.update_pressure_walls(self.p, self.u, self.v, self.Au, self.Av, self.cpv)

    def _hat(self) -> np.ndarray:
        """The pressure the velocity update reads: ``p``, or with [E66] ``p + dt^2/12 M p``
        (into the work array ``ph``)."""
        if not self.dablain:
            return self.p
        if not self.weighted:
            ops4.velocity4(self.p, self.tu, self.tv, self.cu, self.fx, self.fy, 0.0)
            ops4.pressure4(self.ph, self.p, self.tu, self.tv, self.cp, self.cx, self.cy,
                           1.0 / 12.0)
        else:
            ops4.velocity4_walls(self.p, self.tu, self.tv, self.gu, self.gv, self.sx, self.sy,
                                 0.0)
            ops4.pressure4_walls(self.ph, self.p, self.tu, self.tv, self.Au, self.Av, self.cpv,
                                 self.sx, self.sy, 1.0 / 12.0)
        return self.ph

    def _driven_step(self) -> None:
        """One step with the driven region imposed: u at t_{n+1/2} before p uses it, p at t_{n+1}."""
        dt = self.disc.dt
        self._velocity(self.u, self.v, self._hat())
        f = self.driven_faces
        self.u[f, :] = self._exact(self.U[0][f, :], self.U[1][f, :], (self.step + 0.5) * dt).u
        fdtd_ops.copy_rows(self.u, self.copy_src, self.copy_dst)
        self._pressure()
        i = self.driven_cells
        self.p[i, :] = self._exact(self.P[0][i, :], self.P[1][i, :], (self.step + 1) * dt).p
        fdtd_ops.copy_rows(self.p, self.copy_src, self.copy_dst)
        self.step += 1

    def _advance(self, n: int) -> None:
        if self.driven_cells.size > 0:
            for _ in range(n):
                self._driven_step()
        elif self.four and not self.weighted:
            ops4.steps4(self.p, self.u, self.v, self.cu, self.cp, self.fx, self.fy, self.cx,
                        self.cy, n, self.copy_src, self.copy_dst, self.dablain, self.tu, self.tv,
                        self.ph)
            self.step += n
        elif self.four:
            ops4.steps4_walls(self.p, self.u, self.v, self.gu, self.gv, self.Au, self.Av,
                              self.cpv, self.sx, self.sy, n, self.copy_src, self.copy_dst,
                              self.dablain, self.tu, self.tv, self.ph)
            self.step += n
        elif not self.weighted:
            fdtd_ops.yee_steps(self.p, self.u, self.v, self.cu, self.cp, n, self.copy_src,
                               self.copy_dst)
            self.step += n
        else:
            fdtd_ops.yee_steps_walls(self.p, self.u, self.v, self.gu, self.gv, self.Au, self.Av,
                                     self.cpv, n, self.copy_src, self.copy_dst)
            self.step += n

    def _max_pressure(self) -> float:
        return float(np.max(np.abs(self.p))) if self.p.size else 0.0

    def _after_advance(self) -> None:
        if self.weighted:  # what the walls do to the energy (exact: 1 to round-off)
            self.info["energy_rel"] = self.energy() / self._energy0

    def fields(self) -> Fields:
        """Current fields: p', rho' at cell centres (t_n); u, v on faces at t_n - dt/2."""
        dt, c0 = self.disc.dt, self.problem.medium.c0
        tn = self.step * dt
        th = tn - 0.5 * dt
        P = Samples(self.P[0].ravel(), self.P[1].ravel(), tn, self.p.ravel().copy())
        return Fields(step=self.step, t=tn, p=P,
                      u=Samples(self.U[0].ravel(), self.U[1].ravel(), th, self.u.ravel().copy()),
                      v=Samples(self.V[0].ravel(), self.V[1].ravel(), th, self.v.ravel().copy()),
                      rho=Samples(P.x, P.y, tn, P.values / (c0**2 if self.media is None
                                                            else self.media.c2.ravel())))

    def probe(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """p' at the points by bilinear interpolation of the cell-centred pressure [E42] (exact
        for linear fields); with obstacles, solid cells drop out and the fluid cells' weights
        are renormalised."""
        x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
        d = self.disc.dx
        xc, yc = self.xc, self.yc
        if np.any((x < xc[0]) | (x > xc[-1]) | (y < yc[0]) | (y > yc[-1])):
            raise ValueError(f"probe points must lie within the cell centres' box "
                             f"[{xc[0]:g}, {xc[-1]:g}] x [{yc[0]:g}, {yc[-1]:g}]")
        fx, fy = (x - xc[0]) / d, (y - yc[0]) / d
        i = np.clip(np.floor(fx).astype(np.int64), 0, xc.size - 2)
        j = np.clip(np.floor(fy).astype(np.int64), 0, yc.size - 2)
        tx, ty = fx - i, fy - j
        w = np.stack([(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty])
        ii = np.stack([i, i + 1, i, i + 1])
        jj = np.stack([j, j, j + 1, j + 1])
        if self.walls is not None:
            w = w * self.walls.fluid[ii, jj]
            total = w.sum(axis=0)
            if np.any(total == 0):
                raise ValueError("a probe point has no fluid cell among its four neighbours")
            w = w / total
        return np.sum(w * self.p[ii, jj], axis=0)

    def energy(self) -> float:
        """Discrete energy the Yee scheme conserves exactly (with rigid walls, no driving):
        ``E^n = |p^n|^2/(2 rho0 c0^2) + rho0/2 u^{n-1/2} . u^{n+1/2}`` times the cell area.
        With obstacles or media, the weighted energy of [E33], [E50]:
        ``dx^2 [sum V_eff p^2/(2 K) + 1/2 sum rho_f A_f u^{n-1/2} u^{n+1/2}]``; (2,4) keeps
        the same [E65]; with the time correction ``p^2`` becomes ``p p_hat`` [E66]."""
        med = self.problem.medium
        u1, v1 = self.u.copy(), self.v.copy()
        ph = self._hat()
        self._velocity(u1, v1, ph)
        pp = self.p * ph if self.dablain else self.p**2
        if not self.weighted:
            kin = 0.5 * med.rho0 * (np.sum(self.u * u1) + np.sum(self.v * v1))
            pot = np.sum(pp) / (2 * med.rho0 * med.c0**2)
        elif self.media is None:
            kin = 0.5 * med.rho0 * (np.sum(self.Au * self.u * u1) + np.sum(self.Av * self.v * v1))
            pot = np.sum(self.Veff * pp) / (2 * med.rho0 * med.c0**2)
        else:
            m = self.media
            kin = 0.5 * (np.sum(m.rho_u * self.Au * self.u * u1)
                         + np.sum(m.rho_v * self.Av * self.v * v1))
            pot = np.sum(self.Veff * pp / (2 * m.K))
        return float((kin + pot) * self.disc.dx**2)


def _inner(n: int) -> np.ndarray:
    """Cells at least two from either end of a row of n: where the wide stencil fits."""
    i = np.arange(n)
    return (i >= 2) & (i <= n - 3)


def _row_mask(regular: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """1.0 where the cell and the two cells each side of it along axis 0 are regular (and the
    cell is inner), else 0.0."""
    ok = regular.copy()
    for k in (1, 2):
        ok[k:] &= regular[:-k]
        ok[:-k] &= regular[k:]
        ok[:k] = False
        ok[-k:] = False
    return (ok & inner).astype(float)


def _regular_cells(w: WallFractions, veff: np.ndarray, media: CellMedia | None) -> np.ndarray:
    """Whole fluid cells with four whole open faces and, with media, one medium over the
    cell's and its faces' squares (equal face densities, K = rho c0^2 of that density)."""
    ok = (w.V == 1.0) & (veff == 1.0) & (w.Au[:-1] == 1.0) & (w.Au[1:] == 1.0) \
        & (w.Av[:, :-1] == 1.0) & (w.Av[:, 1:] == 1.0)
    if media is not None:
        r = media.rho_u[:-1]
        same = (media.rho_u[1:] == r) & (media.rho_v[:, :-1] == r) & (media.rho_v[:, 1:] == r)
        ok &= same & np.isclose(media.K, r * media.c2, rtol=1e-12, atol=0.0)
    return ok

"""Yee staggered-grid FDTD [E17]-[E19] behind the Method interface."""
from __future__ import annotations

import math

import numpy as np


from . import ops as fdtd_ops
from ..base import Discretisation, Fields, Method, Samples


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
    """

    name = "fdtd"
    layouts = ("regular",)
    style = {"color": "C2", "marker": "^"}
    family = "grid"

    @classmethod
    def bytes_per_point(cls, disc: Discretisation) -> float:
        """p, u, v, their coordinate meshes and set-up temporaries: 16 float64 per cell."""
        return 8.0 * 16

    @classmethod
    def cfl_limit(cls, disc: Discretisation) -> float:
        """[E19]: ``c0 dt sqrt(2)/dx <= 1`` on square cells."""
        return 1.0 / math.sqrt(2.0)

    @classmethod
    def symbol(cls, kx, ky, disc: Discretisation) -> np.ndarray:
        """Staggered central differences [E17]-[E18]: ``K_a = (2/dx) sin(k_a dx/2)``."""
        return 2.0 / disc.dx * np.sin(0.5 * disc.dx * np.stack([np.asarray(kx), np.asarray(ky)]))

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
        e0 = pb.exact(*self.P, 0.0)
        self.p = np.ascontiguousarray(e0.p)
        t_half = -0.5 * d.dt
        self.u = np.ascontiguousarray(pb.exact(*self.U, t_half).u)
        self.v = np.ascontiguousarray(pb.exact(*self.V, t_half).v)
        self.u[0, :] = self.u[-1, :] = 0.0  # rigid walls
        self.v[:, 0] = self.v[:, -1] = 0.0
        self.cu = d.dt / (med.rho0 * d.dx)
        self.cp = med.rho0 * med.c0**2 * d.dt / d.dx
        self.copy_src, self.copy_dst = side_row_pairs(yc, pb.boundary.copy_rows)
        xd = pb.boundary.driven_x_max
        self.driven_cells = np.flatnonzero(xc <= xd + 1e-9 * d.dx) if xd is not None else np.zeros(0, int)
        self.driven_faces = np.flatnonzero(self.xf <= xd + 1e-9 * d.dx) if xd is not None else np.zeros(0, int)
        self.info = {"n_points": int(self.p.size), "nx": int(xc.size), "ny": int(yc.size)}

    def _driven_step(self) -> None:
        """One step with the driven region imposed: u at t_{n+1/2} before p uses it, p at t_{n+1}."""
        pb, dt = self.problem, self.disc.dt
        fdtd_ops.update_velocity(self.p, self.u, self.v, self.cu)
        f = self.driven_faces
        self.u[f, :] = pb.exact(self.U[0][f, :], self.U[1][f, :], (self.step + 0.5) * dt).u
        fdtd_ops.copy_rows(self.u, self.copy_src, self.copy_dst)
        fdtd_ops.update_pressure(self.p, self.u, self.v, self.cp)
        i = self.driven_cells
        self.p[i, :] = pb.exact(self.P[0][i, :], self.P[1][i, :], (self.step + 1) * dt).p
        fdtd_ops.copy_rows(self.p, self.copy_src, self.copy_dst)
        self.step += 1

    def _advance(self, n: int) -> None:
        if self.driven_cells.size > 0:
            for _ in range(n):
                self._driven_step()
        else:
            fdtd_ops.yee_steps(self.p, self.u, self.v, self.cu, self.cp, n, self.copy_src,
                               self.copy_dst)
            self.step += n

    def _max_pressure(self) -> float:
        return float(np.max(np.abs(self.p))) if self.p.size else 0.0

    def fields(self) -> Fields:
        """Current fields: p', rho' at cell centres (t_n); u, v on faces at t_n - dt/2."""
        dt, c0 = self.disc.dt, self.problem.medium.c0
        tn = self.step * dt
        th = tn - 0.5 * dt
        P = Samples(self.P[0].ravel(), self.P[1].ravel(), tn, self.p.ravel().copy())
        return Fields(step=self.step, t=tn, p=P,
                      u=Samples(self.U[0].ravel(), self.U[1].ravel(), th, self.u.ravel().copy()),
                      v=Samples(self.V[0].ravel(), self.V[1].ravel(), th, self.v.ravel().copy()),
                      rho=Samples(P.x, P.y, tn, P.values / c0**2))

    def energy(self) -> float:
        """Discrete energy the Yee scheme conserves exactly (with rigid walls, no driving):
        ``E^n = |p^n|^2/(2 rho0 c0^2) + rho0/2 u^{n-1/2} . u^{n+1/2}`` times the cell area."""
        med = self.problem.medium
        u1, v1 = self.u.copy(), self.v.copy()
        fdtd_ops.update_velocity(self.p, u1, v1, self.cu)
        kin = 0.5 * med.rho0 * (np.sum(self.u * u1) + np.sum(self.v * v1))
        pot = np.sum(self.p**2) / (2 * med.rho0 * med.c0**2)
        return float((kin + pot) * self.disc.dx**2)

"""Numba kernels of the Yee staggered-grid scheme [E17]-[E18].

Layout: ``p[i, j]`` at cell centres, ``u[i, j]`` on the x-face left of cell i (``nx+1`` faces),
``v[i, j]`` on the y-face below cell j (``ny+1`` faces). Outermost faces are rigid walls and
are never written. Rows listed in ``copy_dst`` take the values of rows ``copy_src`` (the copied
side rows of the plane wave, [E20]) after every update of the field.
"""
from __future__ import annotations

from numba import njit, prange


@njit(cache=True, parallel=True, fastmath=False)
def update_velocity(p, u, v, cu):
    """[E17]: ``u -= cu * (p[i] - p[i-1])`` on interior faces; ``cu = dt / (rho0 dx)``."""
    nx, ny = p.shape
    for i in prange(nx):  # branch-free inner loops, so that they vectorise
        for j in range(1, ny):
            v[i, j] -= cu * (p[i, j] - p[i, j - 1])
        if i > 0:
            for j in range(ny):
                u[i, j] -= cu * (p[i, j] - p[i - 1, j])


@njit(cache=True, parallel=True, fastmath=False)
def update_pressure(p, u, v, cp):
    """[E18]: ``p -= cp * div(u)``; ``cp = rho0 c0^2 dt / dx``."""
    nx, ny = p.shape
    for i in prange(nx):
        for j in range(ny):
            p[i, j] -= cp * (u[i + 1, j] - u[i, j] + v[i, j + 1] - v[i, j])


@njit(cache=True)
def copy_rows(a, copy_src, copy_dst):
    """Side rows: ``a[:, dst] = a[:, src]`` for each pair (column index j of a 2D array)."""
    for k in range(copy_dst.size):
        for i in range(a.shape[0]):
            a[i, copy_dst[k]] = a[i, copy_src[k]]


@njit(cache=True)
def yee_steps(p, u, v, cu, cp, nsteps, copy_src, copy_dst):
    """Advance ``nsteps`` leap-frog steps of [E17]-[E18]."""
    for _ in range(nsteps):
        update_velocity(p, u, v, cu)
        copy_rows(u, copy_src, copy_dst)
        update_pressure(p, u, v, cp)
        copy_rows(p, copy_src, copy_dst)


# ---------------------------------------------------------------- rigid obstacles [E32]-[E33]
# The weighted scheme: ``gu``/``gv`` = dt/(rho0 dx) on open faces, 0 on closed ones (closed
# faces keep u = 0); ``Au``/``Av`` the faces' open fractions; ``cpv`` = rho0 c0^2 dt/(V_eff dx)
# on fluid cells, 0 on removed ones (their p stays 0). With all weights 1 every product below
# is exact (x*1 = x, cp/1 = cp) and the operation order is [E17]-[E18]'s, so the result is
# bit for bit the unweighted scheme's.


@njit(cache=True, parallel=True, fastmath=False)
def update_velocity_walls(p, u, v, gu, gv):
    """[E33] velocity: ``u_f -= g_f (p_R - p_L)``, g_f = 0 on closed faces."""
    nx, ny = p.shape
    for i in prange(nx):
        for j in range(1, ny):
            v[i, j] -= gv[i, j] * (p[i, j] - p[i, j - 1])
        if i > 0:
            for j in range(ny):
                u[i, j] -= gu[i, j] * (p[i, j] - p[i - 1, j])


@njit(cache=True, parallel=True, fastmath=False)
def update_pressure_walls(p, u, v, Au, Av, cpv):
    """[E33] pressure: ``p_c -= cp/V_eff * sum_f (+-A_f u_f)``."""
    nx, ny = p.shape
    for i in prange(nx):
        for j in range(ny):
            p[i, j] -= cpv[i, j] * (Au[i + 1, j] * u[i + 1, j] - Au[i, j] * u[i, j]
                                    + Av[i, j + 1] * v[i, j + 1] - Av[i, j] * v[i, j])





@njit(cache=True)
def yee_steps_walls(p, u, v, gu, gv, Au, Av, cpv, nsteps, copy_src, copy_dst):
    """Advance ``nsteps`` leap-frog steps of the weighted scheme [E33]."""
    for _ in range(nsteps):
        update_velocity_walls(p, u, v, gu, gv)
        copy_rows(u, copy_src, copy_dst)
        update_pressure_walls(p, u, v, Au, Av, cpv)
        copy_rows(p, copy_src, copy_dst)

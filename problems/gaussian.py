"""2D Gaussian acoustic pulse of the CAA workshops, [E21]-[E22]."""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BPoly
from scipy.special import comb, j0, j1, poch

from .base import Boundary, Defaults, Domain, ExactFields, Medium, Problem

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)


def _bessel_derivatives(z: np.ndarray) -> tuple[np.ndarray, ...]:
    """J0, J0', J0'', J1, J1', J1'' at z >= 0; series below z = 1e-3 avoid 0/0."""
    small = z < 1e-3
    zs = np.where(small, 1.0, z)
    b0, b1 = j0(z), j1(z)
    j1_over_z = np.where(small, 0.5 - z**2 / 16 + z**4 / 384, b1 / zs)
    d0 = -b1
    dd0 = -b0 + j1_over_z
    d1 = b0 - j1_over_z
    dd1 = np.where(small, -3 * z / 8 + 5 * z**3 / 96, -d1 / zs - b1 + j1_over_z / zs)
    return b0, d0, dd0, b1, d1, dd1


@dataclass(frozen=True)
class GaussianPulse(Problem):
    """Pulse ``p'(r,0) = A exp(-alpha r^2)``, ``alpha = ln 2 / b^2``, at rest [E21].

    The exact solution [E22] is a Hankel-transform integral. It is radial, so for each time we
    evaluate it once on a radial grid by composite 16-point Gauss-Legendre quadrature in xi
    (one panel per period of the fastest oscillation, cut at ``xi = sqrt(160 alpha)`` where
    the integrand is below ``exp(-40)``), together with its first two r-derivatives (exact, from
    Bessel identities), and interpolate with quintic Hermite polynomials. With the default grid
    step 0.01 m the interpolation error bound ``h^6 max|f^(6)| / 46080`` is below 1e-13 A.
    """

    A: float = 1.0
    b: float = 0.5
    half_width: float = 16.0
    c0: float = 340.0
    rho0: float = 1.0
    r_step: float = 0.01

    name = "gaussian"

    @property
    def alpha(self) -> float:
        return math.log(2.0) / self.b**2

    @property
    def medium(self) -> Medium:
        return Medium(self.c0, self.rho0)

    @property
    def domain(self) -> Domain:
        w = self.half_width
        return Domain(-w, w, -w, w)

    @property
    def boundary(self) -> Boundary:
        return Boundary(edges="truncated")

    @property
    def amplitude(self) -> float:
        return self.A

    t_end = 0.04
    output_times = (0.02, 0.04)
    defaults = Defaults(dx=0.12, h_ratio=1.44, cfl=0.1)

    def error_region(self, x: np.ndarray, y: np.ndarray,
                     t: float | None = None) -> np.ndarray:
        # the region does not depend on time
        return np.ones(np.shape(x), dtype=bool)

    def _table(self, t: float, r_max: float) -> tuple[BPoly, BPoly]:
        return _radial_table(self.A, self.b, self.c0, self.rho0, self.r_step, float(t), r_max)

    def exact(self, x: np.ndarray, y: np.ndarray, t: float) -> ExactFields:
        """[E22] at points (x, y), time t (centred at the origin; t < 0 is the time reverse)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        r = np.hypot(x, y)
        r_need = max(float(r.max(initial=0.0)), math.hypot(self.half_width, self.half_width))
        r_max = float(math.ceil(r_need + 1.0))
        p_of_r, u_of_r = self._table(t, r_max)
        p = p_of_r(r)
        ur = u_of_r(r)
        with np.errstate(invalid="ignore", divide="ignore"):
            cx = np.where(r > 0, x / r, 0.0)
            cy = np.where(r > 0, y / r, 0.0)
        return ExactFields(p=p, u=ur * cx, v=ur * cy, rho=p / self.c0**2)


@functools.lru_cache(maxsize=64)
def _radial_table(A: float, b: float, c0: float, rho0: float, r_step: float, t: float,
                  r_max: float) -> tuple[BPoly, BPoly]:
    """p'(r) and u_r(r) at time t [E22] as quintic Hermite interpolants on an r_step grid.

    A pure function, memoised: a study evaluates the same times in many cases."""
    alpha = math.log(2.0) / b**2
    xi_max = math.sqrt(4 * alpha * 40)
    panels = int(math.ceil(xi_max * (r_max + c0 * abs(t)) / (2 * math.pi))) + 4
    edges = np.linspace(0.0, xi_max, panels + 1)
    half = 0.5 * np.diff(edges)
    xi = ((edges[:-1] + half)[:, None] + half[:, None] * _GL_NODES[None, :]).ravel()
    w = (half[:, None] * _GL_WEIGHTS[None, :]).ravel()
    g = np.exp(-xi**2 / (4 * alpha)) * xi * w
    wp = g * np.cos(c0 * xi * t) * A / (2 * alpha)
    wu = g * np.sin(c0 * xi * t) * A / (2 * alpha * rho0 * c0)
    r = np.arange(0.0, r_max + 0.5 * r_step, r_step)
    P = np.empty((r.size, 3))
    U = np.empty((r.size, 3))
    for s in range(0, r.size, 256):  # chunks keep the (r, xi) matrices small
        rr = r[s:s + 256, None]
        b0, d0, dd0, b1, d1, dd1 = _bessel_derivatives(rr * xi[None, :])
        P[s:s + 256] = np.stack([b0 @ wp, d0 @ (wp * xi), dd0 @ (wp * xi**2)], axis=1)
        U[s:s + 256] = np.stack([b1 @ wu, d1 @ (wu * xi), dd1 @ (wu * xi**2)], axis=1)
    return _quintic_hermite(r, P), _quintic_hermite(r, U)


def _quintic_hermite(x: np.ndarray, y: np.ndarray) -> BPoly:
    """``BPoly.from_derivatives(x, y)`` for values, first and second derivatives ``y`` (n, 3)
    at increasing ``x``: the same Bernstein coefficients by the same floating-point operations
    in the same order (scipy's ``_construct_from_derivatives``), over all intervals at once
    instead of one Python call per interval (which was most of a table's cost)."""
    ya, yb, h = y[:-1], y[1:], x[1:] - x[:-1]
    # scipy raises each interval's width to q as a numpy scalar, by libm's pow; an array's
    # h**2 is h*h, which can differ in the last bit, and an exponent array keeps pow
    hq = [np.power(h, np.full_like(h, float(q))) for q in range(3)]
    c = np.empty((6, h.size))
    for q in range(3):  # left end, then right end, as scipy walks them
        c[q] = ya[:, q] / poch(6 - q, q) * hq[q]
        for j in range(q):
            c[q] -= (-1) ** (j + q) * comb(q, j) * c[j]
    for q in range(3):
        c[-q - 1] = yb[:, q] / poch(6 - q, q) * (-1) ** q * hq[q]
        for j in range(q):
            c[-q - 1] -= (-1) ** (j + 1) * comb(q, j + 1) * c[-q + j]
    return BPoly(c, x, None)

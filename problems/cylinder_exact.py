"""Exact solution of the CAA-workshop rigid-cylinder problem [E38]-[E41]
(Tam & Hardin 1997, Category 1 Problem 2; docs/cylinder-problem.md).

Nondimensional: c0 = 1, rho0 c0 = 1. A sound-hard cylinder r = a (default 0.5) at the
origin, initial pressure exp(-alpha |x - (d, 0)|^2), alpha = ln 2 / b^2, initial velocity 0.
Pure numerics: per angular mode k the initial data are expanded in the exterior Neumann
eigenfunctions (Weber transform [E38]-[E39], the closed-form J part [E41]); each mode evolves
as cos(omega tau) [E40]. This is the initial-value problem, not the steady-state scattering
series (which also contains what the free pulse's converging phase t < 0 scattered).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import gammaln, ive, j0, j1, y0, y1

from . import cylinder_kernels as ck

#: every neglected Gaussian tail is below exp(-TAIL) = 4.2e-18 (omega cut-off, r range of G_k)
TAIL = 40.0
#: composite Gauss-Legendre order and the quadrature error aimed at (bound, [E40]/[E39])
GL_N = 16
QUAD_TOL = 1e-15
#: modes beyond K contribute at most MODE_TOL in sum (spectral bound, [E40])
MODE_TOL = 1e-14
#: per-node |G_k(omega_j)| below this is dropped (kmax_j): the dropped sum is below 1e-14
G_DROP = 1e-24
#: radial table step of fields(): quintic-Hermite bound h^6 max|f^(6)| / 46080 (docs)
R_STEP = 0.01
#: graded panels at omega -> 0 (ratio 1/4, 12 levels): psi_0, psi_1 have omega^n log omega terms
GRADE_Q, GRADE_M = 0.25, 12

_GL_X, _GL_W = np.polynomial.legendre.leggauss(GL_N)


def gl_panel_width(length: float, lam: float, amp: float, tol: float, n: int = GL_N) -> float:
    """Largest panel width h such that composite n-point Gauss-Legendre over `length` of an
    integrand with |f^(2n)| <= amp lam^(2n) errs by at most tol: the remainder bound
    h^(2n+1) (n!)^4 / ((2n+1) ((2n)!)^3) |f^(2n)| per panel, times length / h panels."""
    log_c = 4 * gammaln(n + 1) - math.log(2 * n + 1) - 3 * gammaln(2 * n + 1)
    log_hl = (math.log(tol) - math.log(amp * length) - log_c) / (2 * n)
    return math.exp(log_hl) / lam


def _composite_gl(edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    half = 0.5 * np.diff(edges)
    mid = edges[:-1] + half
    return ((mid[:, None] + half[:, None] * _GL_X).ravel(),
            (half[:, None] * _GL_W).ravel())


def mode_bound(alpha: float, d: float, R: float, kk: int = 800) -> np.ndarray:
    """M_k = eps_k max_r f_k(r) over |r - d| <= R, f_k = exp(-alpha (r - d)^2) ive(k, 2 alpha d r),
    k = 0..kk: the angular coefficients of the initial pulse [E38] (ive(k, z) ~ exp(-k^2/2z))."""
    r = np.linspace(max(d - R, 1e-3), d + R, 601)
    k = np.arange(kk + 1)
    f = np.exp(-alpha * (r - d) ** 2)[None, :] * ive(k[:, None], 2 * alpha * d * r[None, :])
    eps = np.where(k == 0, 1.0, 2.0)
    return eps * f.max(axis=1)


def data_moments(omega: np.ndarray, alpha: float, d: float, R: float, omega_max: float,
                 K: int) -> tuple[np.ndarray, np.ndarray, float, int]:
    """The initial pulse's angular coefficients f_k against J_k and Y_k of omega r, each
    (omega.size, K + 1): ``int_0^inf f_k J_k(omega r) r dr`` in closed form [E41] and
    ``int f_k Y_k(omega r) r dr`` by composite GL in r over [d - R, d + R] (its panel width
    and panel count the third and fourth values): what every eigenfunction expansion of this
    pulse needs."""
    xd = omega * d
    Jd = np.empty((omega.size, K + 1))
    ck.j_orders(xd, j0(xd), j1(xd), K, Jd)
    GJ = np.exp(-omega**2 / (4 * alpha))[:, None] * Jd / (2 * alpha)
    # Y part: frequency max(omega_max, K/(d - R)) plus the Gaussian's (2n)!^(1/2n)
    # sqrt(2 alpha) and the ive factor's (same order)
    lam_r = max(omega_max, K / (d - R)) + 2 * math.sqrt(2 * alpha) * math.exp(
        gammaln(2 * GL_N + 1) / (2 * GL_N))
    hr = gl_panel_width(2 * R, lam_r, d + R, QUAD_TOL)
    nr = int(math.ceil(2 * R / hr))
    rq, wq = _composite_gl(np.linspace(d - R, d + R, nr + 1))
    kk = np.arange(K + 1)
    frw = (np.exp(-alpha * (rq - d) ** 2)[None, :] * ive(kk[:, None], 2 * alpha * d * rq[None, :])
           * (rq * wq)[None, :])
    xr = omega[:, None] * rq[None, :]
    GY = np.empty((omega.size, K + 1))
    ck.y_moments(omega, rq, frw, j0(xr), j1(xr), y0(xr), y1(xr), K, GY)
    return GJ, GY, hr, nr


@dataclass(frozen=True)
class Spectrum:
    K: int
    omega: np.ndarray     # quadrature nodes in omega
    weight: np.ndarray    # their weights
    sphi: np.ndarray      # (J, K+1)
    cphi: np.ndarray
    G: np.ndarray         # (J, K+1): G_k(omega_j) [E39]
    kmax: np.ndarray      # (J,) last mode with |G| > G_DROP at node j, -1: none
    omega_max: float
    n_r_quad: int
    bounds: dict


@functools.lru_cache(maxsize=16)
def spectrum(radius: float, d: float, b: float, L: float, drop_y: bool = False) -> Spectrum:
    """G_k(omega) [E39], [E41] on an omega grid good for integrand frequencies up to L
    (L >= tau + r + d + R: cos(omega tau), psi_k(omega, r), G_k); pure, memoised.

    drop_y=True omits the Y part of the eigenfunctions, psi_k -> J_k sin phi_k (a deliberately
    wrong variant the tests use to show check (i) can fail)."""
    a = radius
    alpha = math.log(2.0) / b**2
    R = math.sqrt(TAIL / alpha)                     # exp(-alpha R^2) = exp(-TAIL)
    omega_max = math.sqrt(4 * alpha * TAIL)         # exp(-omega^2 / 4 alpha) = exp(-TAIL)
    # K0 from the initial data: tail sum of eps_k max f_k below 1e-17
    M = mode_bound(alpha, d, R)
    tail = np.cumsum(M[::-1])[::-1]
    K0 = int(np.argmax(tail < 1e-17))
    # omega grid: composite GL, panel width from the remainder bound with frequency L + 1
    # (the Gaussian envelope's 2n-th derivative adds (2n!)^(1/2n) / sqrt(2 alpha) < 1)
    amp = omega_max / (2 * alpha)
    hw = gl_panel_width(omega_max, L + 1.0, amp, QUAD_TOL)
    npan = int(math.ceil(omega_max / hw))
    edges = np.linspace(0.0, omega_max, npan + 1)
    first = edges[1] * GRADE_Q ** np.arange(GRADE_M + 1)
    edges = np.concatenate([[0.0], first[::-1], edges[2:]])
    omega, weight = _composite_gl(edges)
    # phases at omega a [E39]
    K = K0
    xa = omega * a
    sphi = np.empty((omega.size, K + 1))
    cphi = np.empty((omega.size, K + 1))
    ck.phases(xa, j0(xa), j1(xa), y0(xa), y1(xa), K, sphi, cphi)
    GJ, GY, hr, nr = data_moments(omega, alpha, d, R, omega_max, K)
    kk = np.arange(K + 1)
    with np.errstate(invalid="ignore", over="ignore"):
        ypart = np.where(cphi == 0.0, 0.0, cphi * GY)
    if drop_y:  # psi_k -> J_k sin phi_k: a broken transform pair (sin phi = 1 too would be
        ypart = 0.0 * ypart      # the free pulse, which fails the wall check instead)
        cphi = 0.0 * cphi
    G = sphi * GJ - ypart
    # K from the spectral bound sum_j w omega |G_k| (|psi| <= ~1, checked in docs)
    eps = np.where(kk == 0, 1.0, 2.0)
    B = eps * ((weight * omega)[:, None] * np.abs(G)).sum(axis=0)
    Btail = np.cumsum(B[::-1])[::-1]
    K = int(np.argmax(Btail < MODE_TOL)) if np.any(Btail < MODE_TOL) else K0
    K = min(max(K, 1), K0)
    G = np.ascontiguousarray(G[:, :K + 1])
    sphi = np.ascontiguousarray(sphi[:, :K + 1])
    cphi = np.ascontiguousarray(cphi[:, :K + 1])
    big = np.abs(G) > G_DROP
    kmax = np.where(big.any(axis=1), K - np.argmax(big[:, ::-1], axis=1), -1).astype(np.int64)
    bounds = dict(K0=K0, initial_tail=float(tail[K0]), mode_tail=float(Btail[K + 1]),
                  omega_panel=hw, r_panel=hr, omega_tail=math.exp(-TAIL),
                  n_omega=int(omega.size), f_on_0_a=math.exp(-alpha * (d - a) ** 2))
    return Spectrum(K, omega, weight, sphi, cphi, G, kmax, omega_max, nr * GL_N, bounds)


def _bessel01(r: np.ndarray, omega: np.ndarray):
    x = r[:, None] * omega[None, :]
    return j0(x), j1(x), y0(x), y1(x)


def radial_table(spec: Spectrum, r: np.ndarray, tau: float) -> np.ndarray:
    """(len(r), K+1, 7): P_k, P_k', P_k'', S_k, S_k', S_k'', S_k''' at radii r, time tau [E40]."""
    w = spec.weight[:, None] * spec.G
    wp = np.ascontiguousarray(w * (spec.omega * np.cos(spec.omega * tau))[:, None])
    ws = np.ascontiguousarray(w * np.sin(spec.omega * tau)[:, None])
    out = np.zeros((r.size, spec.K + 1, 7))
    for s in range(0, r.size, 256):  # blocks bound the Bessel arrays' memory
        rr = np.ascontiguousarray(r[s:s + 256])
        ck.radial_modes(rr, spec.omega, wp, ws, spec.sphi, spec.cphi, spec.kmax,
                        *_bessel01(rr, spec.omega), spec.K, out[s:s + 256])
    return out


@functools.lru_cache(maxsize=8)
def _grid_table(radius: float, d: float, b: float, L: float, tau: float,
                n: int) -> np.ndarray:
    """radial_table on the grid r_i = a + i R_STEP, i = 0..n (memoised per time)."""
    spec = spectrum(radius, d, b, L)
    return radial_table(spec, radius + R_STEP * np.arange(n + 1), tau)


def bucket_rows(n: int, radius: float, L: float, bucket) -> int:
    """The most rows m >= n of the radial grid ``a + i R_STEP`` whose outermost radius keeps
    the spectrum's ``L = bucket(r_max)``: every point set whose table needs n rows with this L
    reads the first n + 1 rows of one memoised table of m + 1 rows. Each row depends on its
    own radius alone (radial_table works radius by radius), so the values are the same bit
    for bit as those of an (n + 1)-row table."""
    m, step = n, 1
    while bucket(radius + (m + step) * R_STEP) == L:
        m += step
        step *= 2
    while step > 1:
        step //= 2
        if bucket(radius + (m + step) * R_STEP) == L:
            m += step
    return m


def outer_history(spec, r: np.ndarray, th: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """p at exterior points (r, th) for many times -> (n, m) from a spectrum with outer
    coefficients ``sphi``, ``cphi`` [E40]: the omega-integrand without cos(omega tau) per
    point, then one matrix product."""
    k = np.arange(spec.K + 1)
    eps = np.where(k == 0, 1.0, 2.0)
    ro = np.ascontiguousarray(r)
    coef = np.ascontiguousarray(eps * np.cos(np.outer(th, k)))
    gw = np.ascontiguousarray((spec.weight * spec.omega)[:, None] * spec.G)
    H = np.empty((ro.size, spec.omega.size))
    ck.history_weights(ro, coef, spec.omega, gw, spec.sphi, spec.cphi, spec.kmax,
                       *_bessel01(ro, spec.omega), spec.K, H)
    return H @ np.cos(np.outer(spec.omega, taus))


class GaussianScales:
    """The pulse's scales for a solution with a width ``b``."""

    b: float

    @property
    def alpha(self) -> float:
        return math.log(2.0) / self.b**2

    @property
    def support(self) -> float:
        """R = sqrt(TAIL / alpha): the pulse is below exp(-TAIL) farther than R from its centre."""
        return math.sqrt(TAIL / self.alpha)


@dataclass(frozen=True)
class RigidCylinderPulse(GaussianScales):
    """exact solution, nondimensional (c0 = 1, rho0 c0 = 1) [E38]-[E41].

    Points inside the cylinder (r < radius) get NaN. fields() evaluates the mode sums directly
    at the points when there are fewer points than radial grid nodes; otherwise it tabulates
    each mode on a radial grid of step R_STEP = 0.01 with analytic r-derivatives and
    interpolates by quintic Hermite polynomials (error bound in docs/cylinder-problem.md).
    history() is the direct mode sum with the time factor split off (fast path)."""

    radius: float = 0.5
    source_x: float = 4.0      # pulse centre (source_x, 0)
    b: float = 0.2             # p0 = exp(-ln2 r^2 / b^2)

    def __post_init__(self):
        for name in ("radius", "source_x", "b"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
        if self.radius <= 0:
            raise ValueError(f"radius must be > 0, got {self.radius}")
        if self.b <= 0:
            raise ValueError(f"b must be > 0, got {self.b}")
        gap = self.source_x - self.radius
        need = math.sqrt(TAIL / self.alpha)
        if gap < need:
            raise ValueError(
                f"the pulse must start clear of the cylinder: source_x - radius = {gap:g} must be "
                f">= sqrt({TAIL:g}/alpha) = {need:.4g} (= {need / self.b:.2f} b, where the pulse "
                f"is below exp(-{TAIL:g})); got source_x = {self.source_x}, radius = {self.radius}")


    def _L(self, tau_max: float, r_max: float) -> float:
        L = tau_max + r_max + self.source_x + self.support
        return float(4.0 * math.ceil(L / 4.0))     # buckets of 4: reuse the spectrum

    def spectrum(self, tau_max: float, r_max: float) -> Spectrum:
        return spectrum(float(self.radius), float(self.source_x), float(self.b),
                        self._L(tau_max, r_max))

    def _polar(self, x, y):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        x, y = np.broadcast_arrays(x, y)
        r = np.hypot(x, y)
        out = r >= self.radius * (1 - 1e-13)
        rr = np.where(out, np.maximum(r, self.radius), self.radius)
        th = np.arctan2(y, x)
        return x.shape, rr.ravel(), th.ravel(), out.ravel()

    @staticmethod
    def _check_tau(tau):
        tau = np.asarray(tau, dtype=float)
        if not np.all(np.isfinite(tau)) or np.any(tau < 0):
            raise ValueError("tau must be finite and >= 0")
        return tau

    def modes_at(self, r: np.ndarray, tau: float, L: float | None = None) -> np.ndarray:
        """Per-mode radial table (len(r), K+1, 7) directly at radii r >= radius [E40]."""
        r = np.ascontiguousarray(r, dtype=float)
        tau = float(self._check_tau(tau))
        spec = self.spectrum(tau, float(r.max())) if L is None else spectrum(
            float(self.radius), float(self.source_x), float(self.b), L)
        return radial_table(spec, r, tau)

    @staticmethod
    def _sum_modes(tab, r, th):
        K = tab.shape[1] - 1
        k = np.arange(K + 1)
        eps = np.where(k == 0, 1.0, 2.0)
        c = eps * np.cos(np.outer(th, k))
        s = eps * k * np.sin(np.outer(th, k))
        p = np.einsum("nk,nk->n", c, tab[:, :, 0])
        ur = -np.einsum("nk,nk->n", c, tab[:, :, 4])
        ut = np.einsum("nk,nk->n", s, tab[:, :, 3]) / r
        dpdr = np.einsum("nk,nk->n", c, tab[:, :, 1])
        return p, ur, ut, dpdr

    def fields(self, x: np.ndarray, y: np.ndarray, tau: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """p, u, v at points (any shape; points inside the cylinder: NaN) at time tau [E40]."""
        tau = float(self._check_tau(tau))
        shape, r, th, out = self._polar(x, y)
        p = np.full(r.size, np.nan)
        u = np.full(r.size, np.nan)
        v = np.full(r.size, np.nan)
        if not out.any():
            return p.reshape(shape), u.reshape(shape), v.reshape(shape)
        ro, tho = r[out], th[out]
        r_max = float(ro.max())
        n = int(math.ceil((r_max - self.radius) / R_STEP)) + 1
        L = self._L(tau, self.radius + n * R_STEP)
        if ro.size <= n + 1:
            tab = self.modes_at(ro, tau, L)
            po, ur, ut, _ = self._sum_modes(tab, ro, tho)
        else:
            m = bucket_rows(n, self.radius, L, lambda r: self._L(tau, r))
            tab = _grid_table(float(self.radius), float(self.source_x), float(self.b), L, tau,
                              m)[:n + 1]
            po, ur, ut = np.empty(ro.size), np.empty(ro.size), np.empty(ro.size)
            ck.hermite_eval(ro, np.cos(tho), np.sin(tho), float(self.radius), R_STEP, tab,
                            tab.shape[1] - 1, po, ur, ut)
        c, s = np.cos(tho), np.sin(tho)
        p[out] = po
        u[out] = ur * c - ut * s
        v[out] = ur * s + ut * c
        return p.reshape(shape), u.reshape(shape), v.reshape(shape)

    def dpdr(self, x: np.ndarray, y: np.ndarray, tau: float) -> np.ndarray:
        """dp/dr at points (direct mode sum, analytic r-derivative) [E40]; NaN inside."""
        tau = float(self._check_tau(tau))
        shape, r, th, out = self._polar(x, y)
        res = np.full(r.size, np.nan)
        if out.any():
            tab = self.modes_at(r[out], tau)
            res[out] = self._sum_modes(tab, r[out], th[out])[3]
        return res.reshape(shape)

    def history(self, x: np.ndarray, y: np.ndarray, taus: np.ndarray) -> np.ndarray:
        """p at a few points (shape (n,)) for many times (shape (m,)) -> (n, m); fast path:
        the omega-integrand without cos(omega tau) per point, then one matrix product [E40]."""
        taus = self._check_tau(np.atleast_1d(taus)).ravel()
        shape, r, th, out = self._polar(np.atleast_1d(x), np.atleast_1d(y))
        res = np.full((r.size, taus.size), np.nan)
        if not out.any():
            return res
        spec = self.spectrum(float(taus.max()), float(r[out].max()))
        res[out] = outer_history(spec, r[out], th[out], taus)
        return res

"""Exact solution of the workshop pulse scattered by a penetrable (fluid) cylinder [E54]-[E57]
(docs/fluid-cylinder-problem.md).

Nondimensional, outer medium c1 = 1, rho1 = 1: a disc r < a (default 0.5) of a second fluid
with rho2/rho1 = ``rho``, c2/c1 = ``c``; initial pressure exp(-alpha |x - (d, 0)|^2),
alpha = ln 2 / b^2, at rest. Per angular mode k the two-fluid operator
``rho c^2 div((1/rho) grad p)`` is self-adjoint with weight ``1/(rho c^2)``; its eigenfunctions
are ``J_k(omega r / c)`` inside and ``B J_k(omega r) + C Y_k(omega r)`` outside, matched by
continuity of p and of (1/rho) dp/dr at r = a [E54]-[E55], normalised by the outer
coefficients (B^2 + C^2 = 1, spectral density omega). The initial data are expanded in them and
each mode evolves as cos(omega tau) [E56]. The outer sums are the rigid cylinder's kernels with
other coefficients (``problems.cylinder_kernels``); the omega grid is the rigid one's refined
around the inner resonances (quasi-modes) [E57]. This is the initial-value problem, not the
steady-state scattering series.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import h1vp, hankel1, j0, j1, jn_zeros, jnp_zeros, y0, y1

from . import cylinder_kernels as ck
from . import fluid_cylinder_kernels as fk
from .cylinder_exact import (GRADE_M, GRADE_Q, G_DROP, MODE_TOL, QUAD_TOL, R_STEP, TAIL,
                             GaussianScales, _composite_gl, bucket_rows, data_moments,
                             gl_panel_width, mode_bound, outer_history, radial_table)

#: narrowest resonance half-width (in omega) the grid refines to; narrower ones are refused
GAMMA_MIN = 0.02
#: supported contrasts: c2/c1 >= C_MIN (slower inner media trap whispering-gallery quasi-modes
#: whose widths decay exponentially with k) and rho2/rho1 in [RHO_MIN, RHO_MAX] (plus every
#: larger rho2 when no inner resonance lies below omega_max: the rigid limit)
C_MIN = 1.0
RHO_MIN, RHO_MAX = 0.2, 50.0


@dataclass(frozen=True)
class FluidSpectrum:
    K: int
    omega: np.ndarray     # quadrature nodes in omega
    weight: np.ndarray    # their weights
    sphi: np.ndarray      # (J, K+1): s_k (outer psi = J_k sphi - Y_k cphi, cylinder_kernels)
    cphi: np.ndarray      # -c_k
    tin: np.ndarray       # inner amplitude t_k = 1/N_k [E55]
    G: np.ndarray         # (J, K+1): G_k(omega_j) [E56]
    kmax: np.ndarray      # (J,) last mode with |G| > G_DROP at node j, -1: none
    kmax_in: np.ndarray   # (J,) last mode whose inner contribution can exceed G_DROP
    delta: np.ndarray     # (J, K+1): distance of (s, c) from the rigid coefficients [E57]
    omega_max: float
    resonances: np.ndarray  # (n, 2): (omega_r, Gamma) of the refined resonances
    bounds: dict


def resonances(a: float, rho: float, c: float, omega_max: float, K: int) -> np.ndarray:
    """(omega_r, Gamma) of the inner quasi-modes below omega_max [E57], first order in the
    coupling: dense family (J_k(y_r) = 0) Gamma = 2 / (pi a rho x |H_k'(x)|^2); light family
    (J_k'(y_r) = 0, y_r > 0) Gamma = 2 c^2 rho / (pi a x |H_k(x)|^2 (1 - k^2/y_r^2)); x = c y_r."""
    Z = rho * c
    ymax = omega_max * a / c
    out = []
    for k in range(K + 1):
        if k > ymax:  # j_{k,1}, j'_{k,1} > k: no zeros below ymax
            break
        # zeros of J_k, J_k' are spaced by about pi (> 2.9): n exceeds the count below ymax
        n = int(ymax / math.pi) + 3
        # jnp_zeros(0, n) omits y = 0 (the omega -> 0 end, graded like the rigid grid)
        for dense, zeros in ((True, jn_zeros(k, n)), (False, jnp_zeros(k, n))):
            for yr in zeros[zeros < ymax]:
                x = c * yr
                if dense:
                    g = 2.0 / (math.pi * a * rho * x * abs(h1vp(k, x)) ** 2)
                else:
                    g = 2.0 * c * Z / (math.pi * a * x * abs(hankel1(k, x)) ** 2
                                       * (1.0 - k**2 / yr**2))
                out.append((x / a, g))
    return np.array(out).reshape(-1, 2)


def omega_edges(omega_max: float, h: float, res: np.ndarray) -> np.ndarray:
    """Panel edges: uniform width <= h, graded towards 0 (as the rigid grid), and around each
    resonance (omega_r, Gamma) with Gamma < h the geometric edges omega_r +- Gamma 2^i,
    i = 0.., up to width h, and omega_r itself [E57] (Bernstein parameter >= 4.6 per panel)."""
    npan = int(math.ceil(omega_max / h))
    edges = np.linspace(0.0, omega_max, npan + 1)
    first = edges[1] * GRADE_Q ** np.arange(GRADE_M + 1)
    pts = [edges, first]
    for wr, g in res:
        if g >= h:
            continue
        i = np.arange(int(math.ceil(math.log2(h / g))) + 1)
        off = g * 2.0 ** i
        pts.append(np.concatenate([[wr], wr - off, wr + off]))
    e = np.unique(np.concatenate(pts))
    e = e[(e >= 0.0) & (e <= omega_max)]
    # drop slivers below 1e-12 (rounding duplicates)
    keep = np.concatenate([[True], np.diff(e) > 1e-12])
    return e[keep]


@functools.lru_cache(maxsize=16)
def spectrum(radius: float, d: float, b: float, rho: float, c: float, L: float,
             variant: str = "") -> FluidSpectrum:
    """G_k(omega) [E56] on an omega grid good for integrand frequencies up to L (as the rigid
    cylinder's) and refined around the resonances [E57]; pure, memoised.

    variant="dpdr" matches p and dp/dr (in place of (1/rho) dp/dr): a deliberately wrong
    solution the tests use to show the interface check can fail."""
    a = radius
    alpha = math.log(2.0) / b**2
    R = math.sqrt(TAIL / alpha)
    omega_max = math.sqrt(4 * alpha * TAIL)
    M = mode_bound(alpha, d, R)
    tail = np.cumsum(M[::-1])[::-1]
    K0 = int(np.argmax(tail < 1e-17))
    Z = c if variant == "dpdr" else rho * c
    amp = omega_max / (2 * alpha)
    hw = gl_panel_width(omega_max, L + 1.0, amp, QUAD_TOL)
    res = resonances(a, rho if variant != "dpdr" else 1.0, c, omega_max, K0)
    edges = omega_edges(omega_max, hw, res)
    omega, weight = _composite_gl(edges)
    K = K0
    # matching [E55] at x = omega a, y = x / c
    xa = omega * a
    ya = xa / c
    sphi = np.empty((omega.size, K + 1))
    cc = np.empty((omega.size, K + 1))
    tin = np.empty((omega.size, K + 1))
    delta = np.empty((omega.size, K + 1))
    fk.matching(xa, j0(xa), j1(xa), y0(xa), y1(xa), j0(ya), j1(ya), float(c), float(Z), K,
                sphi, cc, tin, delta)
    # J part in closed form [E41], Y part by the r quadrature (as the rigid cylinder)
    GJ, GY, hr, _ = data_moments(omega, alpha, d, R, omega_max, K)
    kk = np.arange(K + 1)
    with np.errstate(invalid="ignore", over="ignore"):
        ypart = np.where(cc == 0.0, 0.0, cc * GY)
    # G_k = <f_k, psi_k>: outer part only, the inner data (< exp(-alpha (d-a)^2)) dropped [E56]
    G = sphi * GJ + ypart
    eps = np.where(kk == 0, 1.0, 2.0)
    B = eps * ((weight * omega)[:, None] * np.abs(G)).sum(axis=0)
    Btail = np.cumsum(B[::-1])[::-1]
    K = int(np.argmax(Btail < MODE_TOL)) if np.any(Btail < MODE_TOL) else K0
    K = min(max(K, 1), K0)
    sl = slice(0, K + 1)
    G = np.ascontiguousarray(G[:, sl])
    sphi = np.ascontiguousarray(sphi[:, sl])
    cphi = np.ascontiguousarray(-cc[:, sl])
    tin = np.ascontiguousarray(tin[:, sl])
    delta = np.ascontiguousarray(delta[:, sl])
    big = np.abs(G) > G_DROP
    kmax = np.where(big.any(axis=1), K - np.argmax(big[:, ::-1], axis=1), -1).astype(np.int64)
    # inner: |psi_in| <= 2 t_k (docs), with omega^3 for the derivatives as for the outer cut
    bigi = 2.0 * np.abs(G) * tin * np.maximum(1.0, omega[:, None] ** 3) > G_DROP
    kmax_in = np.where(bigi.any(axis=1), K - np.argmax(bigi[:, ::-1], axis=1),
                       -1).astype(np.int64)
    bounds = dict(K0=K0, initial_tail=float(tail[K0]), mode_tail=float(Btail[K + 1])
                  if K + 1 < Btail.size else 0.0, omega_panel=hw, r_panel=hr,
                  n_omega=int(omega.size), n_resonances=int(res.shape[0]),
                  gamma_min=float(res[:, 1].min()) if res.size else math.inf,
                  f_on_0_a=math.exp(-alpha * (d - a) ** 2), spectral_bound=float(B.sum()),
                  max_tin=float(tin.max()))
    return FluidSpectrum(K, omega, weight, sphi, cphi, tin, G, kmax, kmax_in, delta, omega_max,
                         res, bounds)


def inner_table(spec: FluidSpectrum, r: np.ndarray, tau: float, a: float, c: float
                ) -> np.ndarray:
    """(len(r), K+1, 5): P, P', S, S', S/r of the inner modes at radii 0 <= r <= a [E56]."""
    w = spec.weight[:, None] * spec.G
    wp = np.ascontiguousarray(w * (spec.omega * np.cos(spec.omega * tau))[:, None])
    ws = np.ascontiguousarray(w * np.sin(spec.omega * tau)[:, None])
    out = np.zeros((r.size, spec.K + 1, 5))
    for s in range(0, r.size, 64):
        rr = np.ascontiguousarray(r[s:s + 64])
        z = rr[:, None] * spec.omega[None, :] / c
        fk.inner_modes(rr, a, c, spec.omega, wp, ws, spec.tin, spec.kmax_in, j0(z), j1(z),
                       spec.K, out[s:s + 64])
    return out


@functools.lru_cache(maxsize=8)
def _outer_table(pulse: FluidCylinderPulse, L: float, tau: float, m: int) -> np.ndarray:
    """The outer field's radial table on ``a + i R_STEP``, i = 0..m (memoised per time)."""
    return radial_table(pulse._spec(L), pulse.radius + R_STEP * np.arange(m + 1), tau)


@dataclass(frozen=True)
class FluidCylinderPulse(GaussianScales):
    """Exact solution, nondimensional (c1 = 1, rho1 = 1) [E54]-[E57]; ``rho`` = rho2/rho1,
    ``c`` = c2/c1 of the disc r < radius. Velocities in units of p/(rho1 c1).

    Outside, fields() follows the rigid cylinder's route (direct sums for few points, else
    per-mode tables with quintic Hermite interpolation); inside, direct mode sums [E56].
    Supported: c >= 1 and RHO_MIN <= rho <= RHO_MAX, or any rho >= 1 when no inner resonance
    lies below omega_max (c >= omega_max a / j_{0,1}; the rigid limit) [E57]."""

    radius: float = 0.5
    source_x: float = 4.0
    b: float = 0.2
    rho: float = 2.0
    c: float = 1.5
    variant: str = ""

    def __post_init__(self):
        for name in ("radius", "source_x", "b", "rho", "c"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
            object.__setattr__(self, name, float(v))
        for name in ("radius", "b", "rho", "c"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.variant not in ("", "dpdr"):
            raise ValueError(f"unknown variant {self.variant!r}")
        gap = self.source_x - self.radius
        if gap < self.support:
            raise ValueError(
                f"the pulse must start clear of the cylinder: source_x - radius = {gap:g} must be "
                f">= sqrt({TAIL:g}/alpha) = {self.support:.4g}")
        if self.c < C_MIN:
            raise ValueError(
                f"c2/c1 = {self.c:g} < {C_MIN:g} is not supported: a slower inner medium traps "
                "whispering-gallery quasi-modes (inner waves totally reflected at the interface) "
                "whose spectral widths fall exponentially with the mode number; the omega "
                "quadrature does not resolve them (docs/fluid-cylinder-problem.md, [E57])")
        omega_max = math.sqrt(4 * self.alpha * TAIL)
        free = self.c * 2.404825557695773 / self.radius >= omega_max  # y_max < j_{0,1}
        if not (RHO_MIN <= self.rho <= RHO_MAX or (free and self.rho >= 1.0)):
            raise ValueError(
                f"rho2/rho1 = {self.rho:g} is outside the supported range [{RHO_MIN:g}, "
                f"{RHO_MAX:g}] (larger only when c2/c1 >= omega_max a / j_(0,1) = "
                f"{omega_max * self.radius / 2.404825557695773:.3g}, no inner resonance below "
                "omega_max): the inner quasi-modes' widths ~ 1/(a rho2) (dense) or ~ rho2 c2^2/a "
                "(light) would need a finer omega grid than this solution builds ([E57])")
        if self.variant == "":
            res = resonances(self.radius, self.rho, self.c, omega_max, 400)
            if res.size and res[:, 1].min() < GAMMA_MIN:
                raise ValueError(
                    f"an inner resonance of half-width {res[:, 1].min():.3g} < {GAMMA_MIN:g} "
                    "lies below omega_max: not supported ([E57])")


    def _L(self, tau_max: float, r_max: float) -> float:
        L = tau_max + max(r_max, self.radius) + self.source_x + self.support
        return float(4.0 * math.ceil(L / 4.0))

    def spectrum(self, tau_max: float, r_max: float) -> FluidSpectrum:
        return self._spec(self._L(tau_max, r_max))

    def _spec(self, L: float) -> FluidSpectrum:
        return spectrum(self.radius, self.source_x, self.b, self.rho, self.c, L, self.variant)

    @staticmethod
    def _check_tau(tau):
        tau = np.asarray(tau, dtype=float)
        if not np.all(np.isfinite(tau)) or np.any(tau < 0):
            raise ValueError("tau must be finite and >= 0")
        return tau

    def _polar(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        r = np.hypot(x, y)
        th = np.arctan2(y, x)
        return x.shape, r.ravel(), th.ravel()

    @staticmethod
    def _mode_sums(tab_p, tab_dp, tab_s, tab_sd, tab_sr, th):
        """p, dp/dr, -dS/dr, (1/r) k sin S per point from per-mode columns [E56]."""
        K = tab_p.shape[1] - 1
        k = np.arange(K + 1)
        eps = np.where(k == 0, 1.0, 2.0)
        cth = eps * np.cos(np.outer(th, k))
        sth = eps * k * np.sin(np.outer(th, k))
        return (np.einsum("nk,nk->n", cth, tab_p), np.einsum("nk,nk->n", cth, tab_dp),
                -np.einsum("nk,nk->n", cth, tab_sd), np.einsum("nk,nk->n", sth, tab_sr))

    def outer_modes(self, r: np.ndarray, tau: float, L: float) -> np.ndarray:
        """Outer per-mode table (len(r), K+1, 7) as RigidCylinderPulse.modes_at, r >= a."""
        return radial_table(self._spec(L), np.ascontiguousarray(r, dtype=float), float(tau))

    def inner_modes(self, r: np.ndarray, tau: float, L: float) -> np.ndarray:
        """Inner per-mode table (len(r), K+1, 5), 0 <= r <= a."""
        return inner_table(self._spec(L), np.ascontiguousarray(r, dtype=float), float(tau),
                           self.radius, self.c)

    def _evaluate(self, r, th, tau, L, inside):
        """p, u_r, u_theta, dp/dr at (r, th); ``inside`` selects the inner formulas."""
        p, ur, ut, dp = (np.empty(r.size) for _ in range(4))
        o = ~inside
        if o.any():
            tab = self.outer_modes(r[o], tau, L)
            p[o], dp[o], ur[o], ut[o] = self._mode_sums(
                tab[:, :, 0], tab[:, :, 1], tab[:, :, 3], tab[:, :, 4], tab[:, :, 3] / r[o, None],
                th[o])
        if inside.any():
            tab = self.inner_modes(r[inside], tau, L)
            pi_, dpi, uri, uti = self._mode_sums(tab[:, :, 0], tab[:, :, 1], tab[:, :, 2],
                                                 tab[:, :, 3], tab[:, :, 4], th[inside])
            # rho u_t = -grad p: the inner velocities carry 1/rho2 [E56]
            p[inside], dp[inside] = pi_, dpi
            ur[inside], ut[inside] = uri / self.rho, uti / self.rho
        return p, ur, ut, dp

    def fields(self, x: np.ndarray, y: np.ndarray, tau: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """p, u, v at points (any shape) at time tau [E56]; inside the disc by direct sums."""
        tau = float(self._check_tau(tau))
        shape, r, th = self._polar(x, y)
        inside = r < self.radius
        r_max = float(r.max(initial=self.radius))
        n = int(math.ceil((r_max - self.radius) / R_STEP)) + 1
        L = self._L(tau, self.radius + n * R_STEP)
        o = ~inside
        p, ur, ut = np.empty(r.size), np.empty(r.size), np.empty(r.size)
        if o.sum() > n + 1:  # many outer points: the rigid route's tables and interpolation
            m = bucket_rows(n, self.radius, L, lambda r: self._L(tau, r))
            tab = _outer_table(self, L, tau, m)[:n + 1]
            po, uro, uto = np.empty(o.sum()), np.empty(o.sum()), np.empty(o.sum())
            ck.hermite_eval(r[o], np.cos(th[o]), np.sin(th[o]), self.radius, R_STEP, tab,
                            tab.shape[1] - 1, po, uro, uto)
            p[o], ur[o], ut[o] = po, uro, uto
            if inside.any():
                pi_, uri, uti, _ = self._evaluate(r[inside], th[inside], tau, L,
                                                  np.ones(inside.sum(), bool))
                p[inside], ur[inside], ut[inside] = pi_, uri, uti
        elif r.size:
            p, ur, ut, _ = self._evaluate(r, th, tau, L, inside)
        c, s = np.cos(th), np.sin(th)
        u = ur * c - ut * s
        v = ur * s + ut * c
        return p.reshape(shape), u.reshape(shape), v.reshape(shape)

    def at_interface(self, theta: np.ndarray, tau: float
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """p and (1/rho) dp/dr on r = a from outside and from inside (the same quadrature):
        (p_out, q_out, p_in, q_in) at angles theta [E55]."""
        tau = float(self._check_tau(tau))
        th = np.atleast_1d(np.asarray(theta, float)).ravel()
        r = np.full(th.size, self.radius)
        L = self._L(tau, self.radius)
        po, _, _, qo = self._evaluate(r, th, tau, L, np.zeros(th.size, bool))
        pi_, _, _, dpi = self._evaluate(r, th, tau, L, np.ones(th.size, bool))
        return po, qo, pi_, dpi / self.rho

    def history(self, x: np.ndarray, y: np.ndarray, taus: np.ndarray) -> np.ndarray:
        """p at a few points (n,) for many times (m,) -> (n, m); outer points by the rigid
        fast path (integrand without cos(omega tau), one matrix product), inner ones per time."""
        taus = self._check_tau(np.atleast_1d(taus)).ravel()
        shape, r, th = self._polar(np.atleast_1d(x), np.atleast_1d(y))
        res = np.empty((r.size, taus.size))
        L = self._L(float(taus.max()), float(r.max(initial=self.radius)))
        spec = self._spec(L)
        o = r >= self.radius
        if o.any():
            res[o] = outer_history(spec, r[o], th[o], taus)
        if (~o).any():
            for m, tau in enumerate(taus):
                res[~o, m] = self._evaluate(r[~o], th[~o], float(tau), L,
                                            np.ones((~o).sum(), bool))[0]
        return res

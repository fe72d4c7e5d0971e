"""Numba kernels of the fluid-cylinder exact solution [E54]-[E57] (docs/fluid-cylinder-problem.md).

The outer eigenfunctions are those of the rigid cylinder with other coefficients, so the outer
sums reuse ``problems.cylinder_kernels`` (``radial_modes``, ``history_weights``) with
``sphi -> s_k``, ``cphi -> -c_k``. What is new lives here:

- the scaled Bessel functions ``S_k(z) = J_k(z) k! / (z/2)^k`` of all orders (``S_k -> 1`` as
  ``k -> inf``; never under- or overflow for ``z <= 500``), by the backward recurrence
  ``S_{k-1} = S_k - z^2 / (4 k (k+1)) S_{k+1}`` (Miller's recurrence for J rescaled order by
  order, so stable the same way), started at ``N = max(K, z) + 20 + 12 z^(1/3)`` and normalised
  to ``S_0 = J0(z)``, ``S_1 = 2 J1(z)/z`` by least squares;
- the matching [E55]: outer coefficients and the inner amplitude per node and mode;
- the inner radial sums [E56].
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .cylinder_kernels import bessel_jy

#: |Y_k| above which cylinder_kernels.bessel_jy stops its recurrence (same as there)
BIG = 1e250


@njit(cache=True)
def scaled_j(z, j0, j1, K, S):
    """S_k(z) = J_k(z) k! / (z/2)^k for k = 0..K+1 into S (length >= K+2); j0, j1 = J0(z),
    J1(z). At z < 1e-8 the series' first terms (relative error < 1e-17)."""
    n = K + 1
    if z < 1e-8:
        for k in range(n + 1):
            S[k] = 1.0 - z * z / (4.0 * (k + 1))
        return
    q = 0.25 * z * z
    N = int(max(K, z) + 20.0 + 12.0 * max(z, 1.0) ** (1.0 / 3.0)) + 2
    sp1 = 1.0          # S_{k+1}
    s = 1.0            # S_k
    for m in range(n + 1):
        S[m] = 0.0
    for k in range(N, 0, -1):
        if k <= n:
            S[k] = s
        sm1 = s - q / (k * (k + 1.0)) * sp1
        sp1 = s
        s = sm1
        if abs(s) > BIG:   # cannot happen for z <= 500 (|S_k| <~ 1); guards the recurrence
            s *= 1.0 / BIG
            sp1 *= 1.0 / BIG
            for m in range(k, n + 1):
                S[m] *= 1.0 / BIG
    S[0] = s
    t0 = j0
    t1 = 2.0 * j1 / z
    a0 = S[0]
    a1 = S[1]
    mm = max(abs(a0), abs(a1))
    a0 /= mm
    a1 /= mm
    f = (a0 * t0 + a1 * t1) / (a0 * a0 + a1 * a1) / mm
    for m in range(n + 1):
        S[m] *= f


@njit(cache=True)
def matching(x, jx0, jx1, yx0, yx1, jy0, jy1, c, Z, K, s_out, c_out, t_out, delta):
    """Per node j (x = omega a, y = x / c) and mode k = 0..K [E55]:

    (u1, u2) = (S_k(y), (k S_k(y)/y - y S_{k+1}(y) / (2(k+1))) / Z)   (J_k(y), J_k'(y)/Z
    divided by sigma = (y/2)^k / k! > 0),
    B = (pi x/2)(u1 Y_k'(x) - u2 Y_k(x)),  C = (pi x/2)(u2 J_k(x) - u1 J_k'(x)),  N = |(B, C)|;
    s = B/N, c = C/N (outer psi = s J_k(omega r) + c Y_k(omega r)), t = 1/N (inner psi =
    t (r/a)^k S_k(omega r / c)). Where Y_k(x) overflowed (k >= ky): s = 1, c = 0, t = 0
    (bounds in the docs). delta[j, k] = |u2/u1| |H_k(x)| / |H_k'(x)|: the relative distance of
    (s, c) from the rigid cylinder's coefficients (sin phi, -cos phi), the rigid limit's bound."""
    J = np.empty(K + 2)
    Y = np.empty(K + 2)
    S = np.empty(K + 2)
    for j in range(x.size):
        xx = x[j]
        yy = xx / c
        ky = bessel_jy(xx, jx0[j], jx1[j], yx0[j], yx1[j], K, J, Y)
        scaled_j(yy, jy0[j], jy1[j], K, S)
        hx = 0.5 * math.pi * xx
        for k in range(K + 1):
            u1 = S[k]
            u2 = (k * S[k] / yy - yy * S[k + 1] / (2.0 * (k + 1))) / Z
            jd = -J[1] if k == 0 else J[k - 1] - k / xx * J[k]
            if k >= ky:
                s_out[j, k] = 1.0
                c_out[j, k] = 0.0
                t_out[j, k] = 0.0
                delta[j, k] = 0.0
                continue
            yd = -Y[1] if k == 0 else Y[k - 1] - k / xx * Y[k]
            B = hx * (u1 * yd - u2 * Y[k])
            C = hx * (u2 * J[k] - u1 * jd)
            N = math.hypot(B, C)
            s_out[j, k] = B / N
            c_out[j, k] = C / N
            t_out[j, k] = 1.0 / N
            if u1 != 0.0:
                delta[j, k] = abs(u2 / u1) * math.hypot(J[k], Y[k]) / math.hypot(jd, yd)
            else:
                delta[j, k] = np.inf


@njit(cache=True)
def inner_modes(r, a, c, omega, wp, ws, tin, kmax, j0, j1, K, out):
    """Per-mode inner radial functions at radii 0 < r <= a [E56]: over the omega nodes j,

        out[i, k] = (P, P', S, S', S/r),   psi = t (r/a)^k S_k(omega r / c),
        psi' = (omega/c) t (r/a)^k (k S_k(z)/z - z S_{k+1}(z) / (2(k+1))),  z = omega r / c,

    with wp = w omega cos(omega tau) G, ws = w sin(omega tau) G; j0, j1 = J0, J1 at z
    (shape (len(r), len(omega))). (r/a)^k / z is written (r/a)^(k-1) c / (omega a)."""
    S = np.empty(K + 2)
    for i in range(r.size):
        rr = r[i]
        beta = rr / a
        for j in range(omega.size):
            km = kmax[j]
            if km < 0:
                continue
            w = omega[j]
            z = w * rr / c
            scaled_j(z, j0[i, j], j1[i, j], km, S)
            bk1 = 1.0 / beta if beta > 0.0 else 0.0   # beta^(k-1) at k = 0 (unused: k S = 0)
            bk = 1.0
            q = w / c
            for k in range(km + 1):
                t = tin[j, k]
                psi = t * bk * S[k]
                # k (r/a)^k / z = k beta^(k-1) c / (omega a); zero for k = 0
                lead = k * bk1 * S[k] * c / (w * a) if k > 0 else 0.0
                dpsi = q * t * (lead - bk * z * S[k + 1] / (2.0 * (k + 1)))
                A = wp[j, k]
                Bs = ws[j, k]
                out[i, k, 0] += A * psi
                out[i, k, 1] += A * dpsi
                out[i, k, 2] += Bs * psi
                out[i, k, 3] += Bs * dpsi
                # psi / r = t beta^(k-1) S_k / a (finite at r -> 0 for k >= 1)
                if k > 0:
                    out[i, k, 4] += Bs * t * bk1 * S[k] / a
                bk1 = bk
                bk *= beta

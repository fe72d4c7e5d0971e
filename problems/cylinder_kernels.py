"""Numba kernels of the rigid-cylinder exact solution [E38]-[E41] (docs/cylinder-problem.md).

Bessel functions of all orders 0..K at one argument by recurrence (no scipy inside numba:
the callers pass J0, J1, Y0, Y1 computed by scipy.special):

- Y_k(x): forward recurrence ``Y_{k+1} = (2k/x) Y_k - Y_{k-1}``, stable (Y is the dominant
  solution). Once ``|Y_k| > 1e250`` the recurrence stops (returned ``ky``): where that
  happens the factor ``cos phi_k`` that multiplies Y_k in [E39] is below ``1e-250`` in the
  product (docs/cylinder-problem.md, "overflow"), so the Y terms of orders >= ky are dropped.
- J_k(x): forward recurrence from J0, J1 when ``x > K + 10`` (all orders are in the
  oscillatory range, where both solutions of the recurrence are O(1) and errors do not grow);
  otherwise Miller's backward recurrence from ``N = max(K, x) + 20 + 12 x^(1/3)`` (the
  neglected dominant solution is then ``< exp(-50)`` relative), rescaled against overflow and
  normalised to J0, J1 by least squares (J0 and J1 never vanish together).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

BIG = 1e250


@njit(cache=True)
def bessel_jy(x, j0, j1, y0, y1, K, J, Y):
    """J_k(x), Y_k(x) for k = 0..K+1 into J, Y (length >= K+2). Returns ky: Y_k valid for k < ky."""
    n = K + 1
    # Y forward
    Y[0] = y0
    Y[1] = y1
    ky = n + 1
    for k in range(1, n):
        yk = (2.0 * k / x) * Y[k] - Y[k - 1]
        if abs(yk) > BIG:
            ky = k + 1
            for m in range(k + 1, n + 1):
                Y[m] = 0.0
            break
        Y[k + 1] = yk
    # J
    if x > K + 10.0:
        J[0] = j0
        J[1] = j1
        for k in range(1, n):
            J[k + 1] = (2.0 * k / x) * J[k] - J[k - 1]
    else:
        N = int(max(K, x) + 20.0 + 12.0 * max(x, 1.0) ** (1.0 / 3.0)) + 2
        fp1 = 0.0
        f = 1e-30
        for m in range(n + 1):
            J[m] = 0.0
        for k in range(N, 0, -1):
            # f = f_k, fp1 = f_{k+1}; f_{k-1} = (2k/x) f_k - f_{k+1}
            if k <= n:
                J[k] = f
            fm1 = (2.0 * k / x) * f - fp1
            fp1 = f
            f = fm1
            if abs(f) > BIG:
                f *= 1.0 / BIG
                fp1 *= 1.0 / BIG
                for m in range(k, n + 1):
                    J[m] *= 1.0 / BIG
        J[0] = f
        mm = max(abs(J[0]), abs(J[1]))
        a0 = J[0] / mm
        a1 = J[1] / mm
        s = (a0 * j0 + a1 * j1) / (a0 * a0 + a1 * a1) / mm
        for m in range(n + 1):
            J[m] *= s
    return ky


@njit(cache=True)
def psi_derivs(x, J, Y, ky, sphi, cphi, kmax, out):
    """psi_k(x) = J_k(x) sin phi_k - Y_k(x) cos phi_k [E39] and its first three derivatives in
    x (from J_k' = J_{k-1} - k J_k / x and Bessel's equation) for k = 0..kmax into out[k, 0:4]."""
    ix = 1.0 / x
    for k in range(kmax + 1):
        s = sphi[k]
        c = cphi[k]
        if k < ky:
            ps = J[k] * s - Y[k] * c
            if k == 0:
                d = -(J[1] * s - Y[1] * c)
            else:
                d = (J[k - 1] * s - Y[k - 1] * c) - k * ix * ps
        else:
            ps = J[k] * s
            if k == 0:
                d = -J[1] * s
            else:
                d = J[k - 1] * s - k * ix * ps
        q = 1.0 - k * k * ix * ix
        dd = -d * ix - q * ps
        ddd = d * ix * ix - dd * ix - 2.0 * k * k * ix * ix * ix * ps - q * d
        out[k, 0] = ps
        out[k, 1] = d
        out[k, 2] = dd
        out[k, 3] = ddd


@njit(cache=True, parallel=True)
def radial_modes(r, omega, wp, ws, sphi, cphi, kmax, j0, j1, y0, y1, K, out):
    """Per-mode radial functions at radii r [E40]: for each r_i and mode k accumulate over the
    omega nodes j (weights wp = w omega cos(omega tau) G, ws = w sin(omega tau) G)

        out[i, k] = (P, P', P'', S, S', S'', S''')  (r-derivatives),

    P_k = sum wp psi_k(omega r), S_k = sum ws psi_k(omega r). j0..y1: J0, J1, Y0, Y1 at
    omega_j r_i, shape (len(r), len(omega))."""
    nr = r.size
    nw = omega.size
    for i in prange(nr):  # radii are independent: each sums over omega in the same order
        J = np.empty(K + 2)
        Y = np.empty(K + 2)
        ps = np.empty((K + 1, 4))
        for j in range(nw):
            km = kmax[j]
            if km < 0:
                continue
            w = omega[j]
            x = w * r[i]
            ky = bessel_jy(x, j0[i, j], j1[i, j], y0[i, j], y1[i, j], km, J, Y)
            psi_derivs(x, J, Y, ky, sphi[j], cphi[j], km, ps)
            w2 = w * w
            w3 = w2 * w
            for k in range(km + 1):
                a = wp[j, k]
                b = ws[j, k]
                out[i, k, 0] += a * ps[k, 0]
                out[i, k, 1] += a * w * ps[k, 1]
                out[i, k, 2] += a * w2 * ps[k, 2]
                out[i, k, 3] += b * ps[k, 0]
                out[i, k, 4] += b * w * ps[k, 1]
                out[i, k, 5] += b * w2 * ps[k, 2]
                out[i, k, 6] += b * w3 * ps[k, 3]


@njit(cache=True)
def history_weights(r, coef, omega, gw, sphi, cphi, kmax, j0, j1, y0, y1, K, out):
    """out[n, j] = sum_k coef[n, k] gw[j, k] psi_k(omega_j r_n): the omega-integrand of p at
    point n [E40] without its cos(omega tau) factor (history: p = out @ cos(omega tau))."""
    J = np.empty(K + 2)
    Y = np.empty(K + 2)
    ps = np.empty((K + 1, 4))
    for n in range(r.size):
        for j in range(omega.size):
            km = kmax[j]
            if km < 0:
                out[n, j] = 0.0
                continue
            x = omega[j] * r[n]
            ky = bessel_jy(x, j0[n, j], j1[n, j], y0[n, j], y1[n, j], km, J, Y)
            psi_derivs(x, J, Y, ky, sphi[j], cphi[j], km, ps)
            acc = 0.0
            for k in range(km + 1):
                acc += coef[n, k] * gw[j, k] * ps[k, 0]
            out[n, j] = acc


@njit(cache=True)
def y_moments(omega, rq, frw, j0, j1, y0, y1, K, out):
    """out[j, k] = sum_m frw[k, m] Y_k(omega_j rq_m): the Y part of G_k [E39] by the r
    quadrature (frw = f_k r w); orders whose Y overflowed (>= ky) contribute 0 (see module doc)."""
    J = np.empty(K + 2)
    Y = np.empty(K + 2)
    for j in range(omega.size):
        for k in range(K + 1):
            out[j, k] = 0.0
        for m in range(rq.size):
            x = omega[j] * rq[m]
            ky = bessel_jy_y_only(x, y0[j, m], y1[j, m], K, Y)
            for k in range(min(ky, K + 1)):
                out[j, k] += frw[k, m] * Y[k]


@njit(cache=True)
def bessel_jy_y_only(x, y0, y1, K, Y):
    """Y_k(x), k = 0..K+1 by forward recurrence; returns ky (valid for k < ky)."""
    n = K + 1
    Y[0] = y0
    Y[1] = y1
    for k in range(1, n):
        yk = (2.0 * k / x) * Y[k] - Y[k - 1]
        if abs(yk) > BIG:
            return k + 1
        Y[k + 1] = yk
    return n + 1


@njit(cache=True)
def j_orders(x, j0, j1, K, out):
    """out[j, k] = J_k(x_j), k = 0..K (J part of G_k, [E41])."""
    J = np.empty(K + 2)
    Y = np.empty(K + 2)
    for j in range(x.size):
        bessel_jy(x[j], j0[j], j1[j], 1.0, 1.0, K, J, Y)
        for k in range(K + 1):
            out[j, k] = J[k]


@njit(cache=True)
def phases(x, j0, j1, y0, y1, K, sphi, cphi):
    """sin phi_k, cos phi_k with J_k'(x) + i Y_k'(x) = |H_k'| e^{i phi_k} [E39] at x = omega a.
    Where Y_k' overflows (Y recurrence stopped), sin phi = 1, cos phi = 0 (Y_k' > 0 there)."""
    J = np.empty(K + 2)
    Y = np.empty(K + 2)
    for j in range(x.size):
        xx = x[j]
        ky = bessel_jy(xx, j0[j], j1[j], y0[j], y1[j], K, J, Y)
        for k in range(K + 1):
            if k == 0:
                jd = -J[1]
            else:
                jd = J[k - 1] - k / xx * J[k]
            if k < ky:
                yd = -Y[1] if k == 0 else Y[k - 1] - k / xx * Y[k]
            else:
                sphi[j, k] = 1.0
                cphi[j, k] = 0.0
                continue
            if abs(yd) >= abs(jd):
                t = jd / yd
                s = 1.0 / math.sqrt(1.0 + t * t)
                sg = 1.0 if yd > 0 else -1.0
                sphi[j, k] = sg * s
                cphi[j, k] = sg * t * s
            else:
                t = yd / jd
                s = 1.0 / math.sqrt(1.0 + t * t)
                sg = 1.0 if jd > 0 else -1.0
                cphi[j, k] = sg * s
                sphi[j, k] = sg * t * s


@njit(cache=True)
def hermite_eval(rr, cth, sth, r0, h, tab, K, p, ur, ut):
    """Quintic Hermite interpolation of the per-mode tables (tab[i, k, 0:7] as radial_modes
    writes them) at radii rr, summed over modes with cos k theta / sin k theta (Chebyshev
    recurrence): p = sum eps_k cos(k th) P_k, u_r = -sum eps_k cos(k th) S_k',
    u_theta = sum eps_k k sin(k th) S_k / r  [E40]."""
    nmax = tab.shape[0] - 1
    h2 = h * h
    for n in range(rr.size):
        r = rr[n]
        s = (r - r0) / h
        i = int(s)
        if i >= nmax:
            i = nmax - 1
        if i < 0:
            i = 0
        t = s - i
        t2 = t * t
        t3 = t2 * t
        t4 = t3 * t
        t5 = t4 * t
        H0 = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5
        H1 = (t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5) * h
        H2 = 0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5) * h2
        G0 = 10.0 * t3 - 15.0 * t4 + 6.0 * t5
        G1 = (-4.0 * t3 + 7.0 * t4 - 3.0 * t5) * h
        G2 = 0.5 * (t3 - 2.0 * t4 + t5) * h2
        c1 = cth[n]
        s1 = sth[n]
        ck = 1.0
        sk = 0.0
        ckm = c1
        skm = -s1
        ap = 0.0
        aur = 0.0
        aut = 0.0
        for k in range(K + 1):
            a = tab[i, k]
            b = tab[i + 1, k]
            P = H0 * a[0] + H1 * a[1] + H2 * a[2] + G0 * b[0] + G1 * b[1] + G2 * b[2]
            S = H0 * a[3] + H1 * a[4] + H2 * a[5] + G0 * b[3] + G1 * b[4] + G2 * b[5]
            Sd = H0 * a[4] + H1 * a[5] + H2 * a[6] + G0 * b[4] + G1 * b[5] + G2 * b[6]
            e = 1.0 if k == 0 else 2.0
            ap += e * ck * P
            aur -= e * ck * Sd
            aut += e * k * sk * S
            cn = 2.0 * c1 * ck - ckm
            sn = 2.0 * c1 * sk - skm
            ckm = ck
            skm = sk
            ck = cn
            sk = sn
        p[n] = ap
        ur[n] = aur
        ut[n] = aut / r

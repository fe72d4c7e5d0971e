"""Discrete dispersion analysis of each method on its regular lattice (issue: dispersion).

A plane wave ``exp(i(k.x - omega t))`` on the semi-discrete scheme has ``omega_s = c0 |K(k)|``
with ``K`` the method's symbol (:meth:`methods.base.Method.symbol`). The staggered leap-frog
[E10]/[E17]-[E18] turns that into ``sin(omega dt / 2) = omega_s dt / 2``: stable while
``omega_s dt <= 2`` for every k, i.e. ``C <= 2 / max_k |K| dx``; beyond it the growth per
step is the larger root of ``lambda^2 - (2 - (omega_s dt)^2) lambda + 1 = 0``.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.optimize import brentq

from methods import Discretisation, get_method
from problems import PlaneWave


def time_symbol(cls, w2, disc: Discretisation):
    """The method's ``time_symbol`` (FDTD: [E67]), leap-frog's ``w2`` where it has none: the
    fully discrete scheme obeys ``sin^2(omega dt/2) = time_symbol(w2)/4``, ``w2 = (omega_s dt)^2``."""
    f = getattr(cls, "time_symbol", None)
    return w2 if f is None else f(w2, disc)


def stable_w(cls, disc: Discretisation) -> float:
    """The largest ``omega_s dt`` the method's time update is stable for (leap-frog: 2)."""
    f = getattr(cls, "stable_w", None)
    return 2.0 if f is None else f(disc)


def omega_numerical(method: str, disc: Discretisation, kx, ky, c0: float) -> tuple[np.ndarray, np.ndarray]:
    """(omega of the fully discrete scheme, amplification per step) for wave vectors (kx, ky).
    Where the scheme is unstable omega is NaN and the amplification exceeds 1."""
    cls = get_method(method)
    K = cls.symbol(np.asarray(kx, float), np.asarray(ky, float), disc)
    w = c0 * np.hypot(K[0], K[1]) * disc.dt
    W = time_symbol(cls, w**2, disc)  # sin^2(omega dt/2) = W/4
    stable = (W >= 0.0) & (W <= 4.0) & (w <= stable_w(cls, disc))
    omega = np.where(stable, 2.0 / disc.dt * np.arcsin(np.sqrt(np.clip(W, 0.0, 4.0)) / 2), np.nan)
    b = 2.0 - W
    s = np.sqrt(np.maximum(b * b - 4, 0.0))
    gain = getattr(cls, "step_gain", None)  # a one-step scheme's |G| (leap-frog's is 1)
    inside = 1.0 if gain is None else gain(w**2, disc)
    amp = np.where(stable, inside, np.maximum(np.abs(b - s), np.abs(b + s)) / 2)
    return omega, amp


def phase_speed_ratio(method: str, disc: Discretisation, ppw, angle_deg: float = 0.0,
                      c0: float = 340.0) -> tuple[np.ndarray, np.ndarray]:
    """c_num / c0 and amplification at ``ppw`` points per wavelength, direction ``angle_deg``."""
    k = 2 * np.pi / (np.asarray(ppw, float) * disc.dx)
    a = math.radians(angle_deg)
    omega, amp = omega_numerical(method, disc, k * math.cos(a), k * math.sin(a), c0)
    return omega / (c0 * k), amp


def cfl_limit(method: str, disc: Discretisation, n: int = 241) -> float:
    """Largest stable Courant number: ``stable_w / max |K| dx`` over the Brillouin zone
    (``stable_w`` = 2 for leap-frog)
    (the symbols are even in kx, ky, so the quarter ``[0, pi/dx]^2`` suffices)."""
    k = np.linspace(0.0, np.pi / disc.dx, n)
    KX, KY = np.meshgrid(k, k, indexing="ij")
    cls = get_method(method)
    K = cls.symbol(KX, KY, disc)
    return float(stable_w(cls, disc) / (np.max(np.hypot(K[0], K[1])) * disc.dx))


def plane_wave_wavenumber(method: str, disc: Discretisation, pw: PlaneWave) -> float:
    """The wavenumber the scheme gives the driven frequency omega along x (phase speed
    ``omega / k_num``): the root of ``omega_num(k) = omega`` near ``k = omega / c0``."""
    f = lambda k: omega_numerical(method, disc, np.array(k), np.array(0.0), pw.c0)[0] - pw.omega
    return float(brentq(f, 0.5 * pw.k, 2.0 * pw.k, xtol=1e-14))


def predicted_plane_wave_error(method: str, disc: Discretisation, pw: PlaneWave | None = None,
                               t: float | None = None) -> float:
    """eps_pre [E24] that the phase error alone gives on the plane-wave problem: the driven
    region fixes the phase at x = 0, so ``p' = A sin(omega t - k_num x)`` against the exact
    ``A sin(omega t - k x)``, RMS over the lattice points of the error region."""
    pw = pw or PlaneWave()
    t = pw.t_end if t is None else t
    t = round(t / disc.dt) * disc.dt
    xs, _ = pw.domain.lattice(disc.dx)
    x = xs[(xs > 5.0) & (xs < 10.0)]
    k_num = plane_wave_wavenumber(method, disc, pw)
    d = np.sin(pw.omega * t - pw.k * x) - np.sin(pw.omega * t - k_num * x)
    return float(np.sqrt(np.mean(d**2)))


def predicted_grid_pulse(method: str, disc: Discretisation, problem, t: float) -> tuple:
    """The grid method's p' at time t (nearest step) from its symbol alone, for an initial
    pressure pulse at rest: each Fourier mode of the sampled p'(x, 0) on the cell-centred
    lattice runs the scheme's two-level recurrence ``p^{n+1} = 2 cos(theta) p^n - p^{n-1}``
    (``4 sin^2(theta/2) = time_symbol``), started from ``p^0`` and the ``p^1`` that the
    exact ``u(-dt/2)`` gives. Returns (X, Y, p_predicted, t_n): periodic, so valid while
    the pulse stays clear of the domain's edges."""
    cls = get_method(method)
    xc, yc = problem.domain.lattice(disc.dx)
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    p0 = np.fft.fft2(problem.exact(X, Y, 0.0).p)
    kx = 2 * np.pi * np.fft.fftfreq(xc.size, disc.dx)
    ky = 2 * np.pi * np.fft.fftfreq(yc.size, disc.dx)
    KX, KY = np.meshgrid(kx, ky, indexing="ij")
    c0, dt = problem.medium.c0, disc.dt
    K = cls.symbol(KX, KY, disc)
    z = (c0 * dt) ** 2 * (K[0] ** 2 + K[1] ** 2)
    W = time_symbol(cls, z, disc)
    theta = 2.0 * np.arcsin(np.sqrt(np.clip(W, 0.0, 4.0)) / 2)
    om = c0 * np.hypot(KX, KY)
    # p^1 - cos(theta) p^0 = -W/2 p^0 + dt c0^2 (K.k) sin(omega dt/2)/omega p^0
    with np.errstate(invalid="ignore", divide="ignore"):
        lift = np.where(om > 0, dt * c0**2 * (K[0] * KX + K[1] * KY) * np.sin(0.5 * om * dt) / om,
                        0.0)
        b = np.where(theta > 0, (-0.5 * W + lift) / np.sin(theta), 0.0)
    n = int(round(t / dt))
    pn = p0 * (np.cos(n * theta) + b * np.sin(n * theta))
    return X, Y, np.real(np.fft.ifft2(pn)), n * dt


def predicted_pulse_error(method: str, disc: Discretisation, problem, t: float) -> float:
    """eps_pre [E24] that the symbol alone predicts for the grid method on a pulse problem
    (:func:`predicted_grid_pulse` against the exact p' over the problem's error region)."""
    X, Y, p, tn = predicted_grid_pulse(method, disc, problem, t)
    mask = problem.error_region(X.ravel(), Y.ravel(), tn)
    ex = problem.exact(X.ravel()[mask], Y.ravel()[mask], tn).p
    return float(np.sqrt(np.mean((p.ravel()[mask] - ex) ** 2)) / problem.amplitude)


def with_h_ratio(disc: Discretisation, h_ratio: float) -> Discretisation:
    return replace(disc, h=h_ratio * disc.dx)


# -- the `harness dispersion` command -------------------------------------------------------
SPH_CASES = [(m, k, hr) for m in ("sph", "csph") for k in ("cubic", "wendland")
             for hr in (1.2, 1.44, 1.5, 2.0, 2.5)]
RATIOS = np.round(np.arange(0.80, 4.8001, 0.04), 2)
SPACINGS = np.round(np.arange(0.015, 0.0651, 0.005), 3)
RUN_RATIOS = (1.2, 1.5, 2.0, 2.5, 3.0)
RUN_SPACINGS = (0.03, 0.05, 0.065)


def _disc(dx: float, h_ratio: float, cfl: float, kernel: str = "cubic", c0: float = 340.0,
          **options):
    return Discretisation.make(dx=dx, h=h_ratio * dx, dt=cfl * dx / c0, kernel=kernel, **options)


def phase_speed_table(cfls=(0.1, 0.35), angles=(0.0, 45.0)):
    import pandas as pd

    ppw = np.geomspace(2.0, 60.0, 80)
    rows = []
    for method, kernel, hr in SPH_CASES:
        for cfl in cfls:
            disc = _disc(1.0, hr or 1.0, cfl, kernel or "cubic")
            for ang in angles:
                c, amp = phase_speed_ratio(method, disc, ppw, ang, c0=340.0)
                rows += [dict(method=method, kernel=kernel, h_ratio=hr, cfl=cfl, angle_deg=ang,
                              ppw=p, c_ratio=ci, amplification=a) for p, ci, a in zip(ppw, c, amp)]
    for cfl in cfls:
        for method, scheme, disc in _grid_forms(cfl) + _rbffd_forms(cfl):
            for ang in angles:
                c, amp = phase_speed_ratio(method, disc, ppw, ang, c0=340.0)
                rows += [dict(method=scheme, kernel="", h_ratio=0.0, cfl=cfl, angle_deg=ang,
                              ppw=p, c_ratio=ci, amplification=a) for p, ci, a in zip(ppw, c, amp)]
    return pd.DataFrame(rows)


#: rbffd's polynomial degrees [E69] in the dispersion tables
RBFFD_DEGREES = (2, 4, 6)


def _rbffd_forms(cfl: float, dx: float = 1.0) -> list[tuple[str, str, Discretisation]]:
    """(method, label, discretisation) of rbffd at each degree, its default stencil."""
    return [("rbffd", f"rbffd-d{deg}", _disc(dx, 1.0, cfl, degree=deg)) for deg in RBFFD_DEGREES]


def _grid_forms(cfl: float, dx: float = 1.0) -> list[tuple[str, Discretisation]]:
    """(scheme label, discretisation) of fdtd's default and best-practice forms [E64]-[E66]."""
    cls = get_method("fdtd")
    return [("fdtd", cls.scheme_label(opts), _disc(dx, 1.0, cfl, **opts))
            for opts in ({}, *cls.best_forms)]


def stability_table():
    import pandas as pd

    rows = [dict(method=scheme, kernel="", h_ratio=np.nan, cfl_max=cfl_limit(method, disc))
            for method, scheme, disc in _grid_forms(0.1) + _rbffd_forms(0.1)]
    for method in ("sph", "csph"):
        for kernel in ("cubic", "wendland"):
            for hr in RATIOS[::5]:
                rows.append(dict(method=method, kernel=kernel, h_ratio=hr,
                                 cfl_max=cfl_limit(method, _disc(1.0, hr, 0.1, kernel), n=121)))
    return pd.DataFrame(rows)


def plane_wave_tables(pw: PlaneWave):
    """Predicted c_num/c0 at the plane wave's frequency and eps_pre vs h/dx (dx 0.05, C 0.35)
    and vs dx (h/dx 1.5, C 0.35): the sweep-ratio and sweep-dx studies' settings."""
    import pandas as pd

    rows = []
    for method, kernel in (("sph", "cubic"), ("sph", "wendland"), ("csph", "cubic"), ("fdtd", "")):
        for sweep, values in (("h_ratio", RATIOS), ("dx", SPACINGS)):
            for v in values:
                dx, hr = (0.05, v) if sweep == "h_ratio" else (v, 1.5)
                disc = _disc(dx, hr, 0.35, kernel or "cubic", pw.c0)
                try:
                    k_num = plane_wave_wavenumber(method, disc, pw)
                    eps = predicted_plane_wave_error(method, disc, pw)
                except ValueError:  # no root: the scheme cannot carry omega at this setting
                    k_num, eps = np.nan, np.nan
                rows.append(dict(sweep=sweep, method=method, kernel=kernel, dx=dx, h_ratio=hr,
                                 cfl=0.35, c_ratio=pw.omega / (k_num * pw.c0), eps_pre_predicted=eps))
    return pd.DataFrame(rows)


def measured_runs(pw: PlaneWave):
    """A few direct sph runs of the plane wave (C 0.35) to set against the prediction."""
    import pandas as pd

    from ..study.case import run_case
    from methods import resolve_discretisation

    from tqdm import tqdm

    rows = []
    cases = [("h_ratio", 0.05, hr) for hr in RUN_RATIOS] + [("dx", dx, 1.5) for dx in RUN_SPACINGS]
    for sweep, dx, hr in tqdm(cases, desc="dispersion: plane-wave runs", unit="run"):
        disc = resolve_discretisation(pw, dx=dx, h_ratio=hr, cfl=0.35)
        rec = run_case(pw, "sph", disc, [pw.t_end], keep_fields=False).records[-1]
        rows.append(dict(sweep=sweep, method="sph", kernel="cubic", dx=dx, h_ratio=hr, cfl=0.35,
                         eps_pre_measured=rec["eps_pre"],
                         eps_pre_predicted=predicted_plane_wave_error("sph", disc, pw)))
    return pd.DataFrame(rows)


def figures(out, phase, pwt, measured) -> None:
    from ..output import style

    plt = style.pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), sharey=True)
    sel = phase[(phase.cfl == 0.1) & (phase.angle_deg == 0.0)]
    for ax, (method, kernel) in zip(axes, (("sph", "cubic"), ("sph", "wendland"), ("csph", "cubic"))):
        for hr, g in sel[(sel.method == method) & (sel.kernel == kernel)].groupby("h_ratio"):
            ax.semilogx(g.ppw, g.c_ratio, label=f"h/dx = {hr:g}")
        for scheme, ls in (("fdtd", "k--"), ("fdtd4", "k-."), ("fdtd4-dablain", "k:"),
                           *((f"rbffd-d{d}", f"C4{ls}") for d, ls in zip(RBFFD_DEGREES,
                                                                         ("--", "-.", ":")))):
            f = sel[sel.method == scheme]
            ax.semilogx(f.ppw, f.c_ratio, ls, label={"fdtd": "fdtd (Yee)"}.get(scheme, scheme))
        ax.axhline(1.0, color="0.6", lw=0.6)
        ax.set_title(f"{method}, {kernel} (C = 0.1, along x)")
        ax.set_xlabel("points per wavelength")
        ax.set_ylim(0.6, 1.1)
        ax.set_xticks([2, 3, 5, 10, 20, 40, 60], ["2", "3", "5", "10", "20", "40", "60"])
        ax.minorticks_off()
        ax.legend(fontsize=7)
    axes[0].set_ylabel("c_num / c0")
    style.save(fig, out / "phase_speed", ("png", "svg"))
    for sweep, xlabel in (("h_ratio", "h/dx (dx = 0.05 m)"), ("dx", "dx (m) (h/dx = 1.5)")):
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
        for (method, kernel), g in pwt[pwt.sweep == sweep].groupby(["method", "kernel"]):
            lab = f"{method} {kernel}".strip()
            a1.plot(g[sweep], g.c_ratio, label=lab)
            a2.plot(g[sweep], g.eps_pre_predicted, label=f"{lab} predicted")
        m = measured[measured.sweep == sweep] if measured is not None else None
        if m is not None and len(m):
            a2.plot(m[sweep], m.eps_pre_measured, "ko", label="sph cubic measured")
        a1.axhline(1.0, color="0.6", lw=0.6)
        a1.set_ylabel("c_num / c0 at 800 rad/s")
        a2.set_ylabel("eps_pre of the plane wave at 45 ms")
        for a in (a1, a2):
            a.set_xlabel(xlabel)
            a.legend(fontsize=7)
        style.save(fig, out / f"plane_wave_{sweep}", ("png", "svg"))


def summary(pwt, measured) -> str:
    """A short explanation with the headline numbers, written beside the tables."""
    pick = lambda m, k, hr: pwt[(pwt.sweep == "h_ratio") & (pwt.method == m) & (pwt.kernel == k)
                                & np.isclose(pwt.h_ratio, hr)].iloc[0]
    lines = ["# Dispersion analysis (written by `harness dispersion`)", "",
             __doc__.strip().split("\n\n", 1)[1].replace("\n", " "), "",
             "Plane wave (800 rad/s, dx 0.05 m, C 0.35): phase speed and the eps_pre at 45 ms "
             "that the phase lag alone predicts:", "",
             "| method | h/dx | c_num/c0 | eps_pre predicted |", "|---|---:|---:|---:|"]
    for m, k, hr in (("sph", "cubic", 1.44), ("sph", "cubic", 2.0), ("sph", "wendland", 2.0),
                     ("csph", "cubic", 1.44), ("csph", "cubic", 2.0), ("fdtd", "", 2.0)):
        r = pick(m, k, hr)
        lines.append(f"| {m} {k} | {hr:g} | {r.c_ratio:.5f} | {r.eps_pre_predicted:.4f} |")
    if measured is not None:
        lines += ["", "Direct sph (cubic) runs against the prediction:", "",
                  "| dx | h/dx | eps_pre measured | predicted |", "|---:|---:|---:|---:|"]
        lines += [f"| {r.dx:g} | {r.h_ratio:g} | {r.eps_pre_measured:.4f} | "
                  f"{r.eps_pre_predicted:.4f} |" for r in measured.itertuples()]
    lines += ["", "Files: phase_speed.csv (c_num/c0 and amplification vs points per wavelength, "
              "C, angle, h/dx, kernel), stability.csv (Courant limit on the regular lattice; free "
              "edges can lower it), plane_wave_prediction.csv, plane_wave_measured.csv, and the "
              "figures phase_speed, plane_wave_h_ratio, plane_wave_dx (PNG and SVG).", ""]
    return "\n".join(lines)

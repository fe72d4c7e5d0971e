"""Plane Gaussian pulse meeting a planar interface between two fluids, at normal incidence
[E45]-[E49] or obliquely below the critical angle [E60]-[E63], exact as incident, reflected and
transmitted copies (docs/interface-problem.md)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real

import numpy as np

from .base import Boundary, Defaults, Domain, ExactFields, Medium, Problem
from .geometry import Geometry, HalfPlane, MaterialRegion

#: named contrasts: (rho1, c1, rho2, c2); medium 1 holds the pulse, medium 2 is beyond
CONTRASTS = {
    "moderate": (1.0, 340.0, 2.0, 510.0),  # the suite's default medium; rho x2, c x1.5
    "air-water": (1.2, 343.0, 1000.0, 1480.0),  # Z2/Z1 = 3596: R = 0.99944
}

#: support half-width of the Gaussian in units of b (amplitude 2^-9 there), as in [E31]
SUPPORT = 3.0
#: longest edge piece of the oblique arrival bound [E61] (m): each piece's own minima and
#: distance, so that an edge radiating at one end does not count as radiating all along
EDGE_PIECE = 0.25


@dataclass(frozen=True)
class InterfacePulse(Problem):
    """A plane Gaussian pulse in medium 1 meeting medium 2 at normal incidence [E45].

    The interface is the line through the origin with unit normal ``n = (cos phi, sin phi)``
    (``phi`` in degrees: 0 aligned with the lattice); medium 2 is ``x . n >= 0``, declared as a
    ``MaterialRegion(HalfPlane(...))``, medium 1 is the background. The pulse
    ``A exp(-ln2 s^2/b^2)`` starts centred at ``-d0 n`` (``d0 = 4 b``) travelling along ``n``;
    the exact solution is the incident, reflected (``R``) and transmitted (``T``, width
    ``b c2/c1``) copies [E45]-[E46]. Media from ``contrast`` ("moderate" or "air-water"),
    any of ``rho1, c1, rho2, c2`` overriding it.

    Outputs at ``d0/c1`` (pulse centred on the interface) and ``(d0 + 4 b)/c1`` (reflected and
    transmitted pulses b and ``b c2/c1`` clear of it), rounded to 0.1 ms. Errors are taken where
    no signal from the truncated edges can have arrived by ``t`` [E47]-[E49]; the domain is
    sized so that the region keeps the pulses [E49].

    ``incidence`` (degrees, default 0: the above, unchanged) tilts the pulse's direction from n
    by that angle towards ``tau = (-sin phi, cos phi)``: Snell's law, the oblique R and T
    [E60], the same output times along the normal through the origin [E62], an arrival bound
    over 0.25 m edge pieces [E61] and its own domain [E62]-[E63]. At or beyond the critical
    angle ``asin(c1/c2)`` it is refused (total reflection is not a plane copy).
    """

    A: float = 1.0
    b: float = 0.5
    phi: float = 0.0
    contrast: str = "moderate"
    rho1: float | None = None
    c1: float | None = None
    rho2: float | None = None
    c2: float | None = None
    incidence: float = 0.0

    name = "interface"
    defaults = Defaults(dx=0.12, h_ratio=1.44, cfl=0.1)

    def __post_init__(self) -> None:
        if not isinstance(self.contrast, str) or self.contrast not in CONTRASTS:
            raise ValueError(f"interface: unknown contrast {self.contrast!r}; valid choices: "
                             f"{', '.join(CONTRASTS)}")
        for f, v in zip(("rho1", "c1", "rho2", "c2"), CONTRASTS[self.contrast]):
            if getattr(self, f) is None:
                object.__setattr__(self, f, v)  # describe() then records the media used
        for f in ("A", "b", "phi", "rho1", "c1", "rho2", "c2", "incidence"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, Real) or not math.isfinite(v):
                raise ValueError(f"interface: {f} must be a finite number, got {v!r}")
            object.__setattr__(self, f, float(v))
        for f in ("b", "rho1", "c1", "rho2", "c2"):
            if getattr(self, f) <= 0:
                raise ValueError(f"interface: {f} must be positive, got {getattr(self, f)!r}")
        if self.A == 0:
            raise ValueError("interface: the amplitude A must be non-zero")
        if not 0.0 <= self.incidence < 90.0:
            raise ValueError(f"interface: incidence must be in [0, 90) degrees, got "
                             f"{self.incidence!r}")
        if (self.c2 / self.c1) * math.sin(math.radians(self.incidence)) >= 1.0:
            crit = math.degrees(math.asin(self.c1 / self.c2))
            raise ValueError(
                f"interface: incidence {self.incidence:g} degrees is at or beyond the critical "
                f"angle asin(c1/c2) = {crit:.4g} degrees: total reflection makes the transmitted "
                f"field evanescent and phase-shifts the reflected pulse, which is not a plane copy")
        # the region must keep points at both output times (it does by construction [E49];
        # this guards the construction against future edits)
        for t in self.output_times:
            if not np.any(self.error_region(*self._probe_points(), t)):
                raise ValueError(f"interface: the error region is empty at t = {t:g} s")
        if self.incidence != 0.0:
            # [E63]: the oblique domain is sized for it; guard the peaks the study measures
            for t, (px, py) in zip(self.output_times, self.peak_points()):
                if not np.all(self.error_region(px, py, t)):
                    raise ValueError(f"interface: the error region misses a pulse peak at "
                                     f"t = {t:g} s")

    # --- media and coefficients [E46] ---------------------------------------------------------
    @property
    def medium(self) -> Medium:
        return Medium(self.c1, self.rho1)

    @property
    def medium2(self) -> Medium:
        return Medium(self.c2, self.rho2)

    @property
    def Z1(self) -> float:
        return self.rho1 * self.c1

    @property
    def Z2(self) -> float:
        return self.rho2 * self.c2

    @property
    def angles(self) -> tuple[float, float, float, float]:
        """[E60] ``(cos, sin)`` of the incidence angle and of the transmission angle (Snell:
        ``sin theta_t = (c2/c1) sin theta_i``); exactly (1, 0, 1, 0) at normal incidence."""
        ti = math.radians(self.incidence)
        st = (self.c2 / self.c1) * math.sin(ti)
        return math.cos(ti), math.sin(ti), math.sqrt(1.0 - st * st), st

    @property
    def R(self) -> float:
        """[E46]/[E60] pressure reflection coefficient ``(Z2 ci - Z1 ct)/(Z2 ci + Z1 ct)``
        (``(Z2 - Z1)/(Z2 + Z1)`` at normal incidence, bit for bit: the cosines are 1.0)."""
        ci, _, ct, _ = self.angles
        return (self.Z2 * ci - self.Z1 * ct) / (self.Z2 * ci + self.Z1 * ct)

    @property
    def T(self) -> float:
        """[E46]/[E60] pressure transmission coefficient ``2 Z2 ci/(Z2 ci + Z1 ct) = 1 + R``."""
        ci, _, ct, _ = self.angles
        return 2.0 * self.Z2 * ci / (self.Z2 * ci + self.Z1 * ct)

    @property
    def directions(self) -> dict[str, tuple[float, float]]:
        """[E60] unit propagation directions of the three copies in (x, y): incident ``k_i``
        (n turned by theta_i towards tau), reflected (``k_i`` mirrored in the interface) and
        transmitted ``k_t`` (n turned by theta_t)."""
        ci, si, ct, st = self.angles
        nx, ny = self.normal
        frame = lambda a, b: (a * nx - b * ny, a * ny + b * nx)  # a n + b tau
        return {"incident": frame(ci, si), "reflected": frame(-ci, si),
                "transmitted": frame(ct, st)}

    @property
    def normal(self) -> tuple[float, float]:
        """Unit normal n of the interface, from medium 1 into medium 2 (the pulse's direction)."""
        p = math.radians(self.phi)
        return math.cos(p), math.sin(p)

    @property
    def d0(self) -> float:
        """Initial distance of the pulse's centre from the interface."""
        return 4.0 * self.b

    @property
    def geometry(self) -> Geometry:
        nx, ny = self.normal
        # HalfPlane's normal points out of the region, back into medium 1: -n
        return Geometry(regions=(MaterialRegion(HalfPlane(point=(0.0, 0.0), normal=(-nx, -ny)),
                                                self.medium2),))

    @property
    def boundary(self) -> Boundary:
        return Boundary(edges="truncated")

    @property
    def amplitude(self) -> float:
        return self.A

    # --- times and domain [E49] ---------------------------------------------------------------
    @property
    def output_times(self) -> tuple[float, float]:
        t1 = round(self.d0 / self.c1, 4)
        t2 = round((self.d0 + 4.0 * self.b) / self.c1, 4)
        return (t1, t2)

    @property
    def t_end(self) -> float:
        return self.output_times[-1]

    def frame_box(self) -> tuple[float, float, float]:
        """(B, F, H) of [E49] ([E62] for oblique incidence): the pulse-frame rectangle
        ``-B <= xi <= F``, ``|sigma| <= H`` (xi along n, sigma along the interface) whose
        bounding box is the domain."""
        if self.incidence != 0.0:
            return self._frame_box_oblique()
        b, d0, c1, c2 = self.b, self.d0, self.c1, self.c2
        t2 = self.output_times[-1]
        r = c2 / c1
        back = c1 * t2 - d0 + SUPPORT * b + b  # reflected support b short of it at t2
        front = r * (c1 * t2 - d0 + SUPPORT * b) + b  # transmitted support b r short at t2
        lateral = max(c1 * t2, c2 * t2 - max(r - 1.0, 0.0) * (d0 - SUPPORT * b))
        return back, front, lateral + 4.0 * b  # keeps |sigma| < 4 b (at least) at t2

    def _frame_box_oblique(self) -> tuple[float, float, float]:
        """[E62]: a lateral edge radiates from t = 0 (the tilted pulse meets it at once), so
        its signal may have run ``max(c1, c2) t2``: H is 4 b beyond that. The back edge is
        b beyond the reflected support on the normal through the origin at t2 (``w/ci`` of
        half width, w = 3 b) and deep enough that the initial incident support meets its line
        only at ``sigma >= H``, beyond the lateral edge; the front edge b beyond the
        transmitted support there (half width ``r w/ct``)."""
        b, d0, c1, c2 = self.b, self.d0, self.c1, self.c2
        ci, si, ct, _ = self.angles
        t2 = self.output_times[-1]
        w = SUPPORT * b
        lateral = max(c1, c2) * t2 + 4.0 * b
        back = max((c1 * t2 - d0 + w) / ci + b, (lateral * si + d0 + w) / ci)
        front = (c2 / c1) * (c1 * t2 - d0 + w) / ct + b
        return back, front, lateral

    @property
    def domain(self) -> Domain:
        B, F, H = self.frame_box()
        nx, ny = self.normal
        xs = [xi * nx - s * ny for xi in (-B, F) for s in (-H, H)]
        ys = [xi * ny + s * nx for xi in (-B, F) for s in (-H, H)]
        lo = lambda v: math.floor(2.0 * v) / 2.0  # outward to half metres
        hi = lambda v: math.ceil(2.0 * v) / 2.0
        return Domain(lo(min(xs)), hi(max(xs)), lo(min(ys)), hi(max(ys)))

    # --- exact solution [E45] -----------------------------------------------------------------
    def _g(self, s: np.ndarray) -> np.ndarray:
        return self.A * np.exp(-math.log(2.0) * (s / self.b) ** 2)

    def xi(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Signed distance from the interface, ``x . n`` (negative in medium 1)."""
        nx, ny = self.normal
        return x * nx + y * ny

    def sigma(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Coordinate along the interface, ``x . tau`` with ``tau = (-sin phi, cos phi)``."""
        nx, ny = self.normal
        return -x * ny + y * nx

    def peak_points(self) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
        """[E63] per output time, points on the copies' centre lines on the normal through the
        origin: t1 the origin (the incident centre line crosses the interface there), t2 the
        reflected and the transmitted centres, at ``xi = -s/ci`` and ``r s/ct``
        (``s = c1 t2 - d0``)."""
        ci, _, ct, _ = self.angles
        nx, ny = self.normal
        s = self.c1 * self.output_times[-1] - self.d0
        xi2 = np.array([-s / ci, (self.c2 / self.c1) * s / ct])
        return (np.zeros(1), np.zeros(1)), (xi2 * nx, xi2 * ny)

    def in_medium2(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Points of medium 2, as the declared geometry has it (the interface line included)."""
        return self.geometry.regions[0].shape.contains(x, y)

    def copies(self, x: np.ndarray, y: np.ndarray, t: float) -> dict[str, np.ndarray]:
        """The three copies' pressures [E45]/[E60] at every point (each formula everywhere)."""
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return self.copies_frame(self.xi(x, y), self.sigma(x, y), t)

    def copies_xi(self, xi: np.ndarray, t: float) -> dict[str, np.ndarray]:
        """[E45] as functions of the signed distance xi from the interface, on the normal
        through the origin (sigma = 0; everywhere at normal incidence)."""
        xi = np.asarray(xi, dtype=float)
        return self.copies_frame(xi, np.zeros_like(xi), t)

    def copies_frame(self, xi: np.ndarray, sigma: np.ndarray, t: float) -> dict[str, np.ndarray]:
        """[E45]/[E60] in the interface frame: each copy ``g(m k . x + d0 - c1 t)`` with k its
        direction and m = 1 (medium 1) or c1/c2 (medium 2). At normal incidence the cosines
        are 1.0 and the sines 0.0, so the arguments are [E45]'s bit for bit."""
        xi, sigma = np.asarray(xi, dtype=float), np.asarray(sigma, dtype=float)
        c1, d0 = self.c1, self.d0
        ci, si, ct, st = self.angles
        return {"incident": self._g(xi * ci + sigma * si + d0 - c1 * t),
                "reflected": self.R * self._g(-xi * ci + sigma * si + d0 - c1 * t),
                "transmitted": self.T * self._g((c1 / self.c2) * (xi * ct + sigma * st)
                                                + d0 - c1 * t)}

    def exact(self, x: np.ndarray, y: np.ndarray, t: float) -> ExactFields:
        """[E45]/[E60]: incident + reflected in medium 1, transmitted in medium 2; velocity
        ``p/Z k`` per copy (k its direction), ``rho' = p'/c^2`` of the local medium."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        k = self.copies(x, y, float(t))
        two = self.in_medium2(x, y)
        ci, si, ct, st = self.angles
        p = np.where(two, k["transmitted"], k["incident"] + k["reflected"])
        un = np.where(two, k["transmitted"] * ct / self.Z2,
                      (k["incident"] - k["reflected"]) * ci / self.Z1)
        c = np.where(two, self.c2, self.c1)
        nx, ny = self.normal
        u, v = un * nx, un * ny
        if self.incidence != 0.0:  # skipped at normal incidence: [E45]'s operations exactly
            ut = np.where(two, k["transmitted"] * st / self.Z2,
                          (k["incident"] + k["reflected"]) * si / self.Z1)
            u, v = u - ut * ny, v + ut * nx
        return ExactFields(p=p, u=u, v=v, rho=p / c**2)

    # --- error region [E47]-[E49] -------------------------------------------------------------
    def _act1(self, xi: np.ndarray) -> np.ndarray:
        """[E47] in medium 1 (xi <= 0, the limit at 0 included): incident, else reflected."""
        c1, d0, w = self.c1, self.d0, SUPPORT * self.b
        inc = np.where(xi >= -d0 - w, np.maximum(0.0, xi + d0 - w) / c1, np.inf)
        return np.minimum(inc, (d0 - xi - w) / c1)

    def _act2(self, xi: np.ndarray) -> np.ndarray:
        """[E47] in medium 2 (xi >= 0): the transmitted copy's leading edge."""
        return (self.d0 - SUPPORT * self.b + (self.c1 / self.c2) * xi) / self.c1

    def activation(self, xi: np.ndarray) -> np.ndarray:
        """[E47] earliest t >= 0 at which a copy's support (|s| <= 3 b) covers a point at xi
        (normal incidence)."""
        xi = np.asarray(xi, dtype=float)
        return np.where(xi < 0, self._act1(np.minimum(xi, 0.0)), self._act2(np.maximum(xi, 0.0)))

    def _phase0(self, xi: np.ndarray, sigma: np.ndarray) -> dict[str, np.ndarray]:
        """[E61] each copy's argument at t = 0, ``m k . x + d0``: the copy covers x when
        ``|phase0 - c1 t| <= 3 b``."""
        ci, si, ct, st = self.angles
        return {"incident": xi * ci + sigma * si + self.d0,
                "reflected": -xi * ci + sigma * si + self.d0,
                "transmitted": (self.c1 / self.c2) * (xi * ct + sigma * st) + self.d0}

    def _act_copy(self, phase0: np.ndarray) -> np.ndarray:
        """[E61] earliest t >= 0 with ``|phase0 - c1 t| <= w``: ``max(0, phase0 - w)/c1``, or
        inf if the support passed before t = 0 (a tolerance of 1e-12 m counts touching)."""
        w = SUPPORT * self.b
        return np.where(phase0 + w >= -1e-12, np.maximum(0.0, phase0 - w) / self.c1, np.inf)

    def _act_media(self, xi: np.ndarray, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """[E61] the medium-1 activation (incident or reflected) and the medium-2 one
        (transmitted), each formula everywhere."""
        ph = self._phase0(xi, sigma)
        a1 = np.minimum(self._act_copy(ph["incident"]), self._act_copy(ph["reflected"]))
        return a1, self._act_copy(ph["transmitted"])

    def activation_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """[E61] earliest t >= 0 at which a copy's support covers (x, y), any incidence (at
        normal incidence it equals :meth:`activation` of xi)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        a1, a2 = self._act_media(self.xi(x, y), self.sigma(x, y))
        return np.where(self.in_medium2(x, y), a2, a1)

    def edges(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """The four edge segments of the domain, as point pairs."""
        d = self.domain
        c = [(d.xmin, d.ymin), (d.xmax, d.ymin), (d.xmax, d.ymax), (d.xmin, d.ymax)]
        return [(c[i], c[(i + 1) % 4]) for i in range(4)]

    def _edge_minima(self, pa, pb) -> tuple[float, float, float]:
        """(a1, A1, a2) of [E48] for one edge: min of the activation over its medium-1 part,
        min of activation + k |xi| there (k = 1/c1 - 1/c2), min over its medium-2 part
        (inf for an empty part). Piecewise linear in xi: minima at ends or breakpoints."""
        xa, xb = sorted((float(self.xi(*pa)), float(self.xi(*pb))))
        k = 1.0 / self.c1 - 1.0 / self.c2
        w = SUPPORT * self.b
        breaks = np.array([-self.d0 - w, -self.d0 + w, 0.0])

        def cand(lo, hi):
            if lo > hi:
                return np.array([])
            return np.concatenate([[lo, hi], breaks[(breaks >= lo) & (breaks <= hi)]])

        p1, p2 = cand(xa, min(xb, 0.0)), cand(max(xa, 0.0), xb)
        # the medium-1 part is xi < 0; its infimum at xi -> 0- is the medium-1 formula at 0
        a1 = float(np.min(self._act1(p1))) if xa < 0 else math.inf
        A1 = float(np.min(self._act1(p1) + k * np.abs(p1))) if xa < 0 else math.inf
        a2 = float(np.min(self._act2(p2))) if p2.size else math.inf
        return a1, A1, a2

    def edge_pieces(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """[E61] the edges cut into equal pieces no longer than EDGE_PIECE."""
        out = []
        for (ax, ay), (bx, by) in self.edges():
            n = max(1, math.ceil(math.hypot(bx - ax, by - ay) / EDGE_PIECE - 1e-9))
            ends = [(ax + (bx - ax) * i / n, ay + (by - ay) * i / n) for i in range(n + 1)]
            out += list(zip(ends[:-1], ends[1:]))
        return out

    def _piece_minima(self, pa, pb) -> tuple[float, float, float]:
        """(a1, A1, a2) of [E61] over one piece: [E48]'s minima with the oblique activation.
        Along the piece xi, sigma and each copy's phase0 are linear in the parameter l, the
        activations piecewise linear with breaks where phase0 = +-w; the minima are at the
        piece's ends, its crossing of xi = 0 or those breaks (the medium-1 formulas taken at
        xi = 0 for the infimum as xi -> 0-)."""
        (ax, ay), (bx, by) = pa, pb
        xa, xb = float(self.xi(ax, ay)), float(self.xi(bx, by))
        sa, sb = float(self.sigma(ax, ay)), float(self.sigma(bx, by))
        w = SUPPORT * self.b
        p0a, p0b = self._phase0(xa, sa), self._phase0(xb, sb)
        ls = [0.0, 1.0]
        for c in p0a:
            dp = p0b[c] - p0a[c]
            if dp != 0.0:
                ls += [(v - p0a[c]) / dp for v in (w, -w)]
        if xb != xa:
            ls.append(-xa / (xb - xa))
        ls = np.array(sorted(v for v in ls if 0.0 <= v <= 1.0))
        xi = xa + ls * (xb - xa)
        if xa == 0.0 or xb == 0.0 or np.any((ls > 0) & (ls < 1) & (np.abs(xi) < 1e-12)):
            xi = np.where(np.abs(xi) < 1e-12, 0.0, xi)  # the crossing exactly on the interface
        sg = sa + ls * (sb - sa)
        act1, act2 = self._act_media(xi, sg)
        one, two = xi <= 0.0, xi >= 0.0
        has1 = min(xa, xb) < 0.0  # a medium-1 part (xi < 0) exists
        k = 1.0 / self.c1 - 1.0 / self.c2
        a1 = float(np.min(act1[one])) if has1 else math.inf
        A1 = float(np.min(act1[one] + k * np.abs(xi[one]))) if has1 else math.inf
        a2 = float(np.min(act2[two])) if two.any() else math.inf
        return a1, A1, a2

    def arrival_bound(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """[E48] ([E61] for oblique incidence) lower bound of the time at which any
        edge-generated signal reaches (x, y): [E48]'s four cases per edge, D the distance to
        the edge's line; at oblique incidence per edge piece, D the distance to the piece (not
        to its line) and the minima over the piece alone."""
        if self.incidence != 0.0:
            return self._bound(x, y, self.edge_pieces(), self._piece_minima, True)
        return self._bound(x, y, self.edges(), self._edge_minima, False)

    def _bound(self, x, y, segments, minima, to_segment: bool) -> np.ndarray:
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        c1, c2 = self.c1, self.c2
        delta = np.maximum(-self.xi(x, y), 0.0)  # distance into medium 1
        two = self.in_medium2(x, y)
        k = 1.0 / c1 - 1.0 / c2
        out = np.full(x.shape, np.inf)
        for pa, pb in segments:
            (ax, ay), (bx, by) = pa, pb
            lx, ly = bx - ax, by - ay
            if to_segment:
                lam = np.clip(((x - ax) * lx + (y - ay) * ly) / (lx * lx + ly * ly), 0.0, 1.0)
                D = np.hypot(x - ax - lam * lx, y - ay - lam * ly)
            else:
                D = np.abs((x - ax) * ly - (y - ay) * lx) / math.hypot(lx, ly)
            a1, A1, a2 = minima(pa, pb)
            if c2 <= c1:  # medium 2 no faster: c1 bounds every speed
                L = min(a1, a2) + D / c1
            else:
                L1 = np.minimum(a1 + np.minimum(D / c1, D / c2 + k * delta),
                                a2 + D / c2 + k * delta)
                L = np.where(two, np.minimum(A1, a2) + D / c2, L1)
            out = np.minimum(out, L)
        return out

    def error_region(self, x: np.ndarray, y: np.ndarray, t: float | None = None) -> np.ndarray:
        """[E49]/[E61]: the points no edge-generated signal can have reached by t (t = None:
        the last output time)."""
        t = self.output_times[-1] if t is None else float(t)
        return self.arrival_bound(x, y) > t

    def _probe_points(self) -> tuple[np.ndarray, np.ndarray]:
        """A 0.1 m grid over the domain (for the non-emptiness check)."""
        d = self.domain
        xs = np.arange(d.xmin, d.xmax + 1e-9, 0.1)
        ys = np.arange(d.ymin, d.ymax + 1e-9, 0.1)
        return tuple(a.ravel() for a in np.meshgrid(xs, ys))

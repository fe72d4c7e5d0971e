"""Method interface: discretisation parameters, sampled fields, and the solver protocol."""
from __future__ import annotations

import inspect
import json
import math
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from problems.base import ExactFields, Problem
from problems.exceptions import DivergenceError

from .options import MethodOptions

LAYOUTS = ("regular", "perturbed")
#: fields of :class:`Discretisation` common to every method (options come after them)
COMMON_FIELDS = ("dx", "h", "dt", "layout", "delta", "seed")


@dataclass(frozen=True)
class Discretisation:
    """Everything a method needs beyond the problem: dx lattice spacing (m), h smoothing length
    (m, particle methods), dt time step (s), the layout [E23] (layout, delta, seed), and
    ``options``, the method options given (name, value) pairs, each method reading its own
    (:class:`methods.options.MethodOptions`)."""

    dx: float
    h: float
    dt: float
    layout: str = "regular"
    delta: float = 0.0
    seed: int = 0
    options: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def make(cls, dx: float, h: float, dt: float, layout: str = "regular", delta: float = 0.0,
             seed: int = 0, **options) -> Discretisation:
        """From keyword options (the flat form stored in case records)."""
        return cls(dx=dx, h=h, dt=dt, layout=layout, delta=delta, seed=seed,
                   options=tuple(sorted(options.items())))

    @classmethod
    def from_dict(cls, d: dict) -> Discretisation:
        """Inverse of :meth:`as_dict` / :meth:`identity`."""
        return cls.make(**d)

    def cfl(self, c0: float) -> float:
        """Courant number [E12]."""
        return c0 * self.dt / self.dx

    def as_dict(self) -> dict:
        """Flat form: the common fields, then every option given."""
        return {**{k: getattr(self, k) for k in COMMON_FIELDS}, **dict(self.options)}

    def identity(self, method: type[Method]) -> dict:
        """The fields that determine ``method``'s numbers: the common fields and the method's
        own options with their defaults filled. A case's key is built from this, so an option
        of one method never separates another method's cases."""
        opts = method.Options.from_mapping(dict(self.options))
        return {**{k: getattr(self, k) for k in COMMON_FIELDS}, **opts.as_dict()}


def resolve_discretisation(problem: Problem, dx: float | None = None, h: float | None = None,
                           h_ratio: float | None = None, dt: float | None = None,
                           cfl: float | None = None, method: type | None = None,
                           **options) -> Discretisation:
    """Fill dx, h, dt from the problem defaults; explicit h beats h/dx, explicit dt beats C.
    With ``method``, a method that has its own Courant number (:meth:`Method.default_cfl`)
    takes it where neither dt nor C is given (a study's case of that method)."""
    d = problem.defaults
    dx = d.dx if dx is None else dx
    if h is None:
        h = dx * h_ratio if h_ratio is not None else (d.h if d.h is not None else dx * d.h_ratio)
    if dt is None and cfl is None and method is not None:
        cfl = method.default_cfl(Discretisation.make(dx=float(dx), h=float(h), dt=1.0,
                                                     **options))
    if dt is None:
        if cfl is None:
            cfl = d.cfl
        dt = d.dt if cfl is None else cfl * dx / problem.max_sound_speed
    return Discretisation.make(dx=float(dx), h=float(h), dt=float(dt), **options)


@dataclass
class Samples:
    """One field's values at its own points and time (FDTD fields are staggered)."""

    x: np.ndarray
    y: np.ndarray
    t: float
    values: np.ndarray


@dataclass
class Fields:
    """p', u, v, rho' at output step ``step`` (nominal time ``t = step*dt``)."""

    step: int
    t: float
    p: Samples
    u: Samples
    v: Samples
    rho: Samples


@dataclass
class ProbeSeries:
    """p' at fixed points, recorded at given step numbers during :meth:`Method.advance_to`.

    ``values[i, k]`` is p' at point i after step ``steps[k]`` (NaN until reached)."""

    x: np.ndarray
    y: np.ndarray
    steps: np.ndarray
    values: np.ndarray
    next: int = 0

    @classmethod
    def at(cls, x, y, steps) -> ProbeSeries:
        x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
        steps = np.unique(np.asarray(steps, dtype=np.int64))
        return cls(x, y, steps, np.full((x.size, steps.size), np.nan))


#: the file beside a method's module declaring its best-practice Courant numbers
BEST_CFL_FILE = "best_cfl.json"


@dataclass
class Timings:
    """Wall and CPU seconds by phase. Phases are exclusive: a phase timed inside another (a
    neighbour rebuild inside a step) is subtracted from the outer one, so the phases add up to
    the total and can be compared side by side."""

    wall: dict = field(default_factory=dict)
    cpu: dict = field(default_factory=dict)
    _inner: list = field(default_factory=list, repr=False)

    def add(self, phase: str, wall: float, cpu: float) -> None:
        self.wall[phase] = self.wall.get(phase, 0.0) + wall
        self.cpu[phase] = self.cpu.get(phase, 0.0) + cpu


class timed:
    """Context manager adding the wall and process-CPU time of a block, minus that of blocks
    timed inside it, to ``timings[phase]``."""

    def __init__(self, timings: Timings, phase: str):
        self.timings, self.phase = timings, phase

    def __enter__(self):
        self.timings._inner.append([0.0, 0.0])
        self.w, self.c = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc):
        w, c = time.perf_counter() - self.w, time.process_time() - self.c
        iw, ic = self.timings._inner.pop()
        self.timings.add(self.phase, w - iw, c - ic)
        if self.timings._inner:
            self.timings._inner[-1][0] += w
            self.timings._inner[-1][1] += c
        return False


class Method(ABC):
    """A time-domain solver for one problem and discretisation.

    A method declares ``name``, ``layouts``, its ``Options`` dataclass, its Courant limit, its
    memory model (:meth:`bytes_per_point`) and plot ``style``. Construction checks and sets up;
    :meth:`advance_to` runs the one stepping loop of the suite (chunks of ``check_every``
    steps, a blow-up check after each, the step phase timed) over the solver's
    :meth:`_advance`, and returns the fields where they live (:meth:`fields`).
    """

    name: str = ""
    layouts: tuple[str, ...] = LAYOUTS
    Options: type[MethodOptions] = MethodOptions
    #: matplotlib line style of this method in every figure
    style: dict = {}
    #: cost family, which studies use to pick affordable levels: "particle" or "grid"
    family: str = "particle"
    #: check the fields for blow-up every this many steps
    check_every: int = 20

    def __init__(self, problem: Problem, disc: Discretisation):
        self.check(problem, disc)  # refuse before any allocation
        self.problem, self.disc = problem, disc
        self.opts = self.Options.from_mapping(dict(disc.options))
        self.step = 0
        self.timings = Timings()
        self.info: dict = {}
        with timed(self.timings, "setup"):
            self._setup()

    def _exact(self, x: np.ndarray, y: np.ndarray, t: float) -> ExactFields:
        """The problem's exact solution at (x, y, t), for initial and driven values; timed as
        its own phase ``exact``, so no solver phase counts it (a table of the exact solution
        is the problem's cost, not the method's)."""
        with timed(self.timings, "exact"):
            return self.problem.exact(x, y, t)

    @abstractmethod
    def _setup(self) -> None:
        """Allocate and initialise the fields (timed as the set-up phase)."""

    @classmethod
    def cfl_limit(cls, disc: Discretisation) -> float | None:
        """Largest stable Courant number, or None when no hard limit is known."""
        return None

    @classmethod
    def default_cfl(cls, disc: Discretisation) -> float | None:
        """The method's own Courant number where a case gives none, or None for the
        problem's (the published protocol's C 0.1 for the particle methods and FDTD)."""
        return None

    @classmethod
    def scheme(cls, options: dict) -> str:
        """The scheme a run with these options is (``scheme_label`` where a method has forms
        that studies show apart, e.g. ``fdtd4``), else the method's name."""
        label = getattr(cls, "scheme_label", None)
        return label(options) if label else cls.name

    @classmethod
    def best_cfl(cls, problem: Problem, disc: Discretisation) -> float | None:
        """This scheme's best-practice Courant number on the problem's family (``family``),
        as the courant study measured it and the method declares it in ``best_cfl.json``
        beside its module ({method: {family: {scheme: C}}}); None where none is declared."""
        path = Path(inspect.getfile(cls)).with_name(BEST_CFL_FILE)
        if not path.is_file():
            return None
        table = json.loads(path.read_text()).get(cls.name, {})
        return table.get(problem.family, {}).get(cls.scheme(dict(disc.options)))

    @classmethod
    def bytes_per_point(cls, disc: Discretisation) -> float:
        """Estimated peak memory per point (particle or cell) of one run; errs high."""
        return 400.0

    @classmethod
    def check(cls, problem: Problem, disc: Discretisation) -> None:
        """Refuse, before any work, a discretisation this method cannot run."""
        if disc.layout not in cls.layouts:
            raise ValueError(f"method {cls.name!r} does not support layout {disc.layout!r}; "
                             f"it supports: {', '.join(cls.layouts)}")
        cls.Options.from_mapping(dict(disc.options))
        limit = cls.cfl_limit(disc)
        c = disc.cfl(problem.max_sound_speed)  # the fastest medium sets the limit
        if limit is not None and c > limit * (1 + 1e-12):
            raise ValueError(f"method {cls.name!r} is unstable at Courant number C = {c:.4g}: "
                             f"its limit is C <= {limit:.6g} (dt <= "
                             f"{limit * disc.dx / problem.max_sound_speed:.4g} s at dx = "
                             f"{disc.dx:g})")

    @classmethod
    def symbol(cls, kx: np.ndarray, ky: np.ndarray, disc: Discretisation) -> np.ndarray:
        """Effective wave vector ``K(k)`` of the semi-discrete scheme on its regular lattice:
        a plane wave ``exp(i k.x)`` obeys ``d rho'/dt = -i rho0 K.u``, ``du/dt = -i c0^2 K rho'/rho0``,
        so ``omega = c0 |K|`` before time stepping (``K = k`` for the exact operators).
        Returns an array of shape ``(2,) + kx.shape``."""
        raise NotImplementedError(f"{cls.name} has no dispersion analysis")

    def steps_for(self, t: float) -> int:
        """Number of steps that reaches time t (nearest integer multiple of dt)."""
        return int(round(t / self.disc.dt))

    def advance_to(self, t: float) -> Fields:
        """Step until ``step*dt`` is the nearest level to t; return the fields there.

        With :meth:`record_probes` set, the chunks also stop at each probe step to sample
        p' there (timed as the phase ``probe``)."""
        target = self.steps_for(t)
        limit = self.blowup_limit()
        ps = self.probes
        every = self.check_every
        with timed(self.timings, "step"):
            while self.step < target:
                stop = target
                if ps is not None:
                    while ps.next < ps.steps.size and ps.steps[ps.next] < self.step:
                        ps.next += 1  # steps already passed cannot be sampled any more
                    if ps.next < ps.steps.size and self.step < ps.steps[ps.next] < stop:
                        stop = int(ps.steps[ps.next])
                # chunks end on multiples of check_every, so probe stops add no checks
                self._advance(min(every - self.step % every, stop - self.step))
                if self.step % every == 0 or self.step == target:
                    m = self._max_pressure()
                    if not m <= limit:  # also catches NaN
                        raise DivergenceError(self.step, self.step * self.disc.dt, "p'", m)
                if ps is not None and ps.next < ps.steps.size and ps.steps[ps.next] == self.step:
                    with timed(self.timings, "probe"):
                        ps.values[:, ps.next] = self.probe(ps.x, ps.y)
                    ps.next += 1
        self._after_advance()
        return self.fields()

    #: set by :meth:`record_probes`
    probes: ProbeSeries | None = None

    def record_probes(self, x, y, steps) -> ProbeSeries:
        """Sample p' at the points (x, y) after each of ``steps`` (step numbers) from now on;
        the series fills in as :meth:`advance_to` passes them (step 0 is sampled at once)."""
        self.probes = ProbeSeries.at(x, y, steps)
        if self.probes.steps.size and self.probes.steps[0] == self.step:
            self.probes.values[:, 0] = self.probe(self.probes.x, self.probes.y)
            self.probes.next = 1
        return self.probes

    def probe(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """p' interpolated at the points (x, y) at the current step (nominal time step*dt)."""
        raise NotImplementedError(f"method {self.name!r} cannot sample fields at points")

    @abstractmethod
    def _advance(self, n: int) -> None:
        """Take ``n`` time steps (``self.step`` counts them)."""

    @abstractmethod
    def _max_pressure(self) -> float:
        """max |p'| over the points now (NaN or inf for a blown-up field)."""

    def _after_advance(self) -> None:
        """Hook after an advance: refresh ``info`` (neighbour builds, drifts)."""

    @abstractmethod
    def fields(self) -> Fields:
        """The fields at the current step, each at its own points and time."""

    def blowup_limit(self) -> float:
        """A field above this (in Pa) means the run diverged."""
        return 1e3 * self.problem.amplitude

    def _check_finite(self, p: np.ndarray) -> None:
        m = float(np.max(np.abs(p))) if p.size else 0.0
        if not math.isfinite(m) or m > self.blowup_limit():
            raise DivergenceError(self.step, self.step * self.disc.dt, "p'", m)

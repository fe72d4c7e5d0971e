"""Method interface: discretisation parameters, sampled fields, and the solver protocol."""
from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass, field

import numpy as np

from problems import Problem

LAYOUTS = ("regular", "perturbed")


class DivergenceError(RuntimeError):
    """A run blew up: carries where (step, time, field) so a study can record it."""

    def __init__(self, step: int, t: float, field_name: str, value: float):
        super().__init__(f"diverged at step {step} (t = {t:.6g} s): max |{field_name}| = {value:.3g}")
        self.step, self.t, self.field_name, self.value = step, t, field_name, value


@dataclass(frozen=True)
class Discretisation:
    """Everything a method needs beyond the problem (SPEC §3, §7, [S12]).

    dx: lattice spacing (m); h: smoothing length (m, SPH only); dt: time step (s).
    layout/delta/seed: [S23]. kernel/continuity: SPH options [S5]-[S7].
    correction/diffusion: corrective-SPH form and the delta of its density diffusion
    (None: the form's default), see :mod:`methods.csph`.
    """

    dx: float
    h: float
    dt: float
    layout: str = "regular"
    delta: float = 0.0
    seed: int = 0
    kernel: str = "cubic"
    continuity: str = "rho"
    correction: str = "consistent"
    diffusion: float | None = None

    def cfl(self, c0: float) -> float:
        """Courant number [S12]."""
        return c0 * self.dt / self.dx

    def as_dict(self) -> dict:
        return asdict(self)

    def identity(self, method: type[Method]) -> dict:
        """The fields that determine ``method``'s numbers: every field but the options
        (kernel, continuity, correction, diffusion) the method does not read. A case's key is built
        from this, so an option of one method never separates another method's cases."""
        return {k: v for k, v in asdict(self).items()
                if k not in OPTION_FIELDS or k in method.options}


#: the method-specific fields of :class:`Discretisation`; ``Method.options`` lists those read
OPTION_FIELDS = ("kernel", "continuity", "correction", "diffusion")


def resolve_discretisation(problem: Problem, dx: float | None = None, h: float | None = None,
                           h_ratio: float | None = None, dt: float | None = None,
                           cfl: float | None = None, **options) -> Discretisation:
    """Fill dx, h, dt from the problem defaults; explicit h beats h/dx, explicit dt beats C."""
    d = problem.defaults
    dx = d.dx if dx is None else dx
    if h is None:
        h = dx * h_ratio if h_ratio is not None else (d.h if d.h is not None else dx * d.h_ratio)
    if dt is None:
        if cfl is None:
            cfl = d.cfl
        dt = d.dt if cfl is None else cfl * dx / problem.medium.c0
    return Discretisation(dx=float(dx), h=float(h), dt=float(dt), **options)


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

    Construction does the set-up; :meth:`advance_to` steps to an output time and returns the
    fields where they live. Subclasses declare ``name``, ``layouts`` and the Courant limit.
    """

    name: str = ""
    layouts: tuple[str, ...] = LAYOUTS
    #: the Discretisation option fields (OPTION_FIELDS) this method reads
    options: tuple[str, ...] = ()
    #: check the fields for blow-up every this many steps
    check_every: int = 20

    def __init__(self, problem: Problem, disc: Discretisation):
        self.check(problem, disc)  # refuse before any allocation
        self.problem, self.disc = problem, disc
        self.step = 0
        self.timings = Timings()
        self.info: dict = {}
        with timed(self.timings, "setup"):
            self._setup()

    @abstractmethod
    def _setup(self) -> None:
        """Allocate and initialise the fields (timed as the set-up phase)."""

    @classmethod
    def cfl_limit(cls, disc: Discretisation) -> float | None:
        """Largest stable Courant number, or None when no hard limit is known."""
        return None

    @classmethod
    def check(cls, problem: Problem, disc: Discretisation) -> None:
        """Refuse, before any work, a discretisation this method cannot run."""
        if disc.layout not in cls.layouts:
            raise ValueError(f"method {cls.name!r} does not support layout {disc.layout!r}; "
                             f"it supports: {', '.join(cls.layouts)}")
        limit = cls.cfl_limit(disc)
        c = disc.cfl(problem.medium.c0)
        if limit is not None and c > limit * (1 + 1e-12):
            raise ValueError(f"method {cls.name!r} is unstable at Courant number C = {c:.4g}: "
                             f"its limit is C <= {limit:.6g} (dt <= "
                             f"{limit * disc.dx / problem.medium.c0:.4g} s at dx = {disc.dx:g})")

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

    @abstractmethod
    def advance_to(self, t: float) -> Fields:
        """Step until ``step*dt`` is the nearest level to t; return the fields there."""

    def blowup_limit(self) -> float:
        """A field above this (in Pa) means the run diverged."""
        return 1e3 * self.problem.amplitude

    def _check_finite(self, p: np.ndarray) -> None:
        m = float(np.max(np.abs(p))) if p.size else 0.0
        if not math.isfinite(m) or m > self.blowup_limit():
            raise DivergenceError(self.step, self.step * self.disc.dt, "p'", m)

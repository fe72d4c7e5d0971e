"""A method defined inside the test suite: it returns the exact solution at the lattice points.
Used to show that a new method needs no harness change (registered in-process, or shipped as
a plugin distribution by :mod:`tests.integration.test_plugins`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from methods import Fields, Method, MethodOptions, Samples, option


@dataclass(frozen=True)
class ExactOptions(MethodOptions):
    """One option, to show options reach a plugin: the exact solution scaled by ``gain``."""

    gain: float = option(1.0, "exact method: scale of the returned solution", type=float)

    def validate(self) -> None:
        super().validate()
        if not self.gain > 0:
            raise ValueError(f"--gain must be positive, got {self.gain!r}")


class ExactMethod(Method):
    """The exact solution sampled at the lattice points (a test double)."""

    name = "exact"
    layouts = ("regular", "perturbed")
    Options = ExactOptions
    family = "grid"
    style = {"color": "k", "marker": "x"}

    @classmethod
    def bytes_per_point(cls, disc) -> float:
        return 64.0

    @classmethod
    def symbol(cls, kx, ky, disc):
        return np.stack([np.asarray(kx, float), np.asarray(ky, float)])

    def _setup(self) -> None:
        xs, ys = self.problem.domain.lattice(self.disc.dx)
        x, y = np.meshgrid(xs, ys, indexing="ij")
        self.x, self.y = x.ravel(), y.ravel()
        self.info = {"n_points": int(self.x.size)}

    def _advance(self, n: int) -> None:
        self.step += n

    def _max_pressure(self) -> float:
        return 0.0

    def fields(self) -> Fields:
        t = self.step * self.disc.dt
        e = self.problem.exact(self.x, self.y, t)
        g = self.opts.gain
        s = lambda v: Samples(self.x, self.y, t, g * v)  # noqa: E731
        return Fields(step=self.step, t=t, p=s(e.p), u=s(e.u), v=s(e.v), rho=s(e.rho))

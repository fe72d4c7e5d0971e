"""Corrective SPH [E13]-[E16]: the kernel-gradient correction on top of :class:`SPH`.

Everything but the two rates is inherited: kernels, neighbour list, layouts, boundaries and
the leap-frog [E10]. ``L_i = M_i^{-1}`` [E13] is recomputed from the current positions in the
momentum pass of every step (fused with it: no extra pass over the pairs), and the next
step's continuity rate uses it at those same positions. Three forms, by ``correction``:

``consistent`` (default): both corrected operators [E14]/[E15] at the particles with full
    kernel support (farther than the support radius from the edge of the particle cloud;
    the record's ``corrected_fraction``), standard [E8]/[E6] (an adjoint pair) at truncated
    edges, and delta-SPH density diffusion (Antuono et al. 2010, Marrone et al. 2011)
    ``D_i = 2 delta h c0 sum_j V_j |F_ij| (rho'_j - rho'_i - (g_i + g_j).(x_j - x_i)/2)`` with
    the corrected gradients ``g``. D vanishes for linear fields and is a fourth-order
    hyperdiffusion on smooth ones, so it keeps the consistency while damping the grid-scale
    noise that the non-adjoint pair feeds; delta = 0.1 is the literature's standard value.
    The diffusion is explicit (forward Euler in the continuity half of [E10]); its largest
    rate, on a checkerboard, is at most ``4 delta h c0 sum_j V_j |F_ij| = 80 delta c0 / (7 h)``
    for the cubic kernel, so it needs ``C <= 0.175 (h/dx) / delta``.
``gradient``: momentum with the corrected gradient [E14],
    ``a_i = -(1/rho_i) L_i sum_j V_j (p'_j - p'_i) grad_i W_ij``; continuity its adjoint,
    ``d rho'_i/dt = -rho_i sum_j V_j (L_i u_i + L_j u_j) . grad_i W_ij``: skew-adjoint, the
    acoustic energy ``E = sum V_i (p_i^2/(2 rho0 c0^2) + rho0 |u_i|^2/2)`` is conserved on any
    layout, but the divergence keeps a zeroth-order error where ``sum_j V_j grad_i W_ij != 0``.
``divergence``: continuity with the corrected divergence [E15]; momentum its adjoint,
    ``a_i = -sum_j m_j (p_i/rho_i^2 L_i + p_j/rho_j^2 L_j) grad_i W_ij`` (Bonet & Lok 1999):
    energy and momentum conserved, the gradient keeps standard SPH's zeroth-order error.
``cspm``: the corrective smoothed particle method of Chen, Beraun & Carney (1999), the
    published study's "corrective method" (Liu & Liu 2003, ch. 5.2) [E28]: both operators
    corrected per direction, ``L_i = diag(1/M_xx, 1/M_yy)`` (the cross moments neglected), no
    density diffusion, at the particles with full kernel support; the truncated edge band
    takes the standard adjoint pair as in ``consistent``, because correcting there diverges
    (results/csph_forms/). Equal to ``M^{-1}`` where ``M_xy = 0`` (the regular interior), exact
    only for fields that vary along one axis elsewhere.

Why this pairing, and what each form measures: docs/csph.md.
Particles whose ``M_i`` is near-singular fall back to ``L_i = I`` (``n_fallback``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from problems.geometry import HalfPlane

from . import csph_ops
from . import ops as sph_ops
from ..base import Discretisation
from ..options import option
from .solver import SPH, SPHOptions

CORRECTIONS = ("consistent", "gradient", "divergence", "cspm")
#: delta of the consistent form's density diffusion when the discretisation gives none
DEFAULT_DIFFUSION = 0.1


@dataclass(frozen=True)
class CSPHOptions(SPHOptions):
    """Options of corrective SPH: those of SPH, the form and its diffusion."""

    correction: str = option("consistent", "csph form: consistent (both operators corrected, "
                             "stabilised by density diffusion), gradient or divergence (adjoint "
                             "pairs), cspm (the published study's per-direction correction, "
                             "Chen et al. 1999)", choices=CORRECTIONS)
    diffusion: float | None = option(None, "csph consistent form: delta of the density "
                                     "diffusion (default 0.1)", type=float)

    def validate(self) -> None:
        super().validate()
        nu = self.diffusion
        if nu is not None and self.correction != "consistent" and nu != 0:
            raise ValueError(f"density diffusion (delta = {nu}) belongs to the consistent csph "
                             f"form; the {self.correction!r} form runs without it")
        if nu is not None and not (0 <= nu < 10):
            raise ValueError(f"csph diffusion delta must lie in [0, 10), got {nu!r}")
        if self.momentum != "standard":
            raise ValueError(f"csph has its own corrected momentum equation; --momentum "
                             f"{self.momentum!r} belongs to sph (valid for csph: standard)")

    @property
    def diffusion_delta(self) -> float:
        """The delta the run uses (0 for the adjoint forms)."""
        if self.correction != "consistent":
            return 0.0
        return DEFAULT_DIFFUSION if self.diffusion is None else float(self.diffusion)


class CSPH(SPH):
    """Corrective SPH: corrected gradient and divergence, by default both with density
    diffusion (the consistent form)."""

    name = "csph"
    Options = CSPHOptions
    style = {"color": "C1", "marker": "s"}
    arrays_per_point = 20  # and the correction matrices (3), corrected gradients (2), flags
    #: relative determinant ``det M / (tr M / 2)^2`` below which M_i counts as singular
    min_rel_det = 1e-3

    #: across media the forms differ as sph's momentum pairs do [E52]: ``divergence``'s
    #: adjoint momentum weighs the neighbours by m_j/rho_j^2 (the standard form's weights: the
    #: baseline, first), ``consistent``'s gradient by volume (no force from a uniform pressure)
    media_option = ("correction", ("divergence", "consistent"))

    #: line styles of the forms that studies show as schemes of their own (scheme_label)
    scheme_styles = {"cspm": {"color": "C4", "marker": "D"}}

    @classmethod
    def scheme_label(cls, options: dict) -> str:
        """The name a study shows for a run with these options: ``csph`` for the default
        (consistent) form, ``cspm`` for the published study's method, ``csph-<form>`` else."""
        form = options.get("correction") or "consistent"
        return {"consistent": cls.name, "cspm": "cspm"}.get(form, f"{cls.name}-{form}")

    @classmethod
    def diffusion_delta(cls, disc: Discretisation) -> float:
        """The delta the run uses (0 for the adjoint forms)."""
        return cls.Options.from_mapping(dict(disc.options)).diffusion_delta

    @classmethod
    def symbol(cls, kx, ky, disc: Discretisation) -> np.ndarray:
        """On the regular lattice ``L = M^{-1} = I/(1+e)`` everywhere, so both forms are the
        standard symbol divided by ``1+e = M_xx`` (``K -> k`` as ``k -> 0``)."""
        small = 1e-6 / disc.dx
        m_xx = cls.lattice_gradient_symbol(np.array(small), np.array(0.0), disc)[0] / small
        return cls.lattice_gradient_symbol(kx, ky, disc) / m_xx

    def _on_rebuild(self) -> None:
        super()._on_rebuild()
        if not hasattr(self, "L"):
            n = self.x.size
            self.L = np.zeros((n, 3))
            self.use = np.zeros(n, bool)
            self.g = np.zeros((n, 2))  # corrected gradient of q = w rho' (consistent form)
            self._media_arrays()
            radius = self.kernel.support * self.disc.h
            if self.walls is None:
                self.interior = self.full_support(self.x, self.y, radius)
            else:  # the box of the uncut lattice: walls complete the support, outer edges not
                xs, ys = self.problem.domain.lattice(self.disc.dx)
                self.interior = np.zeros(n, bool)
                self.interior[:self.n_fluid] = self.full_support(
                    self.x[:self.n_fluid], self.y[:self.n_fluid], radius,
                    (xs.min(), xs.max(), ys.min(), ys.max()))
                if self.walls.kind == "mirror":
                    self._standard_beside_curved_mirrors(radius)
            if self.opts.correction in ("gradient", "divergence"):  # adjoint: stable anywhere
                self.interior[:] = True

    def _media_arrays(self) -> None:
        """``pm[i] = (rho0_i, w_i)``, ``w_i = c0_i^2/c0^2`` (c0 the background's) and
        ``nuw_i = delta h c0_i / w_i`` [E52]: the diffusion acts on ``q = w rho' = p'/c0^2``,
        continuous across an interface where rho' is not, each medium at its own delta-SPH
        coefficient; in one medium ``w = 1`` exactly and the arithmetic is the scalar one's."""
        med, n = self.problem.medium, self.x.size
        self.pm = np.empty((n, 2))
        nu = self.opts.diffusion_delta * self.disc.h
        if self.media is None:
            self.pm[:, 0], self.pm[:, 1] = med.rho0, 1.0
            self._nuw = np.full(n, nu * med.c0)
            return
        self.pm[:, 0] = self.media.rho0
        self.pm[:, 1] = self.media.c2 / med.c0**2
        self._nuw = nu * self.media.c0 / self.pm[:, 1]

    def _standard_beside_curved_mirrors(self, radius: float) -> None:
        """The standard adjoint pair within a support radius of a curved mirror wall.

        Across a straight wall the ghosts are the fluid's exact mirror image and the corrected
        operators see the symmetric problem's particles. Across a curve each particle is
        mirrored across its own tangent, so the ghost cloud is a distorted image; the
        corrected (non-adjoint) operators coupled to it let an instability grow at the first
        fluid rows (measured on the cylinder at D/40, results/cylinder: E/E0 1.8e3 by c0 t = 10
        on the cut lattice, two of three 10 % seeds diverging), which the consistent form's
        diffusion no longer damps at that h. There the standard pair, which conserves energy
        with the ghosts, is used, as along truncated edges."""
        nf = self.n_fluid
        for ob in self.problem.geometry.obstacles:
            if isinstance(ob.shape, HalfPlane):
                continue
            near = ob.shape.signed_distance(self.x[:nf], self.y[:nf]) < radius
            self.interior[:nf][near] = False

    @staticmethod
    def full_support(x: np.ndarray, y: np.ndarray, radius: float,
                     box: tuple[float, float, float, float] | None = None) -> np.ndarray:
        """Particles whose kernel support (a disk of ``radius``) lies inside ``box`` (x0, x1,
        y0, y1; default the bounding box of the particle cloud): no truncated neighbourhood.
        Fixed at set-up (acoustic displacements are a tiny fraction of dx)."""
        x0, x1, y0, y1 = (x.min(), x.max(), y.min(), y.max()) if box is None else box
        return ((x >= x0 + radius) & (x <= x1 - radius)
                & (y >= y0 + radius) & (y <= y1 - radius))

    def _acceleration(self) -> None:
        d, med = self.disc, self.problem.medium
        kid, nl, c2 = self.kernel.kid, self.nl, med.c0**2
        if self.media is None:
            sph_ops.particle_terms(self.rho, self.mass, med.rho0, c2, self.vol, self.pterm)
        else:  # standard pair's terms, each particle's medium (the edge bands use [E8])
            self.media.terms(self.rho, self.mass, self.vol, self.pterm)
        if self.opts.correction == "consistent":
            csph_ops.acceleration_consistent(self.x, self.y, self.rho, self.pterm, self.vol,
                                             self.mass, nl.offsets, nl.nbrs, kid, d.h, self.pm,
                                             c2, self.min_rel_det, self.interior, self.L,
                                             self.use, self.g, self.fpair, self.acc)
            if self.walls is not None and self.walls.kind == "mirror":
                # ghosts' gradients of rho' are their fluid particles' mirrored (the diffusion
                # reads g_j at neighbours): what the symmetric free problem has there
                self.walls.mirror_vectors(self.x, self.y, self.g)
        elif self.opts.correction in ("gradient", "cspm"):  # L_i only: matrices in one pass
            csph_ops.acceleration_corrected(self.x, self.y, self.rho, self.pterm, self.vol,
                                            self.mass, nl.offsets, nl.nbrs, kid, d.h, self.pm,
                                            c2, self.min_rel_det,
                                            self.opts.correction == "gradient", self.interior,
                                            self.L, self.use, self.fpair, self.acc)
            self._mirror_matrices()  # the adjoint continuity reads L_j at neighbours
        else:  # needs every neighbour's L_j first
            csph_ops.correction_matrices(self.x, self.y, self.vol, nl.offsets, nl.nbrs, kid,
                                         d.h, self.min_rel_det, self.L, self.use, self.fpair)
            self._mirror_matrices()
            csph_ops.acceleration_adjoint(self.x, self.y, self.pterm, self.mass, nl.offsets,
                                          nl.nbrs, self.fpair, self.L, self._active, self.ax,
                                          self.ay)

    def _mirror_matrices(self) -> None:
        """Ghosts' correction matrices are their fluid particles' reflected, ``R L R``
        (``R = I - 2 n n``): what the symmetric free problem has there. The adjoint forms read
        ``L_j`` at neighbours; the consistent and cspm forms read only ``L_i``."""
        if self.walls is not None and self.walls.kind == "mirror":
            self.walls.mirror_matrices(self.x, self.y, self.L, self.use)

    def _continuity(self) -> None:
        args = (self.x, self.y, self.u, self.v, self.rho, self.vol, self.nl.offsets, self.nl.nbrs,
                self.fpair, self.pm, self.opts.continuity == "rho", self.L)
        if self.opts.correction == "gradient":
            csph_ops.continuity_adjoint(*args, self._active, self.drho)
        else:  # g is zero (and unused) in the divergence form
            csph_ops.continuity_rate(*args, self.g, self._nuw, self._active, self.drho)

    def _setup(self) -> None:
        super()._setup()
        self._momentum0 = self.momentum()

    def _after_advance(self) -> None:
        super()._after_advance()
        nf = self.n_fluid
        drift = np.hypot(*(self.momentum() - self._momentum0))
        scale = float(np.sum(self.mass[:nf] * np.hypot(self.u[:nf], self.v[:nf])))
        self.info.update(corrected_fraction=float(np.mean(self.use[:nf])),
                         n_fallback=int(np.sum(self.interior[:nf] & ~self.use[:nf])),
                         diffusion_delta=self.opts.diffusion_delta,
                         momentum_drift=float(drift),
                         momentum_drift_rel=float(drift / scale) if scale > 0 else 0.0)

"""fluid-cylinder: the workshop pulse scattered by a penetrable cylinder of a second fluid
[E54]-[E58], the `cylinder` study's tables and figures with the methods' momentum forms across
media (``media_option``) in place of their wall treatments (docs/usage.md).

Cut against the rigid study, for cost (docs/usage.md): perturbed layouts 10 % with seed 0 only,
grids to D/80 (the exact field inside the disc is a direct sum per point and time), no check
block.
"""
from __future__ import annotations

from functools import partial

from ..study.spec import Study
from .cylinder import METRIC, Setup, cases, report, scored_figures

FLUID = Setup(problem="fluid-cylinder", option="media_option", title="fluid-cylinder",
              what="form", exact_eqs="[E54]-[E56]",
              levels={"particle": (0.1, 0.05, 0.025), "grid": (0.1, 0.05, 0.025, 0.0125)},
              seeds=(0,), deltas=(0.10,), check_cfl=None,
              dashed=("number-density", "divergence"), split_probe=None)

STUDY = Study("fluid-cylinder", "the workshop pulse scattered by a penetrable cylinder: methods "
              "x momentum forms x layouts against dx, probe histories, accuracy against cost",
              partial(cases, setup=FLUID), partial(report, setup=FLUID),
              scored_figures=partial(scored_figures, setup=FLUID), scored_metric=METRIC)

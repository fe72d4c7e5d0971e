"""Registry of studies: name -> :class:`harness.study.spec.Study`, one module per study."""
from __future__ import annotations

from . import (convergence, courant, cputime, cylinder, fluid_cylinder, media, published, snapshots,
               sweeps, table9, taguchi, wall)

STUDIES = {s.name: s for s in (table9.STUDY, convergence.STUDY, cputime.STUDY, snapshots.STUDY,
                                taguchi.STUDY, sweeps.CFL, sweeps.RATIO, sweeps.DX,
                                published.STUDY, wall.STUDY, cylinder.STUDY, media.STUDY,
                                fluid_cylinder.STUDY, courant.STUDY)}


def get_study(name: str):
    try:
        return STUDIES[name]
    except KeyError:
        raise ValueError(f"unknown study {name!r}; valid choices: {', '.join(STUDIES)}") from None

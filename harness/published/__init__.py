"""The published study's numbers (README.md here: what each file is and where it comes from)."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

HERE = Path(__file__).resolve().parent


def path(name: str) -> Path:
    """A published-data file of this folder, by name."""
    p = HERE / name
    if not p.is_file():
        raise FileNotFoundError(f"{p}: published data missing; files here: "
                                f"{', '.join(sorted(q.name for q in HERE.glob('*.csv')))}")
    return p


def table9() -> pd.DataFrame:
    """Published Table 9 (Gaussian pulse): method, time (t0|t1), dx, perturbation_pct, eps_pre."""
    t = pd.read_csv(path("table9_published.csv"), comment="#")
    t["eps_pre"] = t.pop("eps_pre_e6") * 1e-6
    return t


def taguchi_runs() -> pd.DataFrame:
    """Published Table 4: run (1-27), eps_pre."""
    t = pd.read_csv(path("taguchi_table4_pre.csv"), comment="#")
    t["eps_pre"] = t.pop("eps_pre_e3") * 1e-3
    return t


def taguchi_anova() -> pd.DataFrame:
    """Published Table 5: the ANOVA of Table 4's eps_pre."""
    return pd.read_csv(path("taguchi_table5_anova.csv"), comment="#")


def sweep_headlines() -> pd.DataFrame:
    """The sweeps' headline statements of the published text (quotations)."""
    return pd.read_csv(path("sweeps_published.csv"), comment="#")

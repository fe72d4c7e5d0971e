"""``harness dispersion``: dispersion relations, Courant limits and their predictions."""
from __future__ import annotations

from pathlib import Path

from problems import PlaneWave

from ..analysis.dispersion import (figures, measured_runs, phase_speed_table, plane_wave_tables,
                                   stability_table, summary)
from ..output.provenance import provenance
from ..output.records import atomic_write_text, write_csv, write_json


def cmd_dispersion(args) -> int:
    out = Path(args.out)
    pw = PlaneWave()
    meta = {"command": "harness dispersion", "quick": args.quick, **provenance()}
    phase = write_csv(out / "phase_speed.csv", phase_speed_table())
    write_csv(out / "stability.csv", stability_table())
    pwt = write_csv(out / "plane_wave_prediction.csv", plane_wave_tables(pw))
    measured = None if args.quick else write_csv(out / "plane_wave_measured.csv", measured_runs(pw))
    figures(out, phase, pwt, measured)
    write_json(out / "meta.json", meta)
    atomic_write_text(out / "README.md", summary(pwt, measured))
    print(f"wrote {out}/phase_speed.csv, stability.csv, plane_wave_prediction.csv"
          f"{'' if args.quick else ', plane_wave_measured.csv'} and figures")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("dispersion", help="discrete dispersion relations and their predictions")
    p.add_argument("--out", default="results/dispersion")
    p.add_argument("--quick", action="store_true", help="skip the direct plane-wave runs")
    p.set_defaults(func=cmd_dispersion)

"""What a user takes away from a run: VTK fields for ParaView, the accuracy-cost figure, the
examples, and the figures' readable ticks."""
from __future__ import annotations

import runpy
import sys
from pathlib import Path
from xml.etree import ElementTree

import meshio
import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.output import style
from harness.studies.common import by_scheme
from harness.study.case import run_case
from methods import resolve_discretisation
from problems import GaussianPulse

ROOT = Path(__file__).resolve().parents[2]


def test_save_fields_round_trip(tmp_path):
    """``--save-fields`` writes a .pvd time series per method whose .vtu files, read back with
    meshio, hold the run's own values: sph's at its particles, fdtd's p' at its cells (the
    same numbers as a second run of the same case), with exact and error fields that add up."""
    vtk = tmp_path / "vtk"
    argv = ["run", "--problem", "gaussian", "--methods", "sph,fdtd", "--dx", "0.4",
            "--times", "0.01,0.02", "--out", str(tmp_path / "run"), "--save-fields", str(vtk)]
    assert main(argv) == 0
    g = GaussianPulse()
    disc = resolve_discretisation(g, dx=0.4)
    for method in ("sph", "fdtd"):
        pvd = ElementTree.parse(vtk / f"{method}.pvd").getroot()
        sets = pvd.findall("./Collection/DataSet")
        assert [float(s.get("timestep")) for s in sets] == pytest.approx([0.01, 0.02], rel=1e-3)
        ref = run_case(g, method, disc, [0.01, 0.02]).fields
        for s, t in zip(sets, sorted(ref)):
            m = meshio.read(vtk / s.get("file"))
            f = ref[t]
            if method == "sph":
                data = m.point_data
                assert m.points.shape == (f.p.x.size, 3)
                np.testing.assert_array_equal(m.points[:, 0], f.p.x)
                np.testing.assert_array_equal(data["p"], f.p.values)
                np.testing.assert_array_equal(data["u"], f.u.values)
            else:
                data = {k: v[0] for k, v in m.cell_data.items()}
                centres = m.points[m.cells[0].data].mean(axis=1)
                order = np.lexsort((f.p.y, f.p.x))
                np.testing.assert_allclose(centres[:, 0], f.p.x[order], atol=1e-12)
                np.testing.assert_array_equal(data["p"], f.p.values[order])
            for k in ("p", "rho", "u", "v"):
                np.testing.assert_allclose(data[f"{k}_error"], data[k] - data[f"{k}_exact"],
                                           rtol=0, atol=1e-15 * max(1.0, np.abs(data[k]).max()))
            assert np.abs(data["p_exact"]).max() > 0.01


def test_save_fields_without_the_extra_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "meshio", None)  # import meshio now raises ImportError
    argv = ["run", "--problem", "gaussian", "--methods", "sph", "--dx", "0.4", "--times", "0.01",
            "--out", str(tmp_path / "run"), "--save-fields", str(tmp_path / "vtk")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "optional extra 'vtk'" in err and "sph-acoustics-bench[vtk]" in err
    assert not (tmp_path / "run").exists()  # refused before any work
    study = ["study", "sweep-dx", "--quick", "--out", str(tmp_path / "study"), "--save-fields",
             str(tmp_path / "vtk")]
    assert main(study) == 2
    assert "sph-acoustics-bench[vtk]" in capsys.readouterr().err
    assert not (tmp_path / "study").exists()


def test_plot_cost_from_study_records(tmp_path):
    """``harness plot-cost`` on the committed cputime records: one point per method, layout
    and dx, its seconds the solver's (set-up, neighbour search, stepping), seeds averaged; a
    folder without records is a usage error."""
    out = tmp_path / "cost"
    assert main(["plot-cost", str(ROOT / "results" / "cputime"), "--out", str(out)]) == 0
    pts = pd.read_csv(out.with_suffix(".csv"))
    # one curve per scheme: fdtd's fourth-order forms (fdtd4, fdtd4-dablain) are their own
    runs = by_scheme(pd.read_csv(ROOT / "results" / "cputime" / "runs.csv"))
    assert {"fdtd", "fdtd4", "fdtd4-dablain"} <= set(pts.method)
    assert len(pts) == len(runs.groupby(["method", "delta", "dx"]))
    row = runs[(runs.method == "fdtd") & (runs.dx == runs.dx.min())].iloc[0]
    p = pts[(pts.method == "fdtd") & (pts.dx == row.dx)].iloc[0]
    solver = np.nansum([row.wall_setup_s, row.wall_neighbour_s, row.wall_step_s])  # no errors
    assert p.wall_s == pytest.approx(solver, rel=1e-12) and p.eps_pre == row.eps_pre
    assert out.with_suffix(".png").exists() and out.with_suffix(".svg").exists()
    assert main(["plot-cost", str(tmp_path / "nothing")]) == 2


@pytest.mark.parametrize("span", [(0.003, 0.4), (1e-6, 1e-1), (0.2, 30.0), (2.2, 70.0)])
def test_log_ticks_do_not_overlap(span):
    """Major tick labels of a log axis fit their axis: each label's box is clear of the next."""
    plt = style.pyplot()
    fig, ax = plt.subplots(figsize=(3.2, 2.4))
    ax.loglog(span, span)
    style.log_ticks(ax)
    fig.canvas.draw()
    for axis in (ax.xaxis, ax.yaxis):
        boxes = [t.get_window_extent() for t in axis.get_ticklabels()
                 if t.get_visible() and t.get_text()]
        assert len(boxes) >= 2  # an axis needs two labels to be read
        for a, b in zip(boxes, boxes[1:]):
            assert not a.overlaps(b), (span, [t.get_text() for t in axis.get_ticklabels()])
    plt.close(fig)


@pytest.mark.parametrize("script", sorted((ROOT / "examples").glob("*.py")), ids=lambda p: p.name)
def test_example_runs(script, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", [str(script), "--quick"])
    runpy.run_path(str(script), run_name="__main__")


def test_study_save_fields(tmp_path):
    """``harness study --save-fields``: each case the run computes leaves a .pvd and one .vtu
    per output time under its key, holding that case's p' at its output times."""
    out, vtk = tmp_path / "study", tmp_path / "vtk"
    assert main(["study", "sweep-dx", "--quick", "--out", str(out), "--save-fields", str(vtk)]) == 0
    runs = pd.read_csv(out / "runs.csv")
    for key, rows in runs.groupby("case"):
        (pvd,) = (vtk / key).glob("*.pvd")
        sets = ElementTree.parse(pvd).getroot().findall("./Collection/DataSet")
        assert len(sets) == len(rows)
        m = meshio.read(vtk / key / sets[-1].get("file"))
        err = m.point_data["p_error"]
        rms = float(np.sqrt(np.mean(err[np.isfinite(err)] ** 2)))
        assert rms > 0 and np.all(np.isfinite(m.point_data["p"]))


@pytest.mark.parametrize("problem", ["cylinder", "interface"])
def test_pressure_map_masks_solids_and_marks_interfaces(problem, monkeypatch, tmp_path):
    """The run's pressure map draws no point inside a solid (a staircase grid's dead cells)
    and outlines the obstacle (filled) or the material interface (a line) on every panel."""
    from matplotlib.collections import PathCollection
    from matplotlib.contour import ContourSet

    from harness.output import plots
    from methods.base import Fields, Samples
    from problems import get_problem
    pb = get_problem(problem)
    x, y = (a.ravel() for a in np.meshgrid(np.linspace(-3, 6, 91), np.linspace(-3, 3, 61)))
    t = 3.5 / pb.medium.c0  # the cylinder's pulse (from x = 4) has reached it; the plane
    # pulse is crossing its interface (x = 0)
    p = pb.exact(x, y, t).p
    p[pb.geometry.in_solid(x, y)] = 1e6  # junk a solid cell of a grid may hold
    s = Samples(x, y, t, p)
    figs = []
    monkeypatch.setattr(plots, "save", lambda fig, path, formats: figs.append(fig) or [])
    plots.pressure_maps(pb, {"m": Fields(p=s, u=s, v=s, rho=s, t=t, step=1)}, tmp_path / "m")
    maps = [ax for ax in figs[0].axes if any(isinstance(c, PathCollection) for c in ax.collections)]
    assert len(maps) == 3
    for ax in maps:
        pts = next(c for c in ax.collections if isinstance(c, PathCollection)).get_offsets()
        assert pts.shape[0] > 0
        assert not pb.geometry.in_solid(pts[:, 0], pts[:, 1]).any()
        assert any(isinstance(c, ContourSet) for c in ax.collections)

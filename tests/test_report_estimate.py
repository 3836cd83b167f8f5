"""The report's shallow-water cross-check (post/report/estimate.py) on conftest's coarse flume run: the
estimate's numbers are those `mps-flume estimate` prints for the same case to the run's end, the MPS's
are summary.json's; the estimate is kept in the run folder and solved again only for another case; a
case the model refuses leaves a note; a tank or dam-break run has no section."""
import json
import os
import re
import shutil

import h5py
import numpy as np
import pytest

from conftest import CASES, FLUME_CASE, FLUME_SET, mps_flume
from figures import TAB_BLUE, TAB_ORANGE, check_png, colour_pixels
from mps_petsc.case.load import load_case
from mps_petsc.output.atomic import write_h5_atomic
from mps_petsc.post.report import write_report
from mps_petsc.shallow.flume import Flume

TITLE = "## Shallow-water cross-check"
FIG = "fig13_shallow_water.png"


def _copy(flume, d):
    """summary.json and probes.h5 of the shared run (what the section reads), so that the estimate
    files a report writes start from none and stay out of the other tests' run."""
    d.mkdir()
    for name in ("summary.json", "probes.h5"):
        shutil.copy(flume / name, d / name)
    return d


def _section(md):
    assert TITLE in md
    part = md[md.index(TITLE) + len(TITLE):]
    return part[:part.index("\n## ")] if "\n## " in part else part


def _rows(section):
    """{first cell: the other cells} of the section's table."""
    cells = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in section.splitlines()
             if ln.startswith("| ") and not ln.startswith("| quantity")]
    return {c[0]: c[1:] for c in cells}


def _row(rows, start):
    (hit,) = [v for k, v in rows.items() if k.startswith(start)]
    return hit


def _set_case(run, **wavemaker):
    with h5py.File(run / "probes.h5", "a") as f:
        case = json.loads(f.attrs["case"])
        case["wavemaker"].update(wavemaker)
        f.attrs["case"] = json.dumps(case)


def test_section_holds_the_estimate_beside_the_mps(flume, tmp_path):
    run = _copy(flume, tmp_path / "run")
    r = mps_flume("report", run, "--out", tmp_path / "rep")
    assert r.returncode == 0, r.stderr
    md = (tmp_path / "rep" / "report.md").read_text()
    rows = _rows(_section(md))
    s = json.loads((run / "summary.json").read_text())
    fl = s["flume"]

    # the command a user would type for the same case, to the run's end (the time the MPS reached)
    est = mps_flume("estimate", FLUME_CASE, *FLUME_SET, "--end-time", repr(s["end_time"]), timeout=120)
    assert est.returncode == 0, est.stderr
    out = est.stdout
    gauges = {m[0]: m[1:] for m in re.findall(r"^(\w+)\s+[\d.]+\s+(-?[\d.]+)\s+([\d.]+)$", out, re.M)}
    assert set(gauges) == set(fl["gauges"]) == {"offshore", "x20", "x10", "front"}
    for name, (eta, t) in gauges.items():
        row = _row(rows, f"max η at {name},")
        mps = fl["gauges"][name]
        assert row[:4] == [f"{mps['max_eta']:.3f}", f"{mps['t_max']:.2f}", eta, t], (name, row)
    depth, t_depth, impact = re.search(r"max depth ([\d.]+) m above the foot at t = ([\d.]+) s \(impact ([\d.]+) s\)",
                                       out).groups()
    assert _row(rows, "impact") == [f"{fl['impact_time']:.2f}", "", impact, "", ""]
    assert _row(rows, "largest depth at the wall")[:4] == [f"{fl['inundation_depth']:.3f}",
                                                            f"{fl['gauges']['front']['t_max']:.2f}", depth, t_depth]
    p_foot = re.search(r"rho g h = ([\d.]+) kPa", out).group(1)
    bottom = fl["probes"]["bottom"]
    assert _row(rows, "foot pressure")[:4] == [f"{bottom['standing_pa'] / 1e3:.2f}", f"{bottom['standing_t']:.2f}",
                                               p_foot, t_depth]
    force = re.search(r"rho g h\^2/2 = ([\d.]+) kN/m", out).group(1)
    fx = s["wall_force"]["Fx"]
    assert _row(rows, "wall force")[:4] == [f"{fx['standing'] / 1e3:.2f}", f"{fx['standing_t']:.2f}", force, t_depth]
    # the ratio column is the estimate over the MPS, each from its own source (the depth 1.09 times
    # the MPS's here; 1.6-1.8 with the stabilized scheme, whose wave arrived lower)
    depth_row = _row(rows, "largest depth")
    assert float(depth_row[4]) == pytest.approx(float(depth) / fl["inundation_depth"], abs=0.006)
    assert float(depth) != pytest.approx(fl["inundation_depth"], rel=1e-3)

    section = _section(md)
    for words in ("dispersion", "vertical acceleration", "impulsive pressure", "bores lose energy"):
        assert words in section, words
    assert f"]({FIG})" in md
    check_png(tmp_path / "rep" / FIG)
    for colour in (TAB_BLUE, TAB_ORANGE):            # both records drawn, not only their legend samples
        assert colour_pixels(tmp_path / "rep" / FIG, colour) > 300
    assert sorted(n for n in os.listdir(run) if n.startswith("estimate")) == ["estimate.h5", "estimate.json"]


def test_the_estimate_is_kept_and_solved_again_for_another_case(flume, tmp_path, monkeypatch):
    run = _copy(flume, tmp_path / "run")
    write_report(run, tmp_path / "a")
    first = json.loads((run / "estimate.json").read_text())
    table = [ln for ln in _section((tmp_path / "a" / "report.md").read_text()).splitlines() if ln.startswith("|")]

    def refuse(self, end, on_step=None):
        raise RuntimeError("solved again")

    monkeypatch.setattr(Flume, "run", refuse)
    write_report(run, tmp_path / "b")
    sec = _section((tmp_path / "b" / "report.md").read_text())
    assert "read back from the run folder's estimate.json" in sec
    assert [ln for ln in sec.splitlines() if ln.startswith("|")] == table

    # another case (a 3 m stroke in probes.h5's case): the kept estimate is not this case's. A failed
    # estimate still leaves the report, with the reason in the section
    _set_case(run, stroke=3.0)
    files = write_report(run, tmp_path / "c")
    sec = _section((tmp_path / "c" / "report.md").read_text())
    assert "No estimate: the estimate failed (RuntimeError: solved again)." in sec
    assert "| quantity" not in sec and FIG not in files and "report.md" in files

    monkeypatch.undo()
    write_report(run, tmp_path / "d")
    again = json.loads((run / "estimate.json").read_text())
    with h5py.File(run / "estimate.h5") as f:
        assert json.loads(f.attrs["case"])["wavemaker"]["stroke"] == 3.0
    # a shorter stroke makes a lower wave, as the simple wave's crest does (measured 0.7345 against 0.7329)
    from mps_petsc.post.formulas import simple_wave_crest
    c = load_case(FLUME_CASE)
    h, T, S = c["scene"]["depth"], c["wavemaker"]["period"], c["wavemaker"]["stroke"]
    ratio = again["gauges"]["offshore"]["max_eta"] / first["gauges"]["offshore"]["max_eta"]
    assert ratio == pytest.approx(simple_wave_crest(h, 3.0, T) / simple_wave_crest(h, S, T), rel=0.02), ratio
    assert "written to the run folder's" in (tmp_path / "d" / "report.md").read_text()


def test_a_case_the_model_refuses_leaves_a_note(flume, tmp_path):
    run = _copy(flume, tmp_path / "run")
    _set_case(run, stroke=9.0)        # the piston would run 9 m along the 10 m flat bed
    files = write_report(run, tmp_path / "rep")
    sec = _section((tmp_path / "rep" / "report.md").read_text())
    assert "No estimate: the shallow-water model does not take this case (wavemaker.stroke: the piston reaches 9 m" \
        in sec, sec
    assert "| quantity" not in sec and FIG not in files
    assert not (run / "estimate.json").exists() and not (run / "estimate.h5").exists()


@pytest.mark.parametrize("case_file", ["hydrostatic.toml", "dam_break.toml"])
def test_tank_and_dam_break_runs_have_no_section(tmp_path, case_file):
    """The report reads summary.json and probes.h5 (its `case` attribute) alone: these are written
    here with the real case and a short record, not by a run."""
    case = load_case(os.path.join(CASES, case_file), [])
    assert case["scene"]["kind"] in ("tank", "dam_break")
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text(json.dumps({"case": case["case"]["name"], "status": "ok", "end_time": 0.5}))
    t = np.linspace(0.0, 0.5, 51)
    write_h5_atomic(run / "probes.h5", {"/time": t, "/pressure/p1": 0.0 * t, "/eta/h1": 0.0 * t},
                    attrs={"case": case})
    files = write_report(run, tmp_path / "rep")
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "Shallow-water" not in md and "shallow-water" not in md and FIG not in files
    assert not (run / "estimate.json").exists()

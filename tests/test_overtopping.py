"""Overtopping: the basin behind a flume's wall (scene.basin_length) catches the water over the wall,
probes.h5 /overtopping and summary.json count it, and the run finishes."""
import json
import os

import h5py
import numpy as np
import pytest

from conftest import FLUME_CASE, FLUME_SET, mps_flume
from mps_petsc.case.load import load_case
from mps_petsc.measure.probes import in_basin
from mps_petsc.output.probes import ProbeWriter, read_probes
from mps_petsc.particles import FLUID, WALL
from mps_petsc.scene.build import make_scene

# at l0 = 0.1 m the wave piles up 0.4-0.6 m at the wall foot: a 0.3 m wall overtops after the impact
LOW_WALL = ["particles.l0=0.1", "scene.wall_height=0.3", "scene.basin_length=3.0"]


@pytest.mark.parametrize("sets", [LOW_WALL, LOW_WALL + ["scene.flat_length=25", "scene.wall_height=1.0"]])  # dry, wet wall
def test_the_basin_starts_dry_behind_a_wall_no_kernel_reaches_through(sets):
    case = load_case(FLUME_CASE, sets)
    s = make_scene(case)
    P = s.build()
    x, y, kind = P["x"], P["y"], P["kind"]
    assert x[kind == FLUID].max() < s.length          # the basin holds overtopped water only, wet wall or dry
    reach = max(case["mps"]["re_density"], case["mps"]["re_laplacian"]) * s.l0
    assert s.basin_start - s.length > reach           # the flume's water never sees the basin's
    # the basin's floor is at the wall foot; water running over the crest meets wall rows, not dummies
    floor = (x > s.basin_start) & (x < s.basin_end) & (y < s.wall_foot)
    assert floor.any() and y[floor].max() == pytest.approx(s.wall_foot - 0.5 * s.l0)
    crest = (x > s.length) & (x < s.basin_start)
    top = crest & (y == y[crest].max())
    assert np.count_nonzero(top) == s.layers and np.all(kind[top] == WALL)


@pytest.fixture(scope="module")
def overtopped(tmp_path_factory):
    out = tmp_path_factory.mktemp("overtop")
    sets = [a for kv in LOW_WALL for a in ("--set", kv)]
    r = mps_flume("run", FLUME_CASE, "--out", out, *FLUME_SET, *sets, "--end-time", "14.5", ranks=2)
    assert r.returncode == 0, r.stderr
    return out


def test_an_overtopping_wave_finishes_and_the_basin_holds_its_water(overtopped):
    s = json.load(open(os.path.join(overtopped, "summary.json")))
    assert s["status"] == "ok"
    o = s["overtopping"]
    assert o["particles"] >= 3 and o["first_time"] > s["impact_time"]   # over the wall after it hit it
    d = read_probes(os.path.join(overtopped, "probes.h5"))
    v = d["overtopping"]
    assert v[-1] == pytest.approx(o["volume_m3_per_m"]) and np.all(np.diff(v) >= 0)  # the basin keeps it
    case = load_case(FLUME_CASE, LOW_WALL)
    scene = make_scene(case)
    with h5py.File(os.path.join(overtopped, "particles.h5"), "r") as f:
        g = f["snapshots"][sorted(f["snapshots"])[-1]]
        t, x, y, kind = g.attrs["time"], g["x"][:], g["y"][:], g["kind"][:]
    fluid = kind == FLUID
    # the water is all there, to the particle: in the flume, on the wall's crest or in the basin (behind
    # the wall's back face, at any height)
    assert fluid.sum() == s["particles_by_kind"]["fluid"]
    held = int(np.count_nonzero(in_basin(x, y, kind, scene)))     # the probe's own rule, on the snapshot
    k = int(np.argmin(np.abs(d["time"] - t)))
    assert d["time"][k] == pytest.approx(t) and held == round(v[k] / scene.l0 ** 2)


def test_the_probe_record_cuts_and_refuses_a_mismatch_with_its_overtopping(tmp_path):
    path = tmp_path / "p.h5"
    w = ProbeWriter(path, ["a"], [], front=False, attrs={}, buffer=3, overtopping=True)
    for k in range(8):
        w.append(0.1 * k, [1.0], [], overtopping=0.01 * k)
    w.close()
    w = ProbeWriter(path, ["a"], [], front=False, attrs={}, buffer=3, overtopping=True, resume_at=0.45)
    w.append(0.5, [2.0], [], overtopping=0.5)
    w.close()
    d = read_probes(path)
    assert d["overtopping"] == pytest.approx([0.0, 0.01, 0.02, 0.03, 0.04, 0.5])
    with pytest.raises(ValueError, match=r"overtopping True, not .*, False$"):
        ProbeWriter(path, ["a"], [], front=False, attrs={}, resume_at=0.0)   # a record without it
    with ProbeWriter(tmp_path / "q.h5", ["a"], [], front=False, attrs={}, overtopping=True) as w:
        with pytest.raises(ValueError, match="overtopping volume"):
            w.append(0.0, [1.0], [])


def test_the_report_states_the_overtopping(overtopped, tmp_path):
    r = mps_flume("report", overtopped, "--out", tmp_path / "rep")
    assert r.returncode == 0, r.stderr
    md = (tmp_path / "rep" / "report.md").read_text()
    o = json.load(open(os.path.join(overtopped, "summary.json")))["overtopping"]
    assert "## Overtopping" in md and f"({o['particles']} particles)" in md and f"t = {o['first_time']:.3f} s" in md

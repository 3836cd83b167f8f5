"""The shallow-water estimate (mps_petsc/shallow): still water stays still, Ritter's dam break, the
piston's volume, a long wave and its doubling at the wall, and the command line."""
import json
import math
import os

import h5py
import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.case.load import load_case
from mps_petsc.post import formulas
from mps_petsc.shallow.flume import Flume, estimate
from mps_petsc.shallow.solver import ShallowWater, wall_depth

G = 9.81
SEED = os.path.join(CASES, "flume_s30_T10.toml")
FLAT = os.path.join(CASES, "long_wave_flat.toml")


def centres(edges):
    return 0.5 * (edges[1:] + edges[:-1])


@pytest.mark.parametrize("order", [1, 2])
def test_lake_at_rest_on_a_slope_with_a_dry_shoreline_and_an_island(order):
    """Still water over a 1/30 beach with a dry shoreline, and a bump standing out of the water
    (an island, dry between two wet parts): still after thousands of steps, to rounding."""
    xe = np.linspace(0.0, 40.0, 401)
    x = centres(xe)
    bed = np.clip((x - 10.0) / 30.0, 0.0, None) + 0.9 * np.exp(-((x - 20.0) / 1.5) ** 2)
    level = 0.8
    h = np.maximum(level - bed, 0.0)
    assert (h == 0).sum() > 50 and h[x > 34].max() == 0 and h[(x > 19.5) & (x < 20.5)].max() == 0
    sw = ShallowWater(xe, bed, h, order=order)
    sw.run(60.0)
    assert sw.steps > 3000
    assert np.abs(sw.velocity).max() <= 1e-12          # measured 6e-15
    wet = h > 0
    assert np.abs(sw.h[wet] + bed[wet] - level).max() <= 1e-12
    assert sw.h[~wet].max() == 0.0          # the dry cells stay dry


def test_the_flume_at_rest_stays_at_rest():
    """The flume's own mesh (moving part on the flat bed, the wet 1/50 wall foot) without a piston."""
    case = load_case(os.path.join(CASES, "flume_s50_T10.toml"), ["wavemaker.kind='none'"])
    flume = Flume(case, dx=0.1)
    series = flume.run(10.0)
    assert np.abs(flume.sw.velocity).max() <= 1e-12    # measured 1.2e-14
    assert np.abs(series["eta"]).max() <= 1e-12
    assert np.abs(series["wall_depth"] - 0.4).max() <= 1e-12     # 1 m of water, the wall foot at 0.6 m


def ritter(x, t, x0, h0):
    """Ritter's (1892) dam break on a dry bed: h = (2 c0 - (x - x0)/t)^2 / 9 g in the rarefaction."""
    c0 = math.sqrt(G * h0)
    xi = (x - x0) / t
    return np.where(xi < -c0, h0, np.where(xi > 2 * c0, 0.0, (2 * c0 - xi) ** 2 / (9 * G)))


@pytest.mark.parametrize("cells, l1_max, lag", [(400, 5e-3, 5), (800, 2.5e-3, 4), (1600, 1.25e-3, 4)])
def test_ritter_dam_break_on_a_dry_bed(cells, l1_max, lag):
    """Depth against Ritter's solution at t = 4 s (walls out of reach): the L1 error over the wave's
    width 3 c0 t falls with the cells, first order (measured 3.3e-3, 1.7e-3, 0.83e-3), and the front,
    where the depth is 1 % of h0, trails Ritter's by a few cells (measured 4.7, 2.9, 3.3: the thin
    tip smears)."""
    h0, x0, t = 1.0, 50.0, 4.0
    xe = np.linspace(0.0, 100.0, cells + 1)
    x = centres(xe)
    sw = ShallowWater(xe, np.zeros(cells), np.where(x < x0, h0, 0.0))
    sw.run(t)
    c0, dx = math.sqrt(G * h0), 100.0 / cells
    l1 = np.sum(np.abs(sw.h - ritter(x, t, x0, h0))) * dx / (h0 * 3 * c0 * t)
    assert l1 < l1_max
    front = x[sw.h > 0.01 * h0].max()
    assert abs(front - (x0 + t * (2 * c0 - 3 * math.sqrt(G * 0.01 * h0)))) < lag * dx
    assert abs(sw.volume() - h0 * x0) <= 1e-12 * h0 * x0


def test_piston_volume_is_h_times_its_stroke_and_the_wall_keeps_it():
    """The seed flume: the water above the still level is h X(t) at every step, out and back, before
    and after the wave reaches the wall (impact about 11.6 s), and the total volume does not change."""
    case = load_case(SEED)
    flume = Flume(case, dx=0.1)
    v0 = flume.sw.volume()
    worst = {"added": 0.0, "total": 0.0, "X": 0.0}

    def check(fl, X):
        worst["added"] = max(worst["added"], abs(fl.added_volume() - fl.depth * X))
        worst["total"] = max(worst["total"], abs(fl.sw.volume() - v0))
        worst["X"] = max(worst["X"], X)

    s = flume.summary(flume.run(16.0, on_step=check))
    assert worst["X"] == pytest.approx(4.0, rel=1e-4)               # the whole 4 m stroke was made
    assert worst["added"] <= 1e-12 * flume.depth * 4.0       # measured 1.2e-14 m^3/m
    assert worst["total"] <= 1e-12 * v0
    assert s["wall"]["impact_time"] == pytest.approx(11.58, abs=0.1)   # the bore at the wall (measured 11.576 s)


def test_the_piston_makes_the_simple_wave():
    """The seed's 4 m stroke in 1 m of water, the bed flat to the wall: the crest 10 m out is the
    shallow-water simple wave's, sqrt(g (h + eta)) = sqrt(g h) + u_p / 2 (0.4415 m; measured -0.19 %).
    A flux (h + eta) X' through a fixed x = 0 would put a third more water in on the out-stroke."""
    case = load_case(SEED, ["scene.flat_length=40.0"])
    s, _, _ = estimate(case, end=8.0, dx=0.05)
    crest = formulas.simple_wave_crest(1.0, 4.0, 10.0)
    assert s["gauges"]["offshore"]["max_eta"] == pytest.approx(crest, rel=0.005)


def test_long_wave_on_a_flat_bed_doubles_at_the_wall():
    """long_wave_flat: the simple wave's crest (0.0507 m; long-wave theory's a = h X'max / c is 0.0502)
    along the flume within 1 % (measured -0.13 to -0.29 %), and the wall depth rises twice it within 3 %
    (measured +0.9 %)."""
    case = load_case(FLAT)
    s, _, _ = estimate(case, dx=0.05)
    w, h = case["wavemaker"], case["scene"]["depth"]
    a = formulas.simple_wave_crest(h, w["stroke"], w["period"])
    for name in ("offshore", "x20", "x10"):          # 10, 20 and 30 m from the piston
        assert s["gauges"][name]["max_eta"] == pytest.approx(a, rel=0.01), name
    assert s["wall"]["max_depth"] - h == pytest.approx(2 * a, rel=0.03)
    assert not s["wall"]["overtopped"]
    # a wall lower than the doubled wave: reported, not a crash
    low, _, _ = estimate(load_case(FLAT, ["scene.wall_height=1.05"]), dx=0.1)
    assert low["wall"]["overtopped"] and low["wall"]["overtop_time"] < low["wall"]["t_max"]


def test_wall_depth_is_the_exact_wall_riemann_solution():
    """Still water: its own depth; a wall withdrawing faster than 2c: dry; a stream of speed v onto a
    wall: the depth of the bore it reflects, which brings the water to rest (mass and momentum
    across the bore balance)."""
    assert wall_depth(1.0, 0.0, G) == 1.0
    assert wall_depth(1.0, -2.0 * math.sqrt(G) - 1e-9, G) == 0.0
    h, v = 0.5, 2.0
    hs = wall_depth(h, v, G)
    speed = h * v / (hs - h)                       # the bore's speed away from the wall, from the mass
    # momentum across the bore, in its frame: h (v + s)^2 + g h^2/2 = h* s^2 + g h*^2/2
    assert h * (v + speed) ** 2 + 0.5 * G * h * h == pytest.approx(hs * speed ** 2 + 0.5 * G * hs * hs, rel=1e-10)


def test_cli_estimate_writes_its_files(tmp_path):
    r = mps_flume("estimate", SEED, "--out", tmp_path, "--dx", "0.05", timeout=120)
    assert r.returncode == 0, r.stderr
    assert "quasi-static foot pressure" in r.stdout and "offshore" in r.stdout
    s = json.loads((tmp_path / "estimate.json").read_text())
    assert s["cells"] == 800 and s["end_time"] == 16.0   # (its time is a benchmark's business, not a test's)
    ours, _, _ = estimate(load_case(SEED), dx=0.05)       # the command writes what the solver gives
    assert s["wall"]["max_depth"] == pytest.approx(ours["wall"]["max_depth"], rel=1e-12)
    assert s["tanimoto"]["p1_pa"] == pytest.approx(ours["tanimoto"]["p1_pa"], rel=1e-12)
    with h5py.File(tmp_path / "estimate.h5") as f:
        assert list(f["eta"]) == ["front", "x10", "x20", "offshore"]
        assert f["wall/depth"].shape == f["time"].shape
        assert float(f["wall/depth"][:].max()) == pytest.approx(s["wall"]["max_depth"])
    assert sorted(os.listdir(tmp_path)) == ["estimate.h5", "estimate.json"]   # no temporary left


@pytest.mark.parametrize("case, args, fragments", [
    (SEED, ["--set", "scene.slop=3"], ["flume_s30_T10.toml: --set scene.slop", "unknown key"]),
    (os.path.join(CASES, "dam_break.toml"), [], ["dam_break.toml: scene.kind:", "needs a flume"]),
    (SEED, ["--cells", "5"], ["--cells", "at least 10"]),
    (SEED, ["--dx", "0.1", "--cells", "100"], ["not allowed with"]),
    (SEED, ["-ksp_type", "cg"], ["-ksp_type: a PETSc flag"]),
])
def test_cli_estimate_bad_input_is_one_line_exit_2(tmp_path, case, args, fragments):
    out = tmp_path / "out"
    r = mps_flume("estimate", case, "--out", out, *args, timeout=120)
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in r.stderr, r.stderr
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    assert not out.exists()

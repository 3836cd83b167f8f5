"""The far wall's force and overturning moment per metre (measure/wall_force.py, probes.wall_force) and
the impulse the collision model takes at walls (summary.json): the kernel on a hand-made wall, the still
tank against rho g h^2 / 2 and rho g h^3 / 6, 2 ranks against 1, a restart, the probes.h5 record, and the
collision's impulse in still water and in a dam break."""
import json
import os

import h5py
import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.measure.wall_force import wall_force_sums
from mps_petsc.output.probes import ProbeWriter, read_probes
from mps_petsc.particles import DUMMY, FLUID, WALL
from mps_petsc.post import formulas
from mps_petsc.post.force import analyze_force
from mps_petsc.post.report import write_report

RHO, G = 1000.0, 9.81
# A tank 0.4 m wide with h = 0.5 m of water, l0 = 0.02 m (h = 25 l0). Two wall layers: with one, the
# wall layer's PPE rows have no neighbour behind them (dummies are no PPE rows) and the wall reads high
# (measured here: F +7..+10 %, M +12..+15 % over 1-2 s); with two, each first-layer row is a full
# stencil of fluid and wall rows and its pressure is the water's.
DEPTH = 0.5
STILL = f"""
[case]
name = "still"
[scene]
kind = "tank"
width = 0.4
depth = {DEPTH}
wall_height = 0.6
[particles]
l0 = 0.02
wall_layers = 2
[time]
dt = 0.002
end = 2.0
[output]
interval = 0.5
[probes]
wall_force = true
[[probes.pressure]]
name = "bottom"
x = 0.2
y = 0.0
"""
PETSC = ["-ksp_rtol", "1e-12"]  # 1 and 2 ranks then agree to rounding until the particles' jitter parts them


def ok(r):
    assert r.returncode == 0, r.stdout + r.stderr
    return r


def summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


@pytest.fixture(scope="module")
def still_case(tmp_path_factory):
    path = tmp_path_factory.mktemp("still") / "still.toml"
    path.write_text(STILL)
    return path


@pytest.fixture(scope="module")
def still(still_case, tmp_path_factory):
    out = tmp_path_factory.mktemp("still_run")
    ok(mps_flume("run", still_case, "--out", out, *PETSC, timeout=600))
    return out


# ---------------------------------------------------------------- the kernel
def _wall(l0, face, rows, p_of_y, foot_row=0):
    """A vertical wall behind the face x = face: its first layer (WALL, p = p_of_y), a second layer
    (WALL), dummies, and the water in front of it, on the lattice ((i + 1/2) l0, (j + 1/2) l0)."""
    x, y, p, kind = [], [], [], []
    for layer, k in ((0, WALL), (1, WALL), (2, DUMMY), (-1, FLUID), (-2, FLUID)):
        for j in range(foot_row - 3, rows):
            xi = face + (layer + 0.5) * l0
            yj = (j + 0.5) * l0
            x.append(xi)
            y.append(yj)
            kind.append(k)
            p.append(p_of_y(yj) if layer == 0 else 1e6)  # every other particle must not count
    return np.array(x), np.array(y), np.array(p), np.array(kind, np.int8)


def test_kernel_integrates_a_linear_pressure():
    """p = a + b (y_top - y) over the wall from the foot to y_top: F = a H + b H^2 / 2 exactly (the
    midpoint rule is exact for a linear p), M = int p s ds plus the midpoint rule's b H l0^2 / 12 (from
    the -2 b curvature of p s)."""
    l0, face, rows = 0.05, 2.0, 20
    top = rows * l0
    a, b = 300.0, RHO * G
    x, y, p, kind = _wall(l0, face, rows, lambda yy: a + b * (top - yy))
    out = np.zeros(2)
    wall_force_sums(x, y, p, kind, x.size, face, l0, 0.0, out)
    H = top
    assert out[0] == pytest.approx(a * H + b * H**2 / 2, rel=1e-13)
    exact_m = a * H**2 / 2 + b * H**3 / 6
    assert out[1] == pytest.approx(exact_m + b * H * l0**2 / 12, rel=1e-13)
    assert abs(out[1] / exact_m - 1) < 0.01  # and close to the integral itself


def test_kernel_counts_only_above_the_foot_and_owned_rows():
    """A foot between lattice rows (the flume's): the rows below it do not count, and the moment is
    about the foot; rows past n (ghosts) do not count."""
    l0, face, rows = 0.1, 40.0, 30
    foot = 0.83  # between rows 7 (y = 0.75) and 8 (y = 0.85)
    x, y, p, kind = _wall(l0, face, rows, lambda yy: 1000.0 * yy)
    first = (kind == WALL) & (np.abs(x - face - 0.5 * l0) < 1e-12) & (y >= foot)
    want_f = l0 * p[first].sum()
    want_m = l0 * (p[first] * (y[first] - foot)).sum()
    out = np.zeros(2)
    wall_force_sums(x, y, p, kind, x.size, face, l0, foot, out)
    assert out == pytest.approx([want_f, want_m], rel=1e-13)
    assert first.sum() == rows - 8
    # the same particles followed by "ghosts" (copies with a large pressure) beyond n
    x2, y2, p2, k2 = (np.concatenate([a, a]) for a in (x, y, p, kind))
    p2[x.size:] = 1e9
    out2 = np.zeros(2)
    wall_force_sums(x2, y2, p2, k2, x.size, face, l0, foot, out2)
    assert np.array_equal(out, out2)


# ---------------------------------------------------------------- the record in probes.h5
def test_probe_writer_keeps_the_force_record_through_a_resume(tmp_path):
    path = tmp_path / "probes.h5"
    w = ProbeWriter(path, ["a"], [], front=False, attrs={}, buffer=3, force=True)
    for i in range(8):
        w.append(0.1 * i, [i], [], None, [10.0 * i, -i])
    w.close()
    with h5py.File(path, "r+") as f:  # a kill between two resizes
        f["force/moment"].resize((7,))
    w = ProbeWriter(path, ["a"], [], front=False, attrs={}, buffer=3, force=True, resume_at=0.45)
    assert w.n_samples == 5
    w.append(0.5, [50], [], None, [500.0, -50.0])
    w.close()
    r = read_probes(path)
    np.testing.assert_array_equal(r["force"]["Fx"], [0, 10, 20, 30, 40, 500])
    np.testing.assert_array_equal(r["force"]["moment"], [0, -1, -2, -3, -4, -50])
    with h5py.File(path) as f:
        assert f["force/Fx"].attrs["units"] == "N/m" and f["force/moment"].attrs["units"] == "N m/m"
    with pytest.raises(ValueError, match="force"):
        ProbeWriter(path, ["a"], [], front=False, attrs={}, resume_at=0.0)  # a record without force
    w = ProbeWriter(tmp_path / "x.h5", ["a"], [], front=False, attrs={}, force=True)
    with pytest.raises(ValueError, match="force values"):
        w.append(0.0, [1.0], [], None, None)
    w.close()
    assert {k: v.size for k, v in read_probes(tmp_path / "x.h5")["force"].items()} == {"Fx": 0, "moment": 0}


def test_force_record_stabilized_and_reported(tmp_path):
    """A noisy step load: the stage-2 record finds the step's level where the raw record's maximum is
    the noise's; the split at a given impact; the report draws fig12 and tabulates both."""
    t = np.arange(0.0, 6.0, 0.002)
    rng = np.random.default_rng(3)
    load = np.where(t > 2.0, 1000.0, 0.0)
    path = tmp_path / "probes.h5"
    with ProbeWriter(path, ["p"], [], front=False, attrs={}, force=True) as w:
        for k in range(t.size):
            f = load[k] + rng.normal(0, 150.0)
            w.append(t[k], [0.0], [], None, [f, 0.4 * f])
    case = {"stabilization": {"half_width": 0.05, "median_window": 0.1, "impulsive_window": 0.5}}
    s = analyze_force(path, case, 3.22, 0.0, impact=2.0)
    assert s["Fx"]["max"] > 1400.0 and abs(s["Fx"]["stabilized_max"] / 1000.0 - 1) < 0.08
    assert s["moment"]["stabilized_max"] == pytest.approx(0.4 * s["Fx"]["stabilized_max"])
    assert s["Fx"]["design"] == max(s["Fx"]["impulsive"], s["Fx"]["standing"])
    analyze_force(path, case, 3.22, 0.0)  # a second pass (a restarted run) replaces the first
    (tmp_path / "summary.json").write_text(json.dumps({"case": "synthetic", "wall_force": s,
                                                        "collision_wall_impulse_Ns_per_m": [1.5, -2.0],
                                                        "wall_returns": {"count": 3, "impulse_Ns_per_m": [0.25, -1.0]},
                                                        "close_pairs": {"count": 12, "mean_shift_l0": 0.0125}}))
    files = write_report(tmp_path, tmp_path / "rep")
    assert "fig12_wall_force.png" in files
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "## Wall force" in md and f"| Fx (kN/m) | {s['Fx']['max'] / 1e3:.3f} |" in md
    assert "impulse (1.5, -2) N s/m" in md
    assert "3 particles, impulse (0.25, -1) N s/m" in md
    assert "opened before the pressure solve: 12 moves, 0.0125 l0 on average" in md
    # the buffered wall: three pads, the step's stage-2 level passing whole through each (no impact:
    # no impulsive or standing split)
    sec = md[md.index("## Buffered wall"):].split("\n\n")[3].splitlines()[2:]
    assert [row.split("|")[1].strip() for row in sec] == ["2", "5", "10"]
    for row in sec:
        assert row.split("|")[8].strip() == "-"
        applied, transmitted = (float(row.split("|")[k]) for k in (10, 11))
        assert transmitted == pytest.approx(applied, rel=0.03) and applied == pytest.approx(1.0, rel=0.1)


def test_the_formulas_loads_stand_beside_the_design_force(tmp_path):
    """Tanimoto's force and moment (with the still water's hydrostatic load) and Asakura's, for the
    flume's own a_I and h, and the design record's ratio to each, in the summary and the report."""
    t = np.arange(0.0, 6.0, 0.002)
    path = tmp_path / "probes.h5"
    with ProbeWriter(path, ["p"], [], front=False, attrs={}, force=True) as w:
        for k in range(t.size):
            f = 3000.0 if t[k] > 2.0 else 0.0
            w.append(t[k], [0.0], [], None, [f, 0.5 * f])
    case = {"stabilization": {"half_width": 0.05, "median_window": 0.1, "impulsive_window": 0.5},
            "physics": {"rho": 1000.0, "g": 9.81}, "scene": {"depth": 1.2}}
    s = analyze_force(path, case, 40.0, 1.0, impact=2.0, flume={"incident_amplitude": 0.25, "inundation_depth": 0.4})
    a, h = 0.25, 0.2                                   # 0.2 m of still water at the wall
    tn, asa = s["formulas"]["tanimoto"], s["formulas"]["asakura"]
    # the loads are the profiles' integrals over the wall, taken here by the trapezoid rule about the
    # foot: Tanimoto's excess plus the still water's hydrostatic pressure, and Asakura's for h = 0.4 m
    z = np.linspace(0.0, 1.5, 300001)                 # height above the wall foot, past both run-ups
    for f, p in ((tn, formulas.tanimoto_profile(z - h, a) + 9810.0 * np.clip(h - z, 0.0, None)),
                 (asa, formulas.asakura_profile(z, 0.4))):
        assert f["Fx"] == pytest.approx(np.trapz(p, z), rel=1e-6)
        assert f["moment"] == pytest.approx(np.trapz(p * z, z), rel=1e-6)
    assert s["Fx"]["design"] == pytest.approx(3000.0, rel=0.01)
    assert tn["ratio_Fx"] == pytest.approx(s["Fx"]["design"] / tn["Fx"]) and asa["ratio_moment"] > 0
    (tmp_path / "summary.json").write_text(json.dumps({"case": "synthetic", "wall_force": s}))
    write_report(tmp_path, tmp_path / "rep")
    md = (tmp_path / "rep" / "report.md").read_text()
    assert f"| {tn['Fx'] / 1e3:.3f} | {tn['moment'] / 1e3:.3f} | {tn['ratio_Fx']:.2f} |" in md
    assert f"| Asakura et al. (2000) | h = 0.4 m (the front gauge's largest depth, its reflection in) | {asa['Fx'] / 1e3:.3f} |" in md


# ---------------------------------------------------------------- the still tank
def test_still_tank_force_and_moment_are_hydrostatic(still):
    """Mean over 1-2 s against rho g h^2 / 2 and rho g h^3 / 6, raw and stabilized. Measured: F/F0 1.001,
    M/M0 1.016 (the midpoint rule gives M0 (1 + 1/(2 N^2)) = +0.08 %; the rest is the wall near the
    surface: the rows within ~4 l0 of it read up to 1.4 rho g (h - y), and the wall rows just above the
    still water carry a little pressure from the water under them). Per sample the force scatters by
    ~9 % (sd); the stage-2 record stays within 1.2 % (F) and 4 % (M) of the hydrostatic values."""
    r = read_probes(still / "probes.h5")
    t, f, m = r["time"], r["force"]["Fx"], r["force"]["moment"]
    f0, m0 = RHO * G * DEPTH**2 / 2, RHO * G * DEPTH**3 / 6
    late = t >= 1.0
    assert abs(f[late].mean() / f0 - 1) < 0.03, f[late].mean() / f0
    assert abs(m[late].mean() / m0 - 1) < 0.04, m[late].mean() / m0
    with h5py.File(still / "probes.h5") as h:
        med_f = h["force_stabilized/Fx/median"][:]
        med_m = h["force_stabilized/moment/median"][:]
        assert h["force_stabilized/Fx/band_min"].shape == t.shape
    assert np.all(np.abs(med_f[late] / f0 - 1) < 0.05)
    assert np.all(np.abs(med_m[late] / m0 - 1) < 0.07)
    s = summary(still)["wall_force"]
    assert s["Fx"]["max"] == f.max() and s["moment"]["max"] == m.max()
    assert s["Fx"]["stabilized_max"] == pytest.approx(med_f.max()) and s["Fx"]["unit"] == "N/m"
    assert s["wall_x"] == 0.4 and s["wall_foot"] == 0.0


def test_two_ranks_give_the_serial_force_record(still_case, still, tmp_path):
    """The wall is on the last rank; on 2 ranks the record repeats the serial one to what CG leaves
    (measured 3e-12 of the record's largest value up to 0.5 s; still water's jitter parts runs on
    different rank counts after ~0.8 s, as it does any two runs whose rounding differs)."""
    ok(mps_flume("run", still_case, "--out", tmp_path, "--end-time", 0.5, *PETSC, ranks=2, timeout=600))
    a, b = read_probes(still / "probes.h5"), read_probes(tmp_path / "probes.h5")
    n = b["time"].size
    assert n == 251 and np.array_equal(a["time"][:n], b["time"])
    for k in ("Fx", "moment"):
        diff = np.abs(a["force"][k][:n] - b["force"][k]).max() / np.abs(a["force"][k][:n]).max()
        assert diff < 1e-8, (k, diff)
    assert summary(tmp_path)["ranks"] == 2


def test_restart_repeats_the_force_record(still_case, still, tmp_path):
    """Stopped at 0.1 s and continued to 0.2 s: every probe series, the force's included, is the
    uninterrupted run's bit for bit."""
    ok(mps_flume("run", still_case, "--out", tmp_path, "--end-time", 0.1, *PETSC))
    ok(mps_flume("run", still_case, "--out", tmp_path, "--end-time", 0.2, "--restart", *PETSC))
    a, b = read_probes(still / "probes.h5"), read_probes(tmp_path / "probes.h5")
    n = b["time"].size
    assert n == 101
    for k in ("Fx", "moment"):
        assert np.array_equal(a["force"][k][:n], b["force"][k]), k
    assert np.array_equal(a["pressure"]["bottom"][:n], b["pressure"]["bottom"])
    assert summary(tmp_path)["wall_force"]["Fx"]["max"] == b["force"]["Fx"].max()


# ---------------------------------------------------------------- the collision's impulse
def test_collision_takes_nothing_at_still_walls(still_case, tmp_path):
    """Still water over its first 0.2 s: the pressure holds every particle off the walls and off each
    other, so the collision guard takes nothing (with the stabilized scheme the start-up fall of about l0
    brought fluid pairs within 0.5 l0, never a wall; that the fluid pairs' impulses cancel is held on the
    dam break of test_restart.py)."""
    ok(mps_flume("run", still_case, "--out", tmp_path, "--end-time", 0.2))
    s = summary(tmp_path)
    assert s["collision_wall_impulse_Ns_per_m"] == [0.0, 0.0]
    assert s["collision_fluid_impulse_abs_Ns_per_m"] == 0.0


def test_collision_impulse_at_the_far_wall_of_a_dam_break(tmp_path):
    """The surge reaches the far wall near 0.22 s. With the pmin scheme (dummies without pressure, the
    guard at 0.8 l0) the collision takes x-momentum from the water by 0.4 s (against the flow: the
    impulse it hands the wall, Jx, is > 0; measured at a/10: Jx = 7.95 N s/m, 7.8 % of the water's
    mass times sqrt(2 g 2a)). With the stabilized scheme the wall's own pressure stops most of the
    water: the guard (0.5 l0) takes 1.23 N s/m, 1.2 %."""
    a = 0.146
    momentum = RHO * a * 2 * a * np.sqrt(2 * G * 2 * a)
    taken = {}
    for scheme in ("pmin", "stabilized"):
        out = tmp_path / scheme
        ok(mps_flume("run", os.path.join(CASES, "dam_break.toml"), "--out", out, "--end-time", 0.4,
                     "--set", "particles.l0=0.0146", "--set", "output.interval=0.1", "--set", f"mps.scheme={scheme}"))
        s = summary(out)
        taken[scheme] = s["collision_wall_impulse_Ns_per_m"][0]
        assert s["wall_force"]["Fx"]["max"] > 0.0
    assert taken["pmin"] > 0.03 * momentum, taken["pmin"] / momentum
    assert 0.0 <= taken["stabilized"] < 0.25 * taken["pmin"], taken
"""The flume at a coarse resolution (l0 = 0.1 m, 2 ranks): the piston's wave against shallow-water
theory, arrival speeds, the stabilized wall probes, the summary and the report; the stabilize command."""
import json
import math
import os

import h5py
import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.post import formulas
from mps_petsc.output.hdf5 import read_probes

G = 9.81


@pytest.fixture(scope="module")
def flume(tmp_path_factory):
    out = tmp_path_factory.mktemp("flume")
    r = mps_flume("run", os.path.join(CASES, "flume_s30_T10.toml"), "--out", out, "--set", "particles.l0=0.1",
                  "--set", "time.dt=0.005", "--set", "output.interval=1.0", "--end-time", "14.0", ranks=2)
    assert r.returncode == 0, r.stderr
    return out


def test_offshore_crest_matches_simple_wave_theory(flume):
    eta = read_probes(flume / "probes.h5")["eta"]["offshore"]
    crest = formulas.simple_wave_crest(1.0, 4.0, 10.0)  # 0.441 m
    assert abs(eta.max() / crest - 1) < 0.15


def test_front_travels_at_the_long_wave_speed(flume):
    d = read_probes(flume / "probes.h5")
    t = d["time"]
    arrival, amp = {}, {}
    for g in ("offshore", "x20", "x10"):
        e = d["eta"][g]
        amp[g] = e[: np.argmax(e) + 1].max()
        arrival[g] = t[np.argmax(e > 0.1 * amp[g])]  # the front: 10% of the crest
    for a, b, xa, xb in (("offshore", "x20", 10.0, 20.0), ("x20", "x10", 20.0, 30.0)):
        h = 1.0 - 0.5 * ((xa - 10.0) + (xb - 10.0)) / 30.0  # mean still depth over the beach stretch
        c = math.sqrt(G * (h + 0.5 * (amp[a] + amp[b])))
        speed = (xb - xa) / (arrival[b] - arrival[a])
        assert abs(speed / c - 1) < 0.10, (a, b, speed, c)


def test_summary_has_the_split_and_the_formulas(flume):
    s = json.loads((flume / "summary.json").read_text())
    f = s["flume"]
    assert 11.0 < f["impact_time"] < 13.5 and s["impact_time"] == f["impact_time"]
    bottom = s["probes"]["bottom"]
    assert bottom["design_pa"] == max(bottom["impulsive_pa"], bottom["standing_pa"]) > 1000.0
    assert f["impact_time"] <= bottom["impulsive_t"] <= f["impact_time"] + 0.5
    assert f["profiles"][0]["label"] == "impact + 1.0 s"
    assert len(f["profiles"][0]["z"]) == len(f["profiles"][0]["p"]) > 10
    assert set(f["gauges"]) == {"front", "x10", "x20", "offshore"}
    a = f["incident_amplitude"]
    assert f["tanimoto"]["p1_pa"] == pytest.approx(2.2 * 1000 * G * a)
    assert f["tanimoto"]["ratio"] == pytest.approx(bottom["design_pa"] / f["tanimoto"]["p1_pa"])
    assert f["asakura"]["p0_pa"] == pytest.approx(3 * 1000 * G * f["inundation_depth"])
    with h5py.File(flume / "probes.h5") as h:
        for k in ("mean", "band_min", "band_max", "median"):
            assert h[f"stabilized/bottom/{k}"].shape == h["time"].shape
        assert np.all(h["stabilized/bottom/band_min"][:] <= h["stabilized/bottom/band_max"][:])


def test_report_from_the_run(flume, tmp_path):
    r = mps_flume("report", flume, "--out", tmp_path / "rep")
    assert r.returncode == 0, r.stderr
    for name in ("fig04_bottom_pressure.png", "fig09_wave_heights.png", "fig10_profile.png",
                 "fig11_profiles.png", "snapshot_impact.png", "fig12_wall_force.png", "report.md"):
        assert (tmp_path / "rep" / name).stat().st_size > 1000
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "Missing" not in md and "## Wall force" in md and "Collision model at walls" in md


def test_wall_force_of_the_flume(flume):
    """The 1/30 beach leaves the wall foot dry: no force until the wave arrives. After the impact the
    stage-2 force and the integral of the stage-2 pressure profile up the wall are two readings of one
    load (measured at impact + 1 s: 1489 N/m against 1282 N/m; the wall probes average fluid and wall
    particles within 4 l0 = 0.4 m, their p = 0 surface rows included)."""
    d = read_probes(flume / "probes.h5")
    s = json.loads((flume / "summary.json").read_text())
    t, force = d["time"], d["force"]["Fx"]
    impact = s["impact_time"]
    assert force[t < impact - 0.5].max() == 0.0 and force.max() > 0.0
    wf = s["wall_force"]
    assert wf["wall_x"] == 40.0 and wf["wall_foot"] == pytest.approx(1.0)
    for k in ("Fx", "moment"):
        assert wf[k]["design"] == max(wf[k]["impulsive"], wf[k]["standing"]) == wf[k]["stabilized_max"]
        assert wf[k]["max"] == d["force"][k].max() >= wf[k]["stabilized_max"]
    prof = s["flume"]["profiles"][0]
    with h5py.File(flume / "probes.h5") as h:
        median = h["force_stabilized/Fx/median"][:]
    ratio = median[np.argmin(np.abs(t - prof["t"]))] / np.trapz(prof["p"], prof["z"])
    assert 0.8 < ratio < 1.5, ratio


def test_stabilize_command(tmp_path):
    t = np.arange(0, 6, 0.002)
    rng = np.random.default_rng(5)
    p = np.where(t > 2.0, 6000.0, 0.0) + rng.normal(0, 600, t.size)
    rec = tmp_path / "rec.csv"
    np.savetxt(rec, np.c_[t, p], delimiter=",", header="time,pressure", comments="")
    r = mps_flume("stabilize", rec, "--out", tmp_path / "out.csv")
    assert r.returncode == 0, r.stderr
    assert "impact at t = " in r.stdout and "standing" in r.stdout
    out = np.genfromtxt(tmp_path / "out.csv", delimiter=",", names=True)
    assert out.dtype.names == ("time", "pressure", "mean", "band_min", "band_max", "median")
    assert abs(np.mean(out["median"][(t > 3) & (t < 5.5)]) / 6000 - 1) < 0.02
    bad = mps_flume("stabilize", tmp_path / "none.csv", "--out", tmp_path / "x.csv")
    assert bad.returncode == 2 and bad.stderr.startswith("error: ") and "none.csv" in bad.stderr
    assert not (tmp_path / "x.csv").exists()

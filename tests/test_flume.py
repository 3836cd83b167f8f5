"""The flume at a coarse resolution (l0 = 0.1 m, 2 ranks): the piston's wave against shallow-water
theory, arrival speeds, the stabilized wall probes, the summary and the report; the stabilize command.
The run is conftest's `flume` fixture."""
import json
import math

import h5py
import numpy as np
import pytest

from conftest import mps_flume
from figures import RAW_GREY, TAB_GREEN, TAB_RED, WALL_GREY, check_png, colour_pixels
from mps_petsc.post import formulas
from mps_petsc.output.probes import read_probes

G = 9.81


def test_offshore_crest_matches_simple_wave_theory(flume):
    """Simple-wave theory knows no dispersion: it gives the wave's body, over which the steep front
    puts a peak of its own (the record's 1 s mean / its maximum: 0.471 / 0.524 m here, 0.457 / 0.535 m
    at the paper's l0 = 0.02 m; the stabilized scheme, which damps the front, 0.438 / 0.482 m there)."""
    d = read_probes(flume / "probes.h5")
    t, eta = d["time"], d["eta"]["offshore"]
    crest = formulas.simple_wave_crest(1.0, 4.0, 10.0)  # 0.441 m
    k = int(round(1.0 / (t[1] - t[0])))
    body = np.convolve(eta, np.ones(k) / k, mode="valid")
    assert abs(body.max() / crest - 1) < 0.10
    assert 1.0 < eta.max() / crest < 1.25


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
    # Takanashi et al.: about 11 s (measured 10.93 s here, 11.41 s at the paper's l0; the shallow-water
    # estimate 11.61 s)
    assert 10.5 < f["impact_time"] < 13.5 and s["impact_time"] == f["impact_time"]
    bottom = s["probes"]["bottom"]
    assert bottom["design_pa"] == max(bottom["impulsive_pa"], bottom["standing_pa"])
    # the standing phase is slow: the wall foot then carries about the hydrostatic pressure of the water
    # standing at the wall, whose depth the front gauge (0.02 m from it) measures independently of the
    # pressure probe: rho g h within 30 % (measured 1.10 rho g h at l0 = 0.1 m; a factor 2 fails)
    assert abs(bottom["standing_pa"] / (1000 * G * f["inundation_depth"]) - 1) < 0.3
    assert f["impact_time"] <= bottom["impulsive_t"] <= f["impact_time"] + 0.5
    assert f["profiles"][0]["label"] == "impact + 1.0 s"
    assert len(f["profiles"][0]["z"]) == len(f["profiles"][0]["p"]) > 10
    assert set(f["gauges"]) == {"front", "x10", "x20", "offshore"}
    d = read_probes(flume / "probes.h5")
    # a_I: the offshore crest before the wall's reflection can come back the 30 m, at no more than
    # sqrt(g (h + a)) = sqrt(9.81 * 1.45) = 3.8 m/s: after impact + 8 s, past the run's end at 14 s. So
    # a_I is the record's maximum above the level the still water settled at there before the wave
    # (0.5-2.7 s): with one free-surface row it lies within a quarter particle of the nominal level
    # (measured +0.12 l0; the stabilized scheme's three p = 0 rows compacted, -0.36 l0)
    a, off = f["incident_amplitude"], f["gauges"]["offshore"]
    assert abs(off["settled_eta"]) < 0.25 * f["l0"]
    t = d["time"]
    assert off["settled_eta"] == pytest.approx(float(d["eta"]["offshore"][(t >= 0.5) & (t <= 10 / 9.81 ** 0.5 - 0.5)].mean()))
    assert a == pytest.approx(float(d["eta"]["offshore"].max()) - off["settled_eta"], rel=1e-12)
    assert f["gauges"]["x10"]["settled_eta"] is None       # over the beach the wave's arrival is not bounded
    # Tanimoto p1 = 2.2 rho g a_I: by hand 2.2 * 1000 * 9.81 * 0.441 = 9518 Pa for the theoretical crest;
    # a_I is the record's peak, the front's (1.16 times the theory's crest here, as in the crest test)
    assert 1.0 < f["tanimoto"]["p1_pa"] / 9518.0 < 1.25
    assert f["tanimoto"]["p1_pa"] / a == pytest.approx(21582.0, rel=1e-6)     # 2.2 * 1000 * 9.81 Pa/m
    # the 1/30 beach rises 1 m over its 30 m: the wall foot is at the still-water level, where
    # Tanimoto's excess pressure is the whole bottom pressure
    assert f["wall_foot"] == pytest.approx(1.0) and f["tanimoto"]["still_water_pa"] == 0.0
    # Asakura h: the largest depth at the front gauge, 0.02 m before the wall, where the bed is
    # 0.02 / 30 m below the still-water level; p0 = 3 rho g h = 29430 Pa/m * h
    h = f["inundation_depth"]
    assert h == pytest.approx(float(d["eta"]["front"].max()) + 0.02 / 30, abs=1e-9)
    assert f["asakura"]["p0_pa"] / h == pytest.approx(29430.0, rel=1e-6)
    with h5py.File(flume / "probes.h5") as h:
        for k in ("mean", "band_min", "band_max", "median"):
            assert h[f"stabilized/bottom/{k}"].shape == h["time"].shape
        assert np.all(h["stabilized/bottom/band_min"][:] <= h["stabilized/bottom/band_max"][:])


def test_report_from_the_run(flume, tmp_path):
    r = mps_flume("report", flume, "--out", tmp_path / "rep")
    assert r.returncode == 0, r.stderr
    for name in ("fig04_bottom_pressure.png", "fig09_wave_heights.png", "fig10_profile.png",
                 "fig11_profiles.png", "snapshot_impact.png", "fig12_wall_force.png"):
        check_png(tmp_path / "rep" / name)
    # drawn with their data (a data line has far more pixels than its legend sample): fig04 the raw
    # record and the impact line, fig10 the Tanimoto profile, the snapshot its wall
    rep = tmp_path / "rep"
    assert colour_pixels(rep / "fig04_bottom_pressure.png", RAW_GREY) > 1000
    assert colour_pixels(rep / "fig04_bottom_pressure.png", TAB_RED) > 300
    assert colour_pixels(rep / "fig10_profile.png", TAB_GREEN) > 300
    assert colour_pixels(rep / "snapshot_impact.png", WALL_GREY) > 5000
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "Missing" not in md and "## Wall force" in md and "Collision model at walls" in md
    assert "## Shallow-water cross-check" in md and "| largest depth at the wall (m) |" in md
    off = json.loads((flume / "summary.json").read_text())["flume"]["gauges"]["offshore"]
    assert f"| {off['settled_eta']:.4f} | {off['max_eta_settled']:.3f} |" in md          # the gauges' table
    # the impulsive window's raw peak: its excess over the stage-2 record is a pulse some tens of ms long
    # at this l0 (measured 30 ms), of which the two stages keep a fraction (measured 0.18)
    b = json.loads((flume / "summary.json").read_text())["probes"]["bottom"]
    assert b["impulsive_raw_pa"] > b["impulsive_pa"] and 0.0 < b["filter_retention"] < 0.5 and b["impulsive_width_s"] < 0.2
    assert f"| {b['impulsive_raw_pa'] / 1e3:.2f} | {b['impulsive_width_s']:.3f} | {b['filter_retention']:.2f} |" in md
    # the design formulas' loads beside the wall force, for this run's own a_I and h
    assert "| Tanimoto et al. (1984), with the still water |" in md and "| Asakura et al. (2000) |" in md


def test_wall_force_of_the_flume(flume):
    """The 1/30 beach leaves the wall foot dry: no load until the wave arrives (the run-up tongue wets
    the foot about 0.5 s before the bottom probe's impact, with a film's weight: measured 0.33 N/m
    against a 4 kN/m peak, on 2 ranks at l0 = 0.1 m). After the impact the
    stage-2 force and the integral of the stage-2 pressure profile up the wall are two readings of one
    load (measured at impact + 1 s: 1489 N/m against 1282 N/m; the wall probes average fluid and wall
    particles within 4 l0 = 0.4 m, their p = 0 surface rows included)."""
    d = read_probes(flume / "probes.h5")
    s = json.loads((flume / "summary.json").read_text())
    t, force = d["time"], d["force"]["Fx"]
    impact = s["impact_time"]
    assert force[t < impact - 1.0].max() == 0.0 and force.max() > 0.0
    assert force[t < impact - 0.5].max() < 1e-3 * force.max()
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

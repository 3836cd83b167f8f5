"""post/report.py on synthetic run folders (h5py + json written here; no solver run)."""
import json
import os

import h5py
import numpy as np
import pytest

from figures import RAW_GREY, TAB_GREEN, WALL_GREY, check_png, colour_pixels
from mps_petsc.post import plotting
from mps_petsc.post.report import write_report, write_sweep_report

RUN_FIGS = ["fig04_bottom_pressure.png", "fig09_wave_heights.png", "fig10_profile.png",
            "fig11_profiles.png", "snapshot_impact.png"]
PROBES = {"bottom": {"z": 0.0, "impulsive_pa": 23456.0, "impulsive_t": 11.25, "standing_pa": 15432.0,
                     "standing_t": 12.6, "design_pa": 17890.0},
          "w01": {"z": 0.04, "impulsive_pa": 21000.0, "impulsive_t": 11.27, "standing_pa": 14780.0,
                  "standing_t": 12.61, "design_pa": 16500.0}}
GAUGES = {"offshore": 30.0, "x20": 20.0, "x10": 10.0, "front": 0.02}


def _write_probes(path, impact=11.2, stabilized=True):
    t = np.linspace(0.0, 20.0, 2001)
    pulse = np.exp(-((t - impact) / 0.3) ** 2)
    with h5py.File(path, "w") as f:
        f["time"] = t
        gp, ge = f.create_group("pressure", track_order=True), f.create_group("eta", track_order=True)
        rng = np.random.default_rng(1)
        for i, name in enumerate(PROBES):
            smooth = 9000.0 + 12000.0 * pulse * (1 - 0.1 * i)
            gp[name] = smooth + rng.normal(0, 1500.0, t.size)
            if stabilized:
                g = f.create_group(f"stabilized/{name}")
                g["mean"], g["median"] = smooth, smooth * 0.98
                g["band_min"], g["band_max"] = smooth - 800.0, smooth + 800.0
        for k, d in enumerate(GAUGES.values()):
            ge[list(GAUGES)[k]] = (0.1 + 0.2 * (30 - d) / 30) * np.exp(-((t - impact + d / 4) / 1.5) ** 2)


def _write_particles(path, times=(0.0, 11.0, 11.4, 20.0)):
    l0 = 0.05
    xf, yf = np.meshgrid(np.arange(36.5, 40.0, l0) + l0 / 2, np.arange(0.8, 1.5, l0) + l0 / 2)
    xw, yw = np.meshgrid(40.0 + l0 * (np.arange(3) + 0.5), np.arange(0.0, 4.0, l0))
    xb, yb = np.meshgrid(np.arange(36.5, 40.0, l0), 0.8 - l0 * (np.arange(3) + 0.5))
    x = np.concatenate([xf.ravel(), xw.ravel(), xb.ravel()])
    y = np.concatenate([yf.ravel(), yw.ravel(), yb.ravel()])
    kind = np.concatenate([np.zeros(xf.size), np.full(xw.size, 1), np.full(xb.size, 2)]).astype(np.int8)
    with h5py.File(path, "w") as f:
        for i, t in enumerate(times):
            g = f.create_group(f"snapshots/{i:06d}")
            g.attrs["time"], g.attrs["step"] = t, 100 * i
            g["x"], g["y"], g["kind"] = x, y, kind
            g["p"] = np.where(kind == 0, 1000 * 9.81 * np.clip(1.5 - y, 0, None) * (1 + i), 0.0)


def _flume(period=10.0, slope="1/30", a=0.35, impact=11.2, profiles=True):
    z = np.linspace(0.0, 1.2, 13)
    profs = None
    if profiles:
        profs = [{"label": lab, "t": impact + dt, "z": z.tolist(),
                  "p": (1000 * 9.81 * 2.5 * a * np.clip(1 - z / 1.1, 0, None) * (1.2 - 0.1 * k)).tolist()}
                 for k, (lab, dt) in enumerate([("impact + 1.0 s", 1.0), ("impact + 0.5 s", 0.5),
                                                ("impact + 1.5 s", 1.5)])]
    scale = a / 0.35
    return {
        "swl": 1.0, "wall_x": 40.0, "wall_foot": 0.8, "slope": slope, "period": period, "stroke": 4.0,
        "l0": 0.05, "impact_time": impact,
        "probes": {n: {k: (v * scale if k.endswith("_pa") else v) for k, v in d.items()}
                   for n, d in PROBES.items()},
        "profiles": profs,
        "gauges": {n: {"distance_from_wall": d, "max_eta": round(a * (1 + (30 - d) / 30), 4), "t_max": 10.0}
                   for n, d in GAUGES.items()},
        "incident_amplitude": a, "inundation_depth": 0.42,
        "tanimoto": {"a_i": a, "p1_pa": 2.2 * 1000 * 9.81 * a, "runup_m": 3 * a,
                     "ratio": PROBES["bottom"]["design_pa"] * scale / (2.2 * 1000 * 9.81 * a)},
        "asakura": {"h": 0.42, "p0_pa": 3 * 1000 * 9.81 * 0.42,
                    "ratio": PROBES["bottom"]["design_pa"] * scale / (3 * 1000 * 9.81 * 0.42)},
    }


def make_run(d, case="flume_T10", flume=None, particles=True, stabilized=True):
    d.mkdir(parents=True)
    summary = {"case": case, "particles": 123456, "ranks": 8, "steps": 40000, "end_time": 20.0,
               "wall_time_s": 5432.1}
    if flume is not None:
        summary["flume"] = flume
    (d / "summary.json").write_text(json.dumps(summary))
    _write_probes(d / "probes.h5", stabilized=stabilized)
    if particles:
        _write_particles(d / "particles.h5")
    return d


@pytest.fixture
def drawn(monkeypatch):
    """What the report drew, by figure file: per axes, its lines {label: (x, y, colour)}, the
    single-point markers [(x, y, colour)], its scatter collections [(offsets, values)] and its title."""
    figs = {}
    save = plotting.save

    def capture(fig, path):
        axes = []
        for ax in fig.axes:
            lines, points = {}, []
            for ln in ax.lines:
                x, y = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
                lines[ln.get_label()] = (x, y, ln.get_color())
                if x.size == 1:
                    points.append((float(x[0]), float(y[0]), ln.get_color()))
            scatters = [(np.array(c.get_offsets()), None if c.get_array() is None else np.array(c.get_array()))
                        for c in ax.collections if hasattr(c, "get_offsets")]
            axes.append({"lines": lines, "points": points, "scatters": scatters, "title": ax.get_title()})
        figs[os.path.basename(path)] = axes
        save(fig, path)

    monkeypatch.setattr(plotting, "save", capture)
    return figs


def test_full_flume_report(tmp_path, drawn):
    run = make_run(tmp_path / "run", flume=_flume())
    out = tmp_path / "report"
    files = write_report(run, out)
    assert files == RUN_FIGS + ["report.md"]
    for name in RUN_FIGS:
        check_png(out / name)
    md = (out / "report.md").read_text()
    for s in ("flume_T10", "123456", "40000", "5432.1", "11.200",
              "| bottom | 0.000 | 23.46 | 11.250 | 15.43 | 12.600 | 17.89 |",
              "| w01 | 0.040 | 21.00 | 11.270 | 14.78 | 12.610 | 16.50 |",
              "0.350", "0.420", "7.55", "12.36"):  # a_I, h, Tanimoto p1, Asakura p0
        assert s in md, s
    for name in RUN_FIGS:
        assert f"]({name})" in md
    assert "Missing" not in md and "could not be drawn" not in md
    # a flume summary without the case in probes.h5: the cross-check says why it has no estimate
    assert "## Shallow-water cross-check\n\nNo estimate: probes.h5 holds no case to solve.\n" in md

    with h5py.File(run / "probes.h5") as f:
        t, raw = f["time"][:], f["pressure/bottom"][:]
        median = f["stabilized/bottom/median"][:]
        eta = {k: f[f"eta/{k}"][:] for k in GAUGES}

    # fig04: the bottom probe's record and its stage-2 median in kPa, the impact and the peaks
    ax = drawn["fig04_bottom_pressure.png"][0]
    x, y, _ = ax["lines"]["raw MPS"]
    np.testing.assert_array_equal(x, t)
    np.testing.assert_allclose(y, raw / 1000, rtol=1e-12)
    np.testing.assert_allclose(ax["lines"]["stage-2 median"][1], median / 1000, rtol=1e-12)
    assert ax["lines"]["impact t = 11.20 s"][0].tolist() == [11.2, 11.2]
    assert ax["lines"]["design 17.89 kPa"][1].tolist() == [17.89, 17.89]
    assert (11.25, 23.456, "tab:red") in ax["points"] and (12.6, 15.432, "tab:green") in ax["points"]
    assert colour_pixels(out / "fig04_bottom_pressure.png", RAW_GREY) > 1000   # the record, not a legend sample

    # fig09: every gauge's record, and max eta against the distance from the wall
    top, bottom = drawn["fig09_wave_heights.png"]
    for name, d in GAUGES.items():
        np.testing.assert_allclose(top["lines"][f"{name} ({d:g} m from the wall)"][1], eta[name], rtol=1e-12)
    (d, m, _), = [v for k, v in bottom["lines"].items() if len(v[0]) == len(GAUGES)]
    assert d.tolist() == [30.0, 20.0, 10.0, 0.02]
    np.testing.assert_allclose(m, [0.35, 0.35 * (1 + 10 / 30), 0.35 * (1 + 20 / 30), 0.35 * (1 + 29.98 / 30)],
                               atol=1e-4)

    # fig10: the design-formula profiles worked out by hand. SWL 1.0 m, wall foot 0.8 m: z_SWL = 0.2 m.
    # Tanimoto, a_I = 0.35 m: p1 = 2.2 * 1000 * 9.81 * 0.35 = 7553.7 Pa up to z_SWL, 0 at z_SWL + 3 a_I = 1.25 m.
    # Hydrostatic: 1000 * 9.81 * 0.2 = 1962 Pa at the foot. Asakura-type, h = 0.42 m: 3 rho g h = 12360.6 Pa
    # at the foot, 0 at 3h = 1.26 m; 2.2 rho g h = 9064.44 Pa, 0 at 0.924 m.
    lines = drawn["fig10_profile.png"][0]["lines"]
    tan = lines["Tanimoto, a_I = 0.350 m (p1 = 7.55 kPa)"]
    np.testing.assert_allclose(tan[0], [7.5537, 7.5537, 0.0], atol=1e-9)
    np.testing.assert_allclose(tan[1], [0.0, 0.2, 1.25], atol=1e-12)
    np.testing.assert_allclose(lines["hydrostatic, still water 0.20 m"][0], [1.962, 0.0], atol=1e-9)
    asa3, asa22 = lines["3 × hydrostatic of h = 0.420 m"], lines["2.2 × hydrostatic of h = 0.420 m"]
    np.testing.assert_allclose(asa3[0], [12.3606, 0.0], atol=1e-9)
    np.testing.assert_allclose(asa3[1], [0.0, 1.26], atol=1e-12)
    np.testing.assert_allclose(asa22[0], [9.06444, 0.0], atol=1e-9)
    np.testing.assert_allclose(asa22[1], [0.0, 0.924], atol=1e-12)
    prof = _flume()["profiles"][0]                        # impact + 1.0 s, the one fig10 shows
    mps = lines["MPS stage-2, impact + 1.0 s (t = 12.20 s)"]
    np.testing.assert_allclose(mps[0], np.array(prof["p"]) / 1000, rtol=1e-12)
    np.testing.assert_allclose(mps[1], prof["z"], rtol=1e-12)
    assert colour_pixels(out / "fig10_profile.png", TAB_GREEN) > 300            # the Tanimoto line drawn

    # fig11: the three profiles
    assert sum(k.startswith("impact + ") for k in drawn["fig11_profiles.png"][0]["lines"]) == 3

    # snapshot: the fluid within 3 m of the wall coloured by its pressure in kPa, at the snapshot
    # nearest the impact (11.0 or 11.4 s, 0.2 s either side of 11.2 s); walls and dummies in grey
    ax = drawn["snapshot_impact.png"][0]
    when = 11.0 if "t = 11.000 s" in ax["title"] else 11.4
    assert f"t = {when:.3f} s" in ax["title"]
    (solid_xy, _), (fluid_xy, fluid_p) = ax["scatters"][:2]
    with h5py.File(run / "particles.h5") as f:
        g = [f["snapshots"][k] for k in sorted(f["snapshots"]) if f["snapshots"][k].attrs["time"] == when][0]
        px, py, pp, kind = g["x"][:], g["y"][:], g["p"][:], g["kind"][:]
    near = px >= 40.0 - 3.0 - 0.05
    fl = near & (kind == 0)
    np.testing.assert_allclose(fluid_xy, np.c_[px[fl], py[fl]], rtol=1e-12)
    np.testing.assert_allclose(fluid_p, pp[fl] / 1000, rtol=1e-12)
    assert len(solid_xy) == int((near & (kind != 0)).sum())
    assert colour_pixels(out / "snapshot_impact.png", WALL_GREY) > 5000        # the wall block


def test_report_without_impact_or_profiles(tmp_path):
    fl = _flume(impact=None, profiles=False)
    fl["incident_amplitude"] = None
    fl["tanimoto"] = None
    run = make_run(tmp_path / "run", flume=fl, stabilized=False)
    out = tmp_path / "report"
    files = write_report(run, out)
    assert "report.md" in files
    assert "fig10_profile.png" not in files and "fig11_profiles.png" not in files
    for name in ("fig04_bottom_pressure.png", "fig09_wave_heights.png", "snapshot_impact.png"):
        assert name in files
        check_png(out / name)
    md = (out / "report.md").read_text()
    assert "not reached" in md
    missing = md[md.index("## Missing"):]
    for s in ("pressure profiles", "impact time", "incident amplitude", "Tanimoto p1", "stabilized"):
        assert s in missing, s
    assert "could not be drawn" not in md


def test_report_of_non_flume_run_without_particles(tmp_path):
    run = make_run(tmp_path / "run", case="dam_break", particles=False, stabilized=False)
    files = write_report(run, tmp_path / "report")
    assert files == ["fig04_bottom_pressure.png", "fig09_wave_heights.png", "report.md"]
    md = (tmp_path / "report" / "report.md").read_text()
    assert "flume summary" in md and "particles.h5" in md and "could not be drawn" not in md
    assert "Shallow-water" not in md          # neither a flume summary nor a case: no cross-check


def test_sweep_report(tmp_path, drawn):
    runs = tmp_path / "runs"
    for i, (T, slope, a) in enumerate([(10.0, "1/30", 0.3), (15.0, "1/30", 0.4), (10.0, "1/50", 0.5)]):
        make_run(runs / f"r{i}", case=f"flume_{i}", flume=_flume(T, slope, a), particles=False)
    make_run(runs / "dam", case="dam_break", particles=False)
    out = runs / "sweep"  # inside runs_dir: must not be taken for a run
    files = write_sweep_report(runs, out)
    assert files == ["fig06_pressure_vs_offshore.png", "fig07_pressure_vs_front.png", "sweep.md"]
    for name in files[:2]:
        check_png(out / name)
    md = (out / "sweep.md").read_text()
    table = [line for line in md.splitlines() if line.startswith("|")]
    assert len(table) == 2 + 3
    assert "Skipped `dam`" in md and "no flume summary" in md
    assert "sweep" not in md.split("## Skipped")[1].split("## Notes")[0].replace("Skipped `dam`", "")
    # sorted by slope (steepest first), then period; offshore max η = a here
    assert [row.split("|")[1].strip() for row in table[2:]] == ["r0", "r1", "r2"]
    assert "| r2 | 10.0 | 1/50 | 123456 | 0.500 |" in md
    # fig06: each run's bottom design pressure (filled black) at its offshore max eta = a, beside the
    # Tanimoto line p1 = 2.2 rho g a = 21.582 kPa per metre of a. The design pressures scale with a
    # from 17.89 kPa at a = 0.35 m: 15.334, 20.446, 25.557 kPa at a = 0.3, 0.4, 0.5 m.
    ax = drawn["fig06_pressure_vs_offshore.png"][0]
    design = sorted((round(x, 6), round(y, 3)) for x, y, c in ax["points"] if c == "k")
    assert design == [(0.3, 15.334), (0.4, 20.446), (0.5, 25.557)]
    (x, y, _), = [v for v in ax["lines"].values() if v[2] == "tab:green"]
    assert x[0] == 0.0 and y[0] == 0.0 and y[-1] / x[-1] == pytest.approx(21.582, rel=1e-12)


@pytest.mark.parametrize("bad", ["{not json", json.dumps({"case": "x", "flume": None})])
def test_sweep_without_flume_runs(tmp_path, bad):
    (tmp_path / "runs" / "a").mkdir(parents=True)
    (tmp_path / "runs" / "a" / "summary.json").write_text(bad)
    files = write_sweep_report(tmp_path / "runs", tmp_path / "out")
    assert files == ["sweep.md"]
    assert "Skipped `a`" in (tmp_path / "out" / "sweep.md").read_text()

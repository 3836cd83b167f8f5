"""A flume whose bed is flat to the wall (flat_length = length): still water's load on the wall against
hydrostatics, the Tanimoto comparison's still-water term, and a solitary wave (Goring's piston)
against its theory: crest height and celerity."""
import json
import math
import os

import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.output.probes import read_probes
from mps_petsc.tools.regular_wave import gauge_heights, harmonics, load
from mps_petsc.tools.solitary_wave import crest_speed, sech2_fit, theory

RHO, G = 1000.0, 9.81
DEPTH = 0.5

STILL = f"""
[case]
name = "flat_still"
[scene]
kind = "flume"
length = 2.0
depth = {DEPTH}
flat_length = 2.0
wall_height = 0.7
piston_height = 0.8
[particles]
l0 = 0.025
[wavemaker]
kind = "none"
[time]
dt = 0.002
end = 2.0
[output]
interval = 1.0
[probes]
wall_force = true
"""


def _run(tmp_path_factory, name, case, *flags, ranks=None):
    """Run a case (its TOML text, or a shipped case's path) into a fresh folder; the run's folder."""
    d = tmp_path_factory.mktemp(name)
    if not os.path.isfile(case):
        (d / "case.toml").write_text(case)
        case = d / "case.toml"
    r = mps_flume("run", case, "--out", d / "run", "--progress-every", "0", *flags, ranks=ranks)
    assert r.returncode == 0, r.stderr
    return d / "run"


@pytest.fixture(scope="module")
def still(tmp_path_factory):
    return _run(tmp_path_factory, "flat", STILL)


def test_flat_bed_to_the_wall_carries_the_hydrostatic_wall_load(still):
    """20 rows of still water on a flat bed against the wall: the force per metre is rho g h^2 / 2
    within 1 % (measured -0.1 %), the wall foot wet to the full depth."""
    d = read_probes(still / "probes.h5")
    t, fx = d["time"], d["force"]["Fx"]
    assert fx[t >= 1.0].mean() == pytest.approx(0.5 * RHO * G * DEPTH ** 2, rel=0.01)
    s = json.loads((still / "summary.json").read_text())
    assert s["flume"]["wall_foot"] == 0.0 and s["flume"]["swl"] == DEPTH
    # the point probe at the foot reads the corner's weighted mean (fluid above the foot and the floor):
    # the stabilized scheme's known bias, -3 % at 20 rows (docs/validation.md)
    assert d["pressure"]["bottom"][t >= 1.0].mean() == pytest.approx(RHO * G * DEPTH, rel=0.05)


SOLITARY_H, SOLITARY_DEPTH = 0.08, 0.4
SOLITARY = f"""
[case]
name = "solitary"
[scene]
kind = "flume"
length = 7.0
depth = {SOLITARY_DEPTH}
flat_length = 7.0
wall_height = 0.6
piston_height = 0.8
[particles]
l0 = 0.02
[wavemaker]
kind = "solitary"
height = {SOLITARY_H}
[time]
dt = 0.002
end = 4.6
[output]
interval = 1.0
[[probes.gauge]]
name = "g2"
x = 2.0
[[probes.gauge]]
name = "g4"
x = 4.0
"""


@pytest.fixture(scope="module")
def solitary(tmp_path_factory):
    return read_probes(_run(tmp_path_factory, "solitary", SOLITARY, ranks=2) / "probes.h5")


def test_sech2_fit_finds_a_solitary_waves_crest_width_and_speed():
    """The solitary-wave tool on synthetic records of Boussinesq's wave passing three gauges through
    3 mm of noise: crest within 2 %, width within 5 %, the line through the crest times within 1 % of c."""
    rng = np.random.default_rng(2)
    big, h = 0.08, 0.4
    c, kc = theory(big, h, G)
    t = np.arange(0.3, 4.6, 0.002)
    rows = []
    for x in (1.2, 1.6, 2.0):
        eta = big / np.cosh(kc * (t - 0.8 - x / c)) ** 2 + rng.normal(0.0, 0.003, t.size)
        a, t0, kappa = sech2_fit(t, eta)
        assert a == pytest.approx(big, rel=0.02) and kappa == pytest.approx(kc, rel=0.05)
        rows.append((f"g{x}", x, a, t0, kappa))
    assert crest_speed(rows) == pytest.approx(c, rel=0.01)


def test_solitary_wave_crest_shape_and_celerity(solitary):
    """H/h = 0.2 at 20 particles over the depth, at the first gauge (5 depths from the piston): the
    crest within 5 % of H (measured +1.6 %), the record's width kappa within 10 % of k c (-2.4 %),
    and the speed to the next gauge within 3 % of sqrt(g (h + H)) (+0.9 %). (Further on the crest
    decays: 0.067 m at 4 m; docs/validation.md.)"""
    t = solitary["time"]
    m = (t > 0.3) & (t < 4.6)
    a2, t2, kappa = sech2_fit(t[m], solitary["eta"]["g2"][m])
    a4, t4, _ = sech2_fit(t[m], solitary["eta"]["g4"][m])
    big = SOLITARY_H
    c, kc = theory(big, SOLITARY_DEPTH, G)
    assert a2 == pytest.approx(big, rel=0.05)
    assert kappa == pytest.approx(kc, rel=0.10)
    assert 2.0 / (t4 - t2) == pytest.approx(c, rel=0.03)


def test_harmonic_fit_recovers_a_wave_riding_on_a_drift():
    """The regular-wave tool's fit: first and second harmonics of a record over whole periods, with a
    mean and a linear set-up taken out, recovered to 1e-3 of H through 2 mm of noise."""
    rng = np.random.default_rng(1)
    T = 1.7
    t = np.arange(3.0, 3.0 + 4 * T, 0.004)
    w = 2 * math.pi / T
    eta = 0.01 + 0.002 * t + 0.03 * np.cos(w * t - 0.4) + 0.004 * np.sin(2 * w * t + 1.0)
    h1, h2 = harmonics(t, eta + rng.normal(0.0, 0.002, t.size), T)
    assert h1 == pytest.approx(0.06, abs=6e-4) and h2 == pytest.approx(0.008, abs=6e-4)


@pytest.fixture(scope="module")
def regular(tmp_path_factory):
    """The shipped cases/regular_waves.toml (kh = 0.6, Biesel H = 0.0898 m) on a shorter flume with a
    one-period ramp: three periods reach the probes three depths out before the reflection."""
    return load(_run(tmp_path_factory, "regular", os.path.join(CASES, "regular_waves.toml"),
                     "--set", "scene.length=10.5", "--set", "scene.flat_length=10.5",
                     "--set", "wavemaker.ramp=1.0", "--end-time", "9.8", ranks=2))


def test_regular_wave_height_is_biesels(regular):
    """kh = 0.6, 16 particles over the depth: the wave the piston makes, past its evanescent modes
    and before the wall's reflection (3 periods), is Biesel's height within 10 %, on the gauge two
    depths out and on the bed pressure (times cosh kh, linear theory) two and three depths out.
    (Measured 0.95, 1.01, 0.97. The gauge reads the top particle and the bed the water's weight; they
    part further out, the gauge 0.92 three depths out: docs/validation.md.)"""
    biesel, rows = gauge_heights(*regular)
    assert biesel == pytest.approx(0.0898, rel=1e-3)
    near = {r[0]: r for r in rows if r[0] in ("g080", "b080", "b120")}
    assert sorted(near) == ["b080", "b120", "g080"]
    for name, x, h1, h2, periods in near.values():
        assert periods >= 3, name
        assert h1 == pytest.approx(biesel, rel=0.10), name


@pytest.fixture(scope="module")
def kh1_consistent(tmp_path_factory):
    """kh = 1 (T = 1.454 s, stroke 0.06 m, Biesel H = 0.0589 m) on a 10 m flume with the consistent
    scheme: the wave reaches 7.5 depths for two periods before the wall's reflection returns."""
    return load(_run(tmp_path_factory, "kh1", os.path.join(CASES, "regular_waves.toml"),
                     "--set", "scene.length=10.0", "--set", "scene.flat_length=10.0",
                     "--set", "wavemaker.period=1.454", "--set", "wavemaker.stroke=0.06",
                     "--set", "mps.scheme=consistent", "--end-time", "10.0", ranks=2))


def test_consistent_scheme_carries_a_kh1_wave_a_wavelength(kh1_consistent):
    """The renormalised gradient's point: the bed pressure 7.5 depths out (5.5 depths, 0.9 wavelength,
    past the one two depths out) keeps the height within 10 % of Biesel's and of the height two depths
    out. Measured on 1 rank: 0.93-0.97 of Biesel and 0.92-1.00 of b080 (0.935 and 0.92 with one surface
    row, session 16); the stabilized scheme 0.84 and 0.82 (docs/validation.md, "A gradient exact on
    linear fields")."""
    biesel, rows = gauge_heights(*kh1_consistent)
    assert biesel == pytest.approx(0.0589, rel=2e-3)
    h = {r[0]: r[2] for r in rows if r[4] >= 2}
    assert h["b300"] == pytest.approx(biesel, rel=0.10)
    assert h["b300"] / h["b080"] > 0.90

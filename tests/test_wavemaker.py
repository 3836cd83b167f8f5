"""The piston wavemakers: exact prescribed motion (single stroke, regular, Goring's solitary), particles
conserved, water pushed ahead of it."""
import math
import os

import h5py
import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.output.probes import read_probes
from mps_petsc.case.errors import CaseError
from mps_petsc.case.load import load_case
from mps_petsc.scene.wavemaker import Piston, Regular, Solitary

S, T, L0 = 0.15, 1.0, 0.025


def test_displacement_and_velocity():
    p = Piston(4.0, 10.0)
    assert p.displacement(0.0) == 0.0 and p.displacement(5.0) == pytest.approx(4.0)
    assert p.displacement(10.0) == pytest.approx(0.0, abs=1e-12) and p.displacement(12.0) == 0.0
    t = np.linspace(0.01, 9.99, 50)
    h = 1e-6
    fd = (p.displacement(t + h) - p.displacement(t - h)) / (2 * h)
    np.testing.assert_allclose(p.velocity(t), fd, rtol=1e-6, atol=1e-9)
    assert p.peak_speed == pytest.approx(math.pi * 4.0 / 10.0)
    assert p.velocity(2.5) == pytest.approx(p.peak_speed)


def test_regular_motion_ramps_to_full_strokes_and_stays_ahead_of_rest():
    w = Regular(0.2, 2.0, 2.0)
    t = np.linspace(0.0, 20.0, 20001)
    x = w.displacement(t)
    assert x.min() >= -1e-15                       # never behind the rest position (no bed behind it)
    assert x[t > 4.0].max() == pytest.approx(0.2, rel=1e-6) and x[t > 4.0].min() == pytest.approx(0.0, abs=1e-9)
    assert x[t < 2.0].max() < 0.1                  # growing during the ramp
    h = 1e-6
    tt = np.linspace(0.01, 19.9, 300)
    fd = (w.displacement(tt + h) - w.displacement(tt - h)) / (2 * h)
    np.testing.assert_allclose(w.velocity(tt), fd, rtol=1e-5, atol=1e-8)


def test_goring_piston_displaces_the_solitary_wave_volume():
    """Goring (1978): the stroke S = 4 sqrt(H h / 3) times h is the wave's volume 2 H / k, the piston
    moves at c H / (h + H) as the crest leaves it, and dX/dt = c eta / (h + eta) along the path."""
    H, h, g = 0.08, 0.4, 9.81
    w = Solitary(H, h, g)
    k, c = math.sqrt(3 * H / (4 * h ** 3)), math.sqrt(g * (h + H))
    assert w.stroke * h == pytest.approx(2 * H / k, rel=1e-12)
    assert w.displacement(w.duration) == pytest.approx(w.stroke, rel=0.005)
    assert w.peak_speed == pytest.approx(c * H / (h + H), rel=1e-4)
    t = np.linspace(0.05, w.duration - 0.05, 40)
    x = w.displacement(t)
    eta = H / np.cosh(k * (c * (t - w.duration / 2) - (x - w.stroke / 2))) ** 2
    np.testing.assert_allclose(w.velocity(t), c * eta / (h + eta), rtol=1e-3)


def test_solitary_needs_a_flume_and_a_height_that_does_not_break(tmp_path):
    flume = tmp_path / "f.toml"
    flume.write_text('[case]\nname = "f"\n[scene]\nkind = "flume"\nlength = 6.0\ndepth = 0.4\n'
                     'flat_length = 6.0\nwall_height = 0.6\npiston_height = 0.8\n[particles]\nl0 = 0.02\n'
                     '[wavemaker]\nkind = "solitary"\nheight = 0.08\n[time]\ndt = 0.002\nend = 1.0\n')
    assert load_case(flume)["wavemaker"]["height"] == 0.08
    with pytest.raises(CaseError, match=r"wavemaker\.height"):
        load_case(flume, ["wavemaker.height=0.3"])
    tank = os.path.join(CASES, "hydrostatic.toml")
    with pytest.raises(CaseError, match=r"wavemaker\.kind: 'solitary' needs scene kind 'flume'"):
        load_case(tank, ["wavemaker.kind=solitary", "wavemaker.height=0.05"])


@pytest.fixture(scope="module")
def piston_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("piston")
    r = mps_flume("run", os.path.join(CASES, "hydrostatic.toml"), "--out", out, "--set", f"particles.l0={L0}",
                  "--set", "scene.depth=0.3", "--set", "wavemaker.kind=piston", "--set", f"wavemaker.stroke={S}",
                  "--set", f"wavemaker.period={T}", "--end-time", "0.8")
    assert r.returncode == 0, r.stderr
    return out


def test_piston_follows_X_and_particles_are_conserved(piston_run):
    p = Piston(S, T)
    with h5py.File(piston_run / "particles.h5") as f:
        snaps = [f["snapshots"][k] for k in sorted(f["snapshots"])]
        first = snaps[0]
        body = first["body"][:] == 1
        assert body.sum() > 0 and np.all(first["kind"][:][body] != 0)
        x0, gid0 = first["x"][:][body], first["gid"][:]
        for g in snaps[1:]:
            t = g.attrs["time"]
            assert np.array_equal(g["gid"][:], gid0)  # nothing lost, nothing added
            np.testing.assert_allclose(g["x"][:][body] - x0, p.displacement(t), atol=1e-12)
            np.testing.assert_allclose(g["u"][:][body], p.velocity(t), atol=1e-12)
            fluid = g["kind"][:] == 0
            # the piston face is at X(t): no water gets behind it
            assert g["x"][:][fluid].min() > p.displacement(t)


def test_piston_raises_the_long_wave_amplitude(piston_run):
    """Long-wave (shallow-water, linear) theory: the water at the piston face moves with it and the
    wave carries that volume flux away at c = sqrt(g h), so u_p h = c a and a = h X'max / c.
    h = 0.3 m, X'max = pi S / T = pi 0.15 / 1 = 0.471 m/s, c = sqrt(9.81 * 0.3) = 1.716 m/s:
    a = 0.3 * 0.471 / 1.716 = 0.0824 m (the nonlinear simple wave gives 0.088 m, so theory itself
    spans 7 %; kh = 1.37 at T = 1 s is not very long, and dispersion lowers a single hump). Held to
    25 %: a factor-2 error in the wave fails. The crest is measured from the level the centre gauge
    shows before the wave reaches it (the lattice settles by about l0/3 at the start).
    Timing: the crest leaves with the peak piston speed at T/4 = 0.25 s from X = S/2 = 0.075 m and
    crosses the 0.425 m to the centre at c: 0.25 + 0.425 / 1.716 = 0.50 s (at the simple wave's crest
    speed c + 3/2 u_p it would be 0.43 s); the wave reflected at x = 1 m is back only at about 0.87 s."""
    h, g = 0.3, 9.81
    a = h * (math.pi * S / T) / math.sqrt(g * h)
    assert a == pytest.approx(0.0824, abs=1e-4)
    d = read_probes(piston_run / "probes.h5")
    t, eta = d["time"], d["eta"]["centre"]
    before = eta[(t >= 0.04) & (t <= 0.1)].mean()    # the front, leaving at c, reaches x = 0.5 m at 0.29 s
    assert abs(before) < 0.5 * L0
    k = int(np.argmax(eta))
    assert abs((eta[k] - before) / a - 1) < 0.25, (eta[k], before, a)
    assert 0.42 < t[k] < 0.58, t[k]

"""The piston wavemaker: exact prescribed motion, particles conserved, water pushed ahead of it."""
import math
import os

import h5py
import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.output.hdf5 import read_probes
from mps_petsc.scene.wavemaker import Piston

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


def test_piston_raises_a_wave(piston_run):
    # shallow-water simple wave from the piston's peak speed: sqrt(g(h + eta)) = sqrt(gh) + u_p / 2
    u_p, h, g = math.pi * S / T, 0.3, 9.81
    crest = (math.sqrt(g * h) + u_p / 2) ** 2 / g - h  # 0.088 m; the 1 m tank reflects it early
    eta = read_probes(piston_run / "probes.h5")["eta"]["centre"]
    assert 0.5 * crest < eta.max() < 1.5 * crest

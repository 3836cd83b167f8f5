"""tools/noise: the particle-noise measures that docs/validation.md quotes, on fields whose answer is known."""
import numpy as np

from mps_petsc.output.snapshots import SnapshotWriter
from mps_petsc.particles import FLUID, WALL
from mps_petsc.tools import noise

L0 = 0.02


def test_noise_splits_the_box_mean_from_the_rest_and_counts_energy():
    """Four 0.1 m boxes of particles moving with their box's velocity plus +-d alternately: the
    coherent part is the box velocities' rms, the rest d, the total their root sum of squares; the
    kinetic energy is rho l0^2 / 2 sum |u|^2."""
    ix, iy = np.meshgrid(np.arange(8), np.arange(8), indexing="ij")
    x, y = (ix.ravel() + 0.5) * 0.025, (iy.ravel() + 0.5) * 0.025  # 0.2 m x 0.2 m: four boxes of 16
    box_u = np.where(x < 0.1, 0.03, -0.01) + np.where(y < 0.1, 0.0, 0.02)
    d = 0.005
    u = box_u + d * np.where((ix.ravel() + iy.ravel()) % 2 == 0, 1.0, -1.0)
    v = np.zeros_like(u)
    rms, coherent, rest, ke = noise.noise({"x": x, "y": y, "u": u, "v": v}, 0.1, 1000.0, L0)
    assert np.isclose(coherent, np.sqrt(np.mean(box_u ** 2)), rtol=1e-12)
    assert np.isclose(rest, d, rtol=1e-12)
    assert np.isclose(rms, np.hypot(coherent, rest), rtol=1e-12)
    assert np.isclose(ke, 0.5 * 1000.0 * L0 * L0 * np.sum(u * u), rtol=1e-12)


def test_counted_elevation_and_the_snapshot_reader(tmp_path):
    """Extra fluid particles in one x-bin raise its counted elevation by one l0^2 / bin each; walls
    do not count; the reader takes rho and l0 from the file and only the fluid."""
    ix, iy = np.meshgrid(np.arange(100), np.arange(10), indexing="ij")
    x, y = (ix.ravel() + 0.5) * L0, (iy.ravel() + 0.5) * L0        # 2 m of water, 0.2 m deep
    kind = np.full(x.size, FLUID, np.int8)
    extra_x = np.full(5, 1.25)                                       # five more in the bin 1.2-1.3 m
    wall_x = np.full(7, 0.55)                                        # and walls that must not count
    fields = lambda xs, ks: {"x": xs, "y": np.zeros(xs.size) + 0.1, "u": np.zeros(xs.size),
                             "v": np.zeros(xs.size), "kind": ks}
    case = {"physics": {"rho": 1000.0}}
    with SnapshotWriter(tmp_path / "particles.h5", tmp_path / "particles.xdmf", {"case": case, "l0": L0}) as w:
        w.write(0.0, 0, {**fields(x, kind), "y": y})
        xs = np.concatenate([x, extra_x, wall_x])
        ks = np.concatenate([kind, np.full(5, FLUID, np.int8), np.full(7, WALL, np.int8)])
        w.write(1.0, 10, fields(xs, ks))
    snaps, rho, l0 = noise.snapshots(str(tmp_path))
    assert (rho, l0) == (1000.0, L0) and [t for t, _ in snaps] == [0.0, 1.0]
    assert snaps[1][1]["x"].size == x.size + 5
    edges = np.arange(0.0, 2.0 + 1e-9, 0.1)
    still, _ = np.histogram(snaps[0][1]["x"], edges)
    eta = noise.counted_elevation(snaps[1][1], edges, l0, still)
    expected = np.zeros(edges.size - 1)
    expected[12] = 5 * L0 * L0 / 0.1
    np.testing.assert_allclose(eta, expected, atol=1e-15)

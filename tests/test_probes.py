"""measure/probes.py and measure/sensors.py on hand-made particle sets with answers worked out by hand.

The probes are read through `Probes.sample` on one process (MPI.COMM_SELF, no mpirun) in the 1 m
hydrostatic tank at l0 = 0.05 m (re_density = 4 l0 = 0.2 m, still water 0.5 m, bed at y = 0):
- pressure probe: the w-weighted mean pressure, w = re/r - 1, of the fluid and wall particles within re
  of the point (dummies do not count); 0 where no such particle is near;
- gauge: the top of the contiguous water column in the strip |x - x_g| < l0, as elevation above the
  still-water level; a droplet above a clear gap does not count;
- front: the largest fluid x plus l0/2;
- wall sensor (a probe with a diameter): the mean pressure of the wall particles over its face.
"""
import os

import numpy as np
import pytest
from mpi4py import MPI

from conftest import CASES
from mps_petsc.case.load import load_case
from mps_petsc.measure.probes import Probes
from mps_petsc.measure.sensors import sensor_sums
from mps_petsc.particles import DUMMY, FLUID, WALL, Particles
from mps_petsc.scene.build import make_scene

L0 = 0.05
RE = 4 * L0


def probes(pressure=(), gauge=(), front=False):
    case = load_case(os.path.join(CASES, "hydrostatic.toml"), [f"particles.l0={L0}"])
    assert case["mps"]["re_density"] == 4.0                      # the hand values below use re = 0.2 m
    case["probes"] = {"front": front, "gauge": list(gauge),
                      "pressure": [{"diameter": 0.0, **q} for q in pressure]}
    scene = make_scene(case)
    assert scene.still_water == 0.5 and scene.box[1] == 1.0
    return Probes(case, scene, MPI.COMM_SELF)


def sample(pr, pts):
    """pts: rows (x, y, p, kind)."""
    a = np.array(pts, float).reshape(-1, 4)
    parts = Particles({"x": a[:, 0], "y": a[:, 1], "p": a[:, 2], "kind": a[:, 3].astype(np.int8)})
    return pr.sample(parts)[:3]   # (pressure, eta, front); the wall force has its own tests


# ---------------------------------------------------------------- pressure probes

def test_pressure_probe_is_the_weighted_mean_of_fluid_and_wall_within_re():
    """Probe at (0.5, 0.1). Fluid 0.05 m away (w = 0.2/0.05 - 1 = 3, p = 1000), a wall particle 0.1 m
    away (w = 1, p = 3000), fluid 0.16 m away (w = 0.2/0.16 - 1 = 0.25, p = 5000):
    (3 * 1000 + 1 * 3000 + 0.25 * 5000) / (3 + 1 + 0.25) = 7250 / 4.25 = 1705.88 Pa.
    Not counted: a dummy 0.05 m away and fluid 0.25 m away (beyond re), both at 1 MPa."""
    pr = probes(pressure=[{"name": "p", "x": 0.5, "y": 0.1}])
    p, _, _ = sample(pr, [(0.55, 0.10, 1000.0, FLUID), (0.50, 0.00, 3000.0, WALL), (0.50, 0.26, 5000.0, FLUID),
                          (0.45, 0.10, 1e6, DUMMY), (0.75, 0.10, 1e6, FLUID)])
    assert p[0] == pytest.approx(7250.0 / 4.25, rel=1e-12)


def test_pressure_probe_reads_zero_where_empty():
    """Nothing within re of (0.9, 0.5); only a dummy within re of (0.1, 0.5): both read 0, not NaN."""
    pr = probes(pressure=[{"name": "empty", "x": 0.9, "y": 0.5}, {"name": "dummy", "x": 0.1, "y": 0.5}])
    p, _, _ = sample(pr, [(0.5, 0.5, 4000.0, FLUID), (0.15, 0.5, 4000.0, DUMMY)])
    assert p.tolist() == [0.0, 0.0]


def test_pressure_probe_in_a_linear_field_reads_the_field_at_its_point():
    """A square lattice of fluid at p = 5000 - 9810 y + 300 x; the probe at the centre of a lattice cell
    sees its neighbours in point-symmetric pairs of equal weight, so the weighted mean of a linear
    field is the field at the probe."""
    k = (np.arange(20) + 0.5) * L0
    x, y = [a.ravel() for a in np.meshgrid(k, k)]
    px, py = 10 * L0, 8 * L0               # a corner of four lattice points: their cell's centre
    pr = probes(pressure=[{"name": "mid", "x": px, "y": py}])
    p, _, _ = sample(pr, np.c_[x, y, 5000 - 9810 * y + 300 * x, np.full(x.size, FLUID)])
    assert p[0] == pytest.approx(5000 - 9810 * py + 300 * px, rel=1e-12)


# ---------------------------------------------------------------- gauges and front

def column(x, top_row):
    """Fluid at x on the lattice rows y = (k + 1/2) l0, k = 0..top_row: its surface is (top_row + 1) l0."""
    return [(x, (k + 0.5) * L0, 0.0, FLUID) for k in range(top_row + 1)]


def test_gauge_reads_the_top_of_the_water_column():
    """Two columns in the strip |x - 0.5| < l0 with top particles at y = 0.375: surface 0.4 m, so
    eta = 0.4 - 0.5 = -0.1 m. Not counted: a droplet 3 l0 above the top particle (2 l0 of clear gap),
    a taller column outside the strip (x = 0.5 + 1.2 l0) and a wall particle in the strip."""
    pr = probes(gauge=[{"name": "g", "x": 0.5}])
    pts = column(0.475, 7) + column(0.525, 7) + column(0.56, 11)
    pts += [(0.5, 0.375 + 3 * L0, 0.0, FLUID), (0.5, 0.45, 0.0, WALL)]
    _, eta, _ = sample(pr, pts)
    assert eta[0] == pytest.approx(-0.1, abs=1e-12)


def test_gauge_climbs_through_a_small_gap():
    """A particle 1.2 l0 above the top one (0.2 l0 of clear gap) is part of the water: surface at
    0.375 + 0.06 + l0/2 = 0.46 m, eta = -0.04 m."""
    pr = probes(gauge=[{"name": "g", "x": 0.5}])
    _, eta, _ = sample(pr, column(0.5, 7) + [(0.5, 0.375 + 1.2 * L0, 0.0, FLUID)])
    assert eta[0] == pytest.approx(-0.04, abs=1e-12)


def test_dry_gauge_reads_the_bed():
    """No water in the strip, or only a sheet 6 l0 above the dry bed: the surface is the bed (y = 0),
    eta = -0.5 m below the still-water level."""
    pr = probes(gauge=[{"name": "dry", "x": 0.2}, {"name": "sheet", "x": 0.8}])
    sheet = [(0.8, 0.3 + k * L0, 0.0, FLUID) for k in range(3)]
    _, eta, _ = sample(pr, column(0.5, 7) + sheet)
    np.testing.assert_allclose(eta, [-0.5, -0.5], rtol=0, atol=1e-12)


def test_front_is_the_last_fluid_particle_plus_half_a_spacing():
    pr = probes(front=True)
    pts = column(0.125, 3) + column(0.275, 1) + [(1.025, 0.1, 0.0, WALL), (1.075, 0.1, 0.0, DUMMY)]
    _, _, front = sample(pr, pts)
    assert front == pytest.approx(0.275 + 0.025, abs=1e-12)


# ---------------------------------------------------------------- wall sensors

def floor(p_of_x, p_second):
    """The floor's wall layer at y = -l0/2 (x = (i + 1/2) l0), a second wall layer at y = -3/2 l0 and a
    dummy layer under it, both at another pressure."""
    xs = (np.arange(20) + 0.5) * L0
    return ([(x, -0.5 * L0, p_of_x(x), WALL) for x in xs] + [(x, -1.5 * L0, p_second, WALL) for x in xs]
            + [(x, -2.5 * L0, p_second, DUMMY) for x in xs])


def test_horizontal_sensor_on_the_floor_reads_the_mean_over_its_face():
    """A 0.2 m sensor at (0.5, 0) on the floor, wall layer at p = 1000 + 2000 x + 1e5 (x - 0.5)^2: its
    face holds the wall particles at x = 0.425, 0.475, 0.525, 0.575 (|x - 0.5| <= 0.1), 0.075 and
    0.025 m either side of its centre: mean 2000 + 1e5 (0.075^2 + 0.025^2) / 2 = 2312.5 Pa (a face of
    twice the width would take 0.125 and 0.175 m too: 3312.5 Pa). The deeper wall layer (l0 further down)
    and the water above (9 MPa) do not count."""
    pts = floor(lambda x: 1000.0 + 2000.0 * x + 1e5 * (x - 0.5) ** 2, 9e6) + column(0.475, 5) + column(0.525, 5)
    pts = [(x, y, 9e6 if k == FLUID else p, k) for x, y, p, k in pts]
    a = np.array(pts)
    out = np.zeros((2, 1))
    sensor_sums(a[:, 0], a[:, 1], a[:, 2], a[:, 3].astype(np.int8), len(a), np.array([0.5]), np.array([0.0]),
                np.array([0.1]), np.array([False]), L0, out)
    assert out[1, 0] == 4 and out[0, 0] / out[1, 0] == pytest.approx(2312.5, rel=1e-12)
    # the same through the probes: the sensor lies on the floor, away from the side walls
    pr = probes(pressure=[{"name": "floor", "x": 0.5, "y": 0.0, "diameter": 0.2}])
    assert not pr.vertical[0]
    p, _, _ = sample(pr, pts)
    assert p[0] == pytest.approx(2312.5, rel=1e-12)


def test_sensor_on_a_dry_wall_reads_zero():
    """Water approaching the right wall (x = 1): one fluid particle at x = 0.81, 0.19 m from the point
    (1, 0.3), inside re of the point but 0.215 m from the wall layer at x = 1.025, so the wall is dry
    (its rows are p = 0). A point probe there already feels the water (its weighted mean takes the dry
    wall particles at 0 and that particle at 2000 Pa); the sensor of 90 mm reads the dry wall: 0. A
    sensor above the wall's top (no wall particle on its face) reads 0 too, not NaN."""
    pr = probes(pressure=[{"name": "point", "x": 1.0, "y": 0.3}, {"name": "face", "x": 1.0, "y": 0.3, "diameter": 0.09},
                          {"name": "above", "x": 1.0, "y": 0.8, "diameter": 0.09}])
    assert pr.vertical.tolist() == [True, True, True]
    wall = [(1.0 + 0.5 * L0, (k + 0.5) * L0, 0.0, WALL) for k in range(12)]
    p, _, _ = sample(pr, wall + [(0.81, 0.3, 2000.0, FLUID)])
    assert 0.0 < p[0] < 2000.0
    assert p[1:].tolist() == [0.0, 0.0]
    # once wet, the sensor reads its face: the wall particles at y = 0.275 and 0.325 (|y - 0.3| <= 0.045);
    # at p = 4000 + 1e5 (y - 0.3)^2 their mean is 4000 + 1e5 * 0.025^2 = 4062.5 Pa
    wet = [(x, y, 4000.0 + 1e5 * (y - 0.3) ** 2, k) for x, y, _, k in wall]
    p, _, _ = sample(pr, wet + [(0.81, 0.3, 2000.0, FLUID)])
    assert p[1] == pytest.approx(4062.5, rel=1e-12)

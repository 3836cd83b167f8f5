"""Validation runs at coarse resolution: the hydrostatic tank and the Martin & Moyce dam break."""
import json
import os

import h5py
import numpy as np
import pytest

from conftest import CASES, REFERENCE, mps_flume
from dam_break_reference import impact_mean_pressure, martin_moyce_arrival, surge_stagnation_pressure
from mps_petsc.output.probes import read_probes
from mps_petsc.post.validation import front_errors, hydrostatic_error, load_martin_moyce

RHO, G = 1000.0, 9.81


@pytest.fixture(scope="module")
def hydrostatic(tmp_path_factory):
    out = tmp_path_factory.mktemp("hydrostatic")
    r = mps_flume("run", os.path.join(CASES, "hydrostatic.toml"), "--out", out, "--overwrite",
                  "--set", "particles.l0=0.025", "--end-time", "1.5")
    assert r.returncode == 0, r.stderr
    return out


def test_hydrostatic_wall_load_and_bottom_pressure(hydrostatic):
    """20 rows of still water, after the start-up transient: the side wall's force and moment per
    metre (what a wall designer reads) against rho g h^2/2 and rho g h^3/6 (measured -0.6 % and +1.3 %;
    the pmin scheme's walls read +9.4 % and +14 % here), and the floor probe, the w-weighted mean of
    fluid and wall particles within 4 l0 of the floor point, against rho g h (measured -3.5 %; pmin
    -0.5 %, its over-reading wall rows making up for the probe's reach)."""
    d = read_probes(hydrostatic / "probes.h5")
    settled = d["time"] >= 0.5
    h = 0.5
    assert d["force"]["Fx"][settled].mean() == pytest.approx(RHO * G * h * h / 2, rel=0.03)
    assert d["force"]["moment"][settled].mean() == pytest.approx(RHO * G * h ** 3 / 6, rel=0.03)
    assert abs(hydrostatic_error(hydrostatic / "probes.h5", "bottom", RHO * G * h, after=0.5)) < 0.06
    # the free surface stays where it was (within 1.5 particle spacings: measured 1.2, pmin 0.7)
    assert np.abs(d["eta"]["centre"][settled]).max() < 1.5 * 0.025


def test_hydrostatic_stays_at_rest(hydrostatic):
    s = json.loads((hydrostatic / "summary.json").read_text())
    scale = np.sqrt(2 * G * 0.5)  # free-fall speed over the depth, 3.1 m/s
    assert s["max_speed"] < 0.15 * scale
    with h5py.File(hydrostatic / "particles.h5") as f:
        last = f["snapshots"][sorted(f["snapshots"])[-1]]
        fluid = last["kind"][:] == 0
        x, y, u, v = (last[k][:][fluid] for k in "xyuv")
    assert fluid.sum() == s["particles_by_kind"]["fluid"]
    assert x.min() > 0 and x.max() < 1.0 and y.min() > 0 and y.max() < 0.5 + 0.025
    assert np.sqrt(np.mean(u * u + v * v)) < 0.03 * scale


MARTIN_MOYCE = load_martin_moyce(os.path.join(REFERENCE, "martin_moyce_1952.csv"))


@pytest.fixture(scope="module")
def dam_break(tmp_path_factory):
    out = tmp_path_factory.mktemp("dam_break")
    r = mps_flume("run", os.path.join(CASES, "dam_break.toml"), "--out", out, "--overwrite",
                  "--set", f"particles.l0={0.146 / 10}", "--end-time", "0.4")
    assert r.returncode == 0, r.stderr
    return out


def test_dam_break_front_against_martin_moyce(dam_break):
    speed, err = front_errors(dam_break / "probes.h5", 0.146, MARTIN_MOYCE)
    assert abs(speed / 1.35 - 1) < 0.10
    assert err < 0.15
    d = read_probes(dam_break / "probes.h5")
    assert d["front"][0] == pytest.approx(0.146)  # starts at a


def test_dam_break_wall_pressure_after_impact(dam_break):
    d = read_probes(dam_break / "probes.h5")
    t, p, front = d["time"], d["pressure"]["wall"], d["front"]
    reach = 4.0 * 0.146 / 10  # the probe reads particles within re = 4 l0
    # the wall particles it reads are wet (solved) once water is within re of them: 2 re in all
    near = front >= 0.584 - 2 * reach
    assert near.any() and (front >= 0.584 - 1e-9).any()
    first = np.argmax(near)
    assert np.all(p[:first] == 0.0)  # a dry wall reads 0
    # the surge stops at the wall: its mean pressure over the first 0.1 s is the stagnation pressure
    # rho U^2 / 2 of the front (2.77 kPa) to within -40 % / +50 % (the tip's depth and the run-up jet
    # move it by a fraction; a factor 2 either way fails). Measured 2.27 kPa at a/10.
    hit, mean = impact_mean_pressure(d)
    assert abs(hit - martin_moyce_arrival()) < 0.025
    assert 0.6 < mean / surge_stagnation_pressure() < 1.5, mean

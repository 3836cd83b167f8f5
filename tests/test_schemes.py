"""Named schemes: what they fill in, and the still-tank figures the stabilized scheme is for."""
import os

import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.case.errors import CaseError
from mps_petsc.case.load import load_case
from mps_petsc.output.probes import read_probes

STILL = """
[case]
name = "still"
[scene]
kind = "tank"
width = 0.36
depth = 0.48
wall_height = 0.6
[particles]
l0 = 0.024
[time]
dt = 0.002
end = 6.0
[output]
interval = 3.0
[[probes.pressure]]
name = "bottom"
x = 0.18
y = 0.0
"""


def write(tmp_path, text, name="case.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_scheme_fills_only_what_the_case_leaves_open(tmp_path):
    path = write(tmp_path, STILL + '[mps]\nscheme = "seed"\n')
    case = load_case(path)
    assert case["mps"]["gradient"] == "seed" and case["collision"]["wall_distance"] == 0.8
    case = load_case(path, ["mps.gradient=pmin"])
    assert case["mps"]["gradient"] == "pmin"          # the explicit key wins
    st = load_case(path, ["mps.scheme=stabilized"])
    assert st["mps"]["dummy_pressure"] and st["mps"]["relaxation"] == 0.2 and st["collision"]["wall_distance"] == 0.5


def test_a_surface_rule_of_the_case_replaces_the_schemes_whole(tmp_path):
    path = write(tmp_path, STILL + '[mps]\nscheme = "consistent"\n')
    case = load_case(path)
    assert case["mps"]["surface_radius"] == 2.1 and case["mps"]["beta"] == 0.95
    case = load_case(path, ["mps.surface_scan=1.0"])       # the scan rule alone, not at 2.1 l0
    assert case["mps"]["surface_scan"] == 1.0 and case["mps"]["surface_radius"] == 0.0
    assert case["mps"]["beta"] == 0.97 and case["mps"]["gradient"] == "corrected"
    case = load_case(path, ["mps.beta=0.9"])                # beta alone tunes the scheme's rule
    assert case["mps"]["beta"] == 0.9 and case["mps"]["surface_radius"] == 2.1
    case = load_case(path, ["mps.re_density=2.0", "mps.re_laplacian=2.0"])
    assert case["mps"]["surface_radius"] == 2.0            # within the neighbour search's radius
    assert load_case(path, ["mps.re_density=2.0"])["mps"]["surface_radius"] == 2.1   # re_laplacian 4


def test_unknown_scheme_is_one_line(tmp_path):
    with pytest.raises(CaseError, match=r"mps\.scheme: must be one of"):
        load_case(write(tmp_path, STILL + '[mps]\nscheme = "fancy"\n'))


@pytest.fixture(scope="module")
def still_tank(tmp_path_factory):
    out = {}
    for scheme in ("consistent", "stabilized", "pmin"):
        d = tmp_path_factory.mktemp(scheme)
        case = write(d, STILL)
        r = mps_flume("run", case, "--out", d / "run", "--set", f"mps.scheme={scheme}", "--progress-every", "0")
        assert r.returncode == 0, r.stderr
        probes = read_probes(os.path.join(d, "run", "probes.h5"))
        out[scheme] = probes["pressure"]["bottom"][probes["time"] >= 5.0]
    return out


@pytest.mark.parametrize("scheme", ["consistent", "stabilized"])
def test_still_tank_pressure_is_steady(still_tank, scheme):
    """Step-to-step scatter of the bottom probe after 5 s (measured 0.5 % with stabilized, 2.2 % with
    consistent; pmin: 10-17 %, spikes to 0.57 rho g h), never below half of rho g h."""
    p, rgh = still_tank[scheme], 1000.0 * 9.81 * 0.48
    assert np.std(np.diff(p)) / np.sqrt(2) / p.mean() < 0.05
    assert p.min() > 0.5 * rgh
    # the floor probe's own bias (measured -3.3 % stabilized, -2.7 % consistent at 20 rows; docs/validation.md)
    assert p.mean() == pytest.approx(rgh, rel=0.05)


def test_dummy_walls_are_quieter_than_pmin(still_tank):
    # stabilized against pmin: the dummies' pressure is the difference. (consistent's one surface row
    # scatters 2.2 % a step, measured, against 0.4 % with the 4 l0 rule and 10 % with pmin; it is held
    # to the 5 % target of test_still_tank_pressure_is_steady)
    scatter = {k: np.std(np.diff(p)) / p.mean() for k, p in still_tank.items()}
    assert scatter["stabilized"] < 0.2 * scatter["pmin"]


def test_consistent_walls_carry_no_load_above_the_water(tmp_path):
    """A tank 4 rows deep (the schema's least): within re = 4 l0 of the water every wall particle up
    to 3 rows above it was solved, smoothed up from the wet wall below, and read 1-1.5 rho g l0: the
    wall force 22-25 % over rho g h^2 / 2. The consistent scheme wets a wall only alongside and under
    the water (mps.wall_wet_radius): measured +5.5 %, against +40.9 % with the same scheme and
    walls wet within re."""
    tank = os.path.join(CASES, "hydrostatic.toml")
    ratios = {}
    for wet in (1.2, 0.0):
        d = tmp_path / f"wet{wet}"
        r = mps_flume("run", tank, "--out", d, "--set", "particles.l0=0.125", "--set", "time.dt=0.01",
                      "--set", "mps.scheme=consistent", "--set", f"mps.wall_wet_radius={wet}", "--end-time", "5",
                      "--progress-every", "0")
        assert r.returncode == 0, r.stderr
        probes = read_probes(os.path.join(d, "probes.h5"))
        ratios[wet] = probes["force"]["Fx"][probes["time"] >= 1.0].mean() / (1000 * 9.81 * 0.5**2 / 2)
    assert abs(ratios[1.2] - 1) < 0.10
    assert ratios[0.0] - 1 > 0.15

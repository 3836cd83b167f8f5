"""Water thrown over the walls leaves the run and is counted; water that leaves any other way stops it.

The Martin & Moyce dam break (walls 4a high) at a/12: the surge runs up the far wall past 1 m and
the overturning jet throws one particle out over the back wall at 0.58 s (measured). Before, that
particle stopped the run with exit 3 (the shipped case at a/20 stopped so at 0.586 s)."""
import json
import os
import shutil

import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.mps.health import health, is_spilled
from mps_petsc.output.probes import read_probes
from mps_petsc.particles import DUMMY, FLUID

# the splash measured is the stabilized scheme's (consistent's throws none by 0.7 s at a/12): pinned,
# so that another default does not leave the spill untested
DAM = [os.path.join(CASES, "dam_break.toml"), "--set", "particles.l0=0.0122", "--set", "output.interval=0.1",
       "--set", "mps.scheme=stabilized"]
END = 0.7


def summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def run(d, *args, ranks=None):
    r = mps_flume("run", *DAM, "--out", d, *args, ranks=ranks, timeout=300)
    assert "Traceback" not in r.stderr, r.stderr
    return r


def test_a_particle_over_the_walls_is_spilled_one_through_a_wall_stops():
    # the domain [0, 1] x [0, 20] with walls 1 high: beyond a side above the top went over a wall
    assert is_spilled(-0.1, 1.2, 0.0, 1.0, 20.0, 1.0, 1.0) and is_spilled(1.1, 1.0, 0.0, 1.0, 20.0, 1.0, 1.0)
    assert not is_spilled(-0.1, 0.9, 0.0, 1.0, 20.0, 1.0, 1.0)      # below the top: through the wall
    assert not is_spilled(0.5, 21.0, 0.0, 1.0, 20.0, 1.0, 1.0)      # far above: a blow-up
    assert is_spilled(1.1, 0.6, 0.0, 1.0, 20.0, 1.0, 0.5)           # each side has its own top
    assert not is_spilled(-0.1, 0.6, 0.0, 1.0, 20.0, 1.0, 0.5)
    x, y = np.array([-0.1, 1.1, 0.5, 0.5]), np.array([1.2, 0.5, 0.5, 1.5])
    kind = np.array([FLUID, FLUID, FLUID, DUMMY], np.int8)
    zero = np.zeros(4)
    out, where = np.zeros(6), np.zeros(3, np.int64)
    health(x, y, zero, zero, zero, kind, 4, x, y, 0.0, 1.0, 0.0, 20.0, 1.0, 1.0, 1e-3, 0.1, out, where)
    assert out[5] == 1.0                       # particle 0 spilled
    assert out[2] == 1.0 and where[2] == 1     # particle 1 went through the wall at 0.5: an error
    health(x[[0, 2]], y[[0, 2]], zero, zero, zero, kind[[0, 2]], 2, x, y, 0.0, 1.0, 0.0, 20.0, 1.0, 1.0, 1e-3, 0.1,
           out, where)
    assert out[5] == 1.0 and out[2] == 0.0 and where[2] == -1


@pytest.fixture(scope="module")
def spilled(tmp_path_factory):
    out = {}
    for ranks in (1, 2):
        d = tmp_path_factory.mktemp(f"spill{ranks}")
        r = run(d, "--end-time", END, ranks=ranks)
        assert r.returncode == 0, r.stderr
        out[ranks] = d
    return out


@pytest.mark.parametrize("ranks", [1, 2])
def test_the_run_goes_on_and_counts_what_it_lost(spilled, ranks):
    s = summary(spilled[ranks])
    assert s["status"] == "ok" and s["end_time"] == pytest.approx(END)
    lost = s["spilled"]
    assert lost["count"] >= 1 and 0.5 < lost["first_t"] < END
    assert lost["share"] < 0.01                                  # a splash, not the water
    assert lost["volume_m2_per_m"] == pytest.approx(lost["count"] * 0.0122**2)
    start, end = s["owned_per_rank"]["start"], s["owned_per_rank"]["end"]
    assert sum(start["fluid"]) - sum(end["fluid"]) == lost["count"]     # to the particle
    assert sum(end["wall"]) == sum(start["wall"]) and sum(end["dummy"]) == sum(start["dummy"])


def test_two_ranks_spill_what_one_does(spilled):
    a, b = summary(spilled[1])["spilled"], summary(spilled[2])["spilled"]
    assert a["count"] == b["count"] and a["first_t"] == pytest.approx(b["first_t"], abs=1e-9)


def test_a_restart_after_the_spill_repeats_the_run(spilled, tmp_path):
    """A checkpoint at 0.6 s (after the first spill) carries the count; the restart repeats the run bit for bit."""
    d = tmp_path / "r"
    assert run(d, "--end-time", 0.6).returncode == 0
    assert summary(d)["spilled"]["count"] >= 1
    r = run(d, "--end-time", END, "--restart")
    assert r.returncode == 0, r.stderr
    assert summary(d)["spilled"] == summary(spilled[1])["spilled"]
    a, b = read_probes(os.path.join(spilled[1], "probes.h5")), read_probes(os.path.join(d, "probes.h5"))
    assert np.array_equal(a["time"], b["time"])
    for k in a["pressure"]:
        assert np.array_equal(a["pressure"][k], b["pressure"][k]), k

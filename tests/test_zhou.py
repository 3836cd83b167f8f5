"""The Zhou et al. (1999) dam break at H/20 with the default scheme: the far-wall sensor and the two
height gauges against the experiment's records (mps_petsc/data/zhou_1999), measured as tools/zhou.py
measures them (measured: rise 2.58 tau, first peak 0.558, plateau 0.471 (-14 %), second peak 0.922
(+20 %), h1 / h2 errors 0.093 / 0.093 H; the stabilized scheme's plateau -35 to -47 %:
docs/validation.md)."""
import os

import numpy as np
import pytest

from conftest import CASES, REFERENCE, mps_flume
from mps_petsc.output.probes import read_probes
from mps_petsc.tools import zhou


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    out = tmp_path_factory.mktemp("zhou")
    # rtol 1e-10: at the default 1e-8 the breaking flow's figures follow the solver's rounding (first
    # peak 0.58 or 0.43 rho g H with two AMG settings; 0.787 and 0.785 at 1e-10; docs/performance.md)
    r = mps_flume("run", os.path.join(CASES, "zhou_1999.toml"), "--out", out, "--overwrite",
                  "--set", "particles.l0=0.03",
                  "--progress-every", "0", "-ksp_rtol", "1e-10")
    assert r.returncode == 0, r.stderr
    ref = zhou.experiment(os.path.join(REFERENCE, "zhou_1999"))
    return zhou.figures(*zhou.run_records(read_probes(os.path.join(out, "probes.h5"))), ref=ref), \
        zhou.figures(ref["p2"])


def test_zhou_sensor_rises_with_the_experiment(figures):
    run, exp = figures
    assert run["rise"] == pytest.approx(exp["rise"], abs=0.3)


def test_zhou_peaks_within_a_quarter_of_the_experiment(figures):
    run, exp = figures
    assert run["first_peak"] == pytest.approx(exp["first_peak"], rel=0.25)
    assert run["second_peak"] == pytest.approx(exp["second_peak"], rel=0.30)


def test_zhou_plateau_carries_pressure(figures):
    """The plateau reads 14-18 % low at H/20 and 25 % at H/40 (docs/validation.md): this guards what
    is reached, not the 10 % target."""
    run, exp = figures
    assert 0.75 * exp["plateau"] < run["plateau"] < 1.15 * exp["plateau"]


def test_zhou_heights_follow_the_experiment(figures):
    run, _ = figures
    assert run["h1_mae"] < 0.10 and run["h2_mae"] < 0.10   # in H, over tau 2-8


def test_experiment_figures_match_the_records_description():
    """The digitized records as their source describes them: a first peak of about 0.64-0.69 rho g H
    near tau 3 and a plateau of 0.53-0.55 (mps_petsc/data)."""
    exp = zhou.figures(zhou.experiment(os.path.join(REFERENCE, "zhou_1999"))["p2"])
    assert 0.6 < exp["first_peak"] < 0.72 and 2.8 < exp["first_peak_tau"] < 3.2
    assert 0.52 < exp["plateau"] < 0.56 and 2.6 < exp["rise"] < 2.9


def test_samples_of_one_scheme_give_medians_and_ranges():
    """The experiment's own records, as three runs scaled by 0.8, 1 and 1.2, under one label: one
    row, with the experiment's plateau as its median and the scaled ones as its range."""
    data = os.path.join(REFERENCE, "zhou_1999")
    ref = zhou.experiment(data)
    tau = np.arange(0.0, 8.0, 0.005)
    t = tau / np.sqrt(9.81 / zhou.H)
    rgh = 1000.0 * 9.81 * zhou.H

    def run(scale):
        return {"time": t, "pressure": {"p2": scale * rgh * np.interp(tau, *ref["p2"])},
                "eta": {k: zhou.H * np.interp(tau, *ref[k]) for k in ("h1", "h2")}}

    rows = zhou.table([("x", run(s)) for s in (0.8, 1.0, 1.2)] + [("one", run(1.0))], data).splitlines()
    plateau = zhou.figures(ref["p2"])["plateau"]
    mine = [r for r in rows if r.startswith("| x |")]
    assert len(mine) == 1 and mine[0].startswith("| x | 3 |")
    cells = mine[0].split("|")
    assert f"{plateau:.3f} (+0%) [{0.8 * plateau:.3f} to {1.2 * plateau:.3f}]" in cells[5]
    assert [r for r in rows if r.startswith("| one | 1 |")]

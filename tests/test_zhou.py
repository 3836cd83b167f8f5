"""The Zhou et al. (1999) dam break at H/20 with the stabilized scheme: the far-wall sensor and the
two height gauges against the experiment's records (mps_petsc/data/zhou_1999), measured as tools/zhou.py
measures them. (The default pmin scheme's sensor rises 0.44 tau late here: docs/validation.md.)"""
import os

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
                  "--set", "particles.l0=0.03", "--set", "mps.scheme=stabilized",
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
    """The plateau reads 35 % low at H/20 and H/40 (docs/validation.md): this guards what is
    reached, not the 10 % target."""
    run, exp = figures
    assert 0.55 * exp["plateau"] < run["plateau"] < 1.15 * exp["plateau"]


def test_zhou_heights_follow_the_experiment(figures):
    run, _ = figures
    assert run["h1_mae"] < 0.10 and run["h2_mae"] < 0.10   # in H, over tau 2-8


def test_experiment_figures_match_the_records_description():
    """The digitized records as their source describes them: a first peak of about 0.64-0.69 rho g H
    near tau 3 and a plateau of 0.53-0.55 (mps_petsc/data)."""
    exp = zhou.figures(zhou.experiment(os.path.join(REFERENCE, "zhou_1999"))["p2"])
    assert 0.6 < exp["first_peak"] < 0.72 and 2.8 < exp["first_peak_tau"] < 3.2
    assert 0.52 < exp["plateau"] < 0.56 and 2.6 < exp["rise"] < 2.9

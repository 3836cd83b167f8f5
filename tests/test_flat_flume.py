"""A flume whose bed is flat to the wall (flat_length = length): still water's load on the wall against
hydrostatics, the Tanimoto comparison's still-water term, and a solitary wave (Goring's piston)
against its theory: crest height and celerity."""
import json
import math

import numpy as np
import pytest

from conftest import mps_flume
from mps_petsc.output.probes import read_probes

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


@pytest.fixture(scope="module")
def still(tmp_path_factory):
    d = tmp_path_factory.mktemp("flat")
    (d / "case.toml").write_text(STILL)
    r = mps_flume("run", d / "case.toml", "--out", d / "run", "--progress-every", "0")
    assert r.returncode == 0, r.stderr
    return d / "run"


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
    d = tmp_path_factory.mktemp("solitary")
    (d / "case.toml").write_text(SOLITARY)
    r = mps_flume("run", d / "case.toml", "--out", d / "run", "--progress-every", "0", ranks=2)
    assert r.returncode == 0, r.stderr
    return read_probes(d / "run" / "probes.h5")


def _sech2_fit(t, eta):
    """Least-squares fit of a gauge record to A sech^2(kappa (t - t0)) + b (a solitary wave passing a
    gauge): A and b linear, kappa and t0 on a grid. The fit takes the shape's whole width, not the
    noisiest sample. Returns (A, t0, kappa)."""
    smooth = np.convolve(eta, np.ones(25) / 25, mode="same")
    peak = t[int(np.argmax(smooth))]
    best = None
    for t0 in np.arange(peak - 0.3, peak + 0.3, 0.005):
        for kappa in np.linspace(0.5, 5.0, 91):
            m = np.c_[1.0 / np.cosh(kappa * (t - t0)) ** 2, np.ones_like(t)]
            coef = np.linalg.lstsq(m, eta, rcond=None)[0]
            r = float(np.sum((m @ coef - eta) ** 2))
            if best is None or r < best[0]:
                best = (r, coef[0], t0, kappa)
    return best[1:]


def test_solitary_wave_crest_shape_and_celerity(solitary):
    """H/h = 0.2 at 20 particles over the depth, at the first gauge (5 depths from the piston): the
    crest within 5 % of H (measured +1.6 %), the record's width kappa within 10 % of k c (-2.4 %),
    and the speed to the next gauge within 3 % of sqrt(g (h + H)) (+0.9 %). (Further on the crest
    decays: 0.067 m at 4 m; docs/validation.md.)"""
    t = solitary["time"]
    m = (t > 0.3) & (t < 4.6)
    a2, t2, kappa = _sech2_fit(t[m], solitary["eta"]["g2"][m])
    a4, t4, _ = _sech2_fit(t[m], solitary["eta"]["g4"][m])
    h, big = SOLITARY_DEPTH, SOLITARY_H
    c = math.sqrt(G * (h + big))
    assert a2 == pytest.approx(big, rel=0.05)
    assert kappa == pytest.approx(math.sqrt(3 * big / (4 * h ** 3)) * c, rel=0.10)
    assert 2.0 / (t4 - t2) == pytest.approx(c, rel=0.03)

"""The buffered wall (post/buffer.py, `mps-flume buffer`): the single-degree-of-freedom face on its pads
against closed forms, the pad stiffness against hand numbers, and the command on a still tank, whose
static load must pass through the pads whole."""
import json
import math

import numpy as np
import pytest

from conftest import mps_flume
from mps_petsc.post import buffer

T_N = 0.01   # s, natural period of the tests' face


def test_step_load_doubles_without_damping_and_overshoots_by_the_damped_formula():
    t = np.linspace(0.0, 5 * T_N, 5001)
    f = np.ones_like(t)          # a step at t = 0 (the face at rest, the load on from the first sample)
    assert buffer.response(t, f, T_N, 0.0)[0].max() == pytest.approx(2.0, rel=1e-6)
    zeta = 0.1
    overshoot = 1 + math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))
    transmitted, spring = buffer.response(t, f, T_N, zeta)
    assert spring.max() == pytest.approx(overshoot, rel=1e-4)
    assert transmitted[-1] == pytest.approx(1.0, rel=0.05)      # settles to the static load


def half_sine_peak(td):
    """Closed form (undamped): the largest k x over the forced and the free phase of a half-sine
    pulse of duration td, per unit peak load."""
    w, wf = 2 * math.pi / T_N, math.pi / td
    r = wf / w
    s = np.linspace(0.0, td, 200001)
    forced = (np.sin(wf * s) - r * np.sin(w * s)) / (1 - r * r)
    x_end = (math.sin(wf * td) - r * math.sin(w * td)) / (1 - r * r)
    v_end = (wf * math.cos(wf * td) - r * w * math.cos(w * td)) / (1 - r * r)
    return max(forced.max(), math.hypot(x_end, v_end / w))


@pytest.mark.parametrize("ratio", [0.125, 0.3, 0.75, 1.25, 2.0, 4.0])
def test_half_sine_pulse_amplification_matches_the_closed_form(ratio):
    """Dynamic amplification of a half-sine pulse against its length over the natural period: the
    buffer's whole point (a pulse short against T_n passes at a fraction of its peak)."""
    td = ratio * T_N
    t = np.linspace(0.0, td + 3 * T_N, int((td + 3 * T_N) / (T_N / 400)) + 1)
    f = np.where(t <= td, np.sin(math.pi * np.minimum(t, td) / td), 0.0)
    got = buffer.response(t, f, T_N, 0.0)[0].max()
    assert got == pytest.approx(half_sine_peak(td), rel=0.01)
    if ratio <= 0.125:
        # a short pulse acts as its impulse 2 F td / pi: k x_max = 4 td / T_n of its peak
        assert got == pytest.approx(4 * ratio, rel=0.03)


def test_response_is_exact_for_a_piecewise_linear_load_whatever_the_step():
    """A triangle sampled at its corners only (steps of T_n / 2) gives the same answer at those
    times as the same triangle sampled 100 times finer."""
    coarse = np.arange(0.0, 6 * T_N + 1e-12, T_N / 2)
    fine = np.linspace(0.0, 6 * T_N, 12 * 100 + 1)

    def tri(t):
        return np.interp(t, [0.0, T_N / 2, T_N, 6 * T_N], [0.0, 1.0, 0.0, 0.0])

    a, _ = buffer.response(coarse, tri(coarse), T_N, 0.05)
    b, _ = buffer.response(fine, tri(fine), T_N, 0.05)
    np.testing.assert_allclose(a, b[::100], rtol=1e-9, atol=1e-12)


def test_pad_stiffness_against_hand_numbers():
    # Gent (1958) at 60 Shore A: 0.0981 (56 + 457.4) / (0.137505 x 101.6) MPa
    assert buffer.young_modulus(60.0) == pytest.approx(0.0981e6 * 513.4016 / (0.137505 * 101.6), rel=1e-9)
    # a 10 mm pad, 0.2 m square: shape factor 5, E_c = E (1 + 2 x 0.6 x 25) = 31 E, in series with 2 GPa
    e = buffer.young_modulus(60.0)
    ec = 1 / (1 / (31 * e) + 1 / 2e9)
    assert buffer.pad_stiffness(0.01, 0.2, 60.0, 0.1) == pytest.approx(ec * 0.1 / 0.01, rel=1e-9)
    # a very thin pad is as stiff as the rubber's bulk allows
    assert buffer.pad_stiffness(1e-5, 0.2, 60.0, 1.0) == pytest.approx(2e9 / 1e-5, rel=0.01)


def test_standing_load_is_the_seeds_split_not_the_impulsive_peak():
    """A 20 ms pulse of 10 kN/m at the impact, then a standing load of 1 kN/m: with the impact time
    the table's standing load is the split's (the report's wall-force table uses the same), not the
    pulse, and the 2 mm pad (T_n 0.7 ms, the pulse long against it) passes both whole."""
    t = np.arange(0.0, 4.0, 0.001)
    f = np.where((t >= 1.0) & (t < 1.02), 10e3, 0.0) + np.where(t >= 1.6, 1e3, 0.0)
    row = buffer.buffer_table(t, f, [0.002], impact=1.0)[0]
    assert row["standing_applied"] == pytest.approx(1e3, rel=1e-9)
    assert row["standing_transmitted"] == pytest.approx(1e3, rel=0.02)
    assert row["impulsive_transmitted"] == pytest.approx(10e3, rel=0.1)
    assert row["stage2_max_applied"] > 1e3        # the stage-2 maximum does hold the pulse's share


STILL = """
[case]
name = "still"
[scene]
kind = "tank"
width = 0.4
depth = 0.3
wall_height = 0.4
[particles]
l0 = 0.03
[time]
dt = 0.002
end = 1.5
[output]
interval = 0.5
[probes]
wall_force = true
"""


def test_buffer_command_passes_a_static_load_whole(tmp_path):
    case = tmp_path / "still.toml"
    case.write_text(STILL)
    r = mps_flume("run", case, "--out", tmp_path / "run", "--progress-every", "0")
    assert r.returncode == 0, r.stderr
    r = mps_flume("buffer", tmp_path / "run", "--pad-thickness", "0.002", "0.01")
    assert r.returncode == 0, r.stderr
    table = json.loads((tmp_path / "run" / "buffer" / "buffer.json").read_text())
    assert [row["thickness_m"] for row in table["rows"]] == [0.002, 0.01]
    for row in table["rows"]:
        # the still water's force settles: what reaches the frame is the same stage-2 load
        assert row["stage2_max_transmitted"] == pytest.approx(row["stage2_max_applied"], rel=0.01)
    lines = (tmp_path / "run" / "buffer" / "buffer.csv").read_text().splitlines()
    assert lines[0].startswith("time_s,applied_N_per_m,transmitted_2mm")
    (tmp_path / "file").write_text("x")
    r = mps_flume("buffer", tmp_path / "run", "--out", tmp_path / "file")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--out" in r.stderr, r.stderr


def test_buffer_command_refuses_a_run_without_wall_force(tmp_path):
    case = tmp_path / "still.toml"
    case.write_text(STILL.replace("wall_force = true", "wall_force = false").replace("end = 1.5", "end = 0.02"))
    assert mps_flume("run", case, "--out", tmp_path / "run", "--progress-every", "0").returncode == 0
    r = mps_flume("buffer", tmp_path / "run")
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "probes.wall_force" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "run" / "buffer").exists()
    r = mps_flume("buffer", tmp_path / "run", "--hardness", "95")
    assert r.returncode == 2 and "--hardness" in r.stderr
    (tmp_path / "run" / "probes.h5").write_bytes(b"not hdf5")
    r = mps_flume("buffer", tmp_path / "run")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "probes.h5: cannot be read" in r.stderr, r.stderr

"""Design formulas against the hand values of the project's reference notes (rho = 1000, g = 9.81)."""
import math

import numpy as np
import pytest

from mps_petsc.post import formulas as F

RHO, G = 1000.0, 9.81


def digits(value, given, places):
    """value matches `given` to the decimal places quoted (half a unit of the last place)."""
    return abs(value - given) <= 0.5 * 10.0 ** -places + 1e-12


# --- Tanimoto, Tsuruya & Nakano (1984): excess pressure p1 = 2.2 rho g a_I uniform below the still-water
# line, falling linearly to 0 at the run-up eta* = 3 a_I above it, 0 higher up ---

def test_tanimoto_hand_values():
    # a_I = 0.1 m, h = 1 m, fresh water: p1 = 2.2 * 1000 * 9.81 * 0.1 = 2158.2 Pa; eta* = 0.3 m;
    # halfway up (z = 0.15 m) p1 / 2 = 1079.1 Pa; force per metre = p1 h (rectangle below SWL)
    # + p1 eta* / 2 (triangle above) = 2158.2 * (1 + 0.15) = 2481.93 N/m
    a, h = 0.1, 1.0
    p = F.tanimoto_profile([-1.0, -0.5, 0.0, 0.15, 0.3, 0.31, 2.0], a, RHO, G)
    assert digits(p[2], 2158.2, 1)                   # p1 = 2.2 rho g a_I
    assert np.all(p[:3] == p[2])                      # uniform below SWL
    assert digits(p[3], 1079.1, 1)                    # half of p1 halfway up to eta*
    assert np.allclose(p[4:], 0, rtol=0, atol=1e-9)   # 0 at and above eta* = 0.30 m (3 * 0.1 rounds up)
    assert digits(F.tanimoto_runup(a), 0.30, 2)
    assert digits(F.tanimoto_force(a, h, RHO, G), 2481.9, 1)


def test_tanimoto_hand_values_sea_water():
    # a_I = 0.5 m in h = 4 m of sea water (rho = 1025): p1 = 2.2 * 1025 * 9.81 * 0.5 = 11060.775 Pa;
    # eta* = 1.5 m; at z = 0.9 m, p1 (1 - 0.9 / 1.5) = 0.4 p1 = 4424.31 Pa; at z = 1.2 m, 0.2 p1 = 2212.155 Pa;
    # force = p1 (4 + 1.5 / 2) = 4.75 p1 = 52538.68125 N/m
    p = F.tanimoto_profile([-4.0, -0.01, 0.0, 0.9, 1.2, 1.5, 1.6], 0.5, 1025.0, 9.81)
    np.testing.assert_allclose(p, [11060.775, 11060.775, 11060.775, 4424.31, 2212.155, 0.0, 0.0],
                               rtol=1e-12, atol=1e-9)
    assert F.tanimoto_runup(0.5) == pytest.approx(1.5, rel=1e-15)
    assert F.tanimoto_force(0.5, 4.0, 1025.0, 9.81) == pytest.approx(52538.68125, rel=1e-12)
    assert F.tanimoto_profile(0.3, 0.0).tolist() == 0.0                       # no wave, no excess


@pytest.mark.parametrize("a, h", [(0.1, 1.0), (0.3, 0.0), (0.05, 2.5)])
def test_tanimoto_force_and_moment_are_profile_integrals(a, h):
    z = np.linspace(-h, F.tanimoto_runup(a), 40001)
    p = F.tanimoto_profile(z, a)
    assert np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(z)) == pytest.approx(F.tanimoto_force(a, h), rel=1e-6)
    m = p * (z + h)
    assert np.sum(0.5 * (m[1:] + m[:-1]) * np.diff(z)) == pytest.approx(F.tanimoto_moment(a, h), rel=1e-6)


# --- Asakura et al. (2000); reference notes: h = 0.3 m ---

def test_asakura_hand_values():
    h = 0.3
    p = F.asakura_profile([0.0, 0.45, 0.9, 1.2], h, RHO, G)
    assert digits(p[0], 8829.0, 0)
    assert digits(p[1], 4414.5, 1)
    assert p[2] == pytest.approx(0.0, abs=1e-9) and p[3] == 0.0
    assert digits(F.asakura_force(h, RHO, G), 3973.05, 2)
    z = np.linspace(0, 3 * h, 40001)
    q = F.asakura_profile(z, h)
    assert np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(z)) == pytest.approx(F.asakura_force(h), rel=1e-6)
    m = q * z
    assert np.sum(0.5 * (m[1:] + m[:-1]) * np.diff(z)) == pytest.approx(F.asakura_moment(h), rel=1e-6)


# --- piston wave maker; reference notes: h = 1 m, S = 4 m ---
# (T s, kh, linear H m, simple-wave crest m), each to the digits quoted
PISTON = [(10, 0.2020, 0.808, 0.441), (15, 0.1341, 0.536, 0.285), (20, 0.1004, 0.402, 0.211),
          (25, 0.0803, 0.321, 0.167), (30, 0.0669, 0.268, 0.138)]
# Two quoted last digits are one unit off the converged values: kh(20 s) = 0.100472 (the notes give
# 0.1004) and H(15 s) = 0.53655 (the notes give 0.536, which is Biesel at the rounded kh = 0.1341).
# Those two are held to one unit of the last place, the rest to half a unit.
ONE_UNIT = {(20, "kh"), (15, "H")}


@pytest.mark.parametrize("T,kh,H,crest", PISTON)
def test_piston_table(T, kh, H, crest):
    h, S = 1.0, 4.0
    k = F.wavenumber(h, T, G)
    assert abs(k * h - kh) <= (1.0 if (T, "kh") in ONE_UNIT else 0.5) * 1e-4 + 1e-12
    assert abs(F.linear_piston_height(h, S, T, G) - H) <= (1.0 if (T, "H") in ONE_UNIT else 0.5) * 1e-3 + 1e-12
    assert digits(F.simple_wave_crest(h, S, T, G), crest, 3)


def test_dispersion_solution_and_biesel_limits():
    for T in (0.5, 1.0, 3.0, 10.0, 100.0):
        k = F.wavenumber(0.8, T)
        assert (2 * math.pi / T) ** 2 == pytest.approx(G * k * math.tanh(0.8 * k), rel=1e-13)
    assert F.biesel_piston(1e-6) == pytest.approx(1e-6, rel=1e-5)   # shallow: H/S -> kh
    assert F.biesel_piston(500.0) == 2.0                            # deep: H/S -> 2, no overflow
    y = 0.7
    assert F.biesel_piston(y) == pytest.approx(2 * (math.cosh(2 * y) - 1) / (math.sinh(2 * y) + 2 * y), rel=1e-14)


def test_celerity_and_hydrostatic():
    assert digits(F.long_wave_celerity(1.0, 0.0), 3.132, 3)      # sqrt(g h), reference notes
    assert F.long_wave_celerity(1.0, 0.44) == pytest.approx(1.2 * 3.132091953, rel=1e-9)  # sqrt(1.44 g) = 1.2 sqrt(g)
    p = F.hydrostatic([0.0, 0.25, 1.0, 1.5], 1.0)
    assert p.tolist() == pytest.approx([9810.0, 7357.5, 0.0, 0.0])


def test_bad_arguments():
    with pytest.raises(ValueError, match="a_i"):
        F.tanimoto_profile(0.0, -0.1)
    with pytest.raises(ValueError, match="period"):
        F.linear_piston_height(1.0, 4.0, 0.0)
    with pytest.raises(ValueError, match="h"):
        F.asakura_force(float("nan"))


def test_group_velocity_between_its_limits():
    """c_g = c in shallow water (sqrt(g h) as kh -> 0) and c / 2 in deep water (kh -> inf)."""
    h = 0.4
    shallow = F.group_velocity(h, 200.0)
    assert shallow == pytest.approx(math.sqrt(F.G * h), rel=1e-3)
    T = 0.3   # kh = 5.4
    c = 2 * math.pi / T / F.wavenumber(h, T)
    assert F.group_velocity(h, T) == pytest.approx(c / 2, rel=2e-3)

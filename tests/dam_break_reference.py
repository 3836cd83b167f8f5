"""Independent numbers for the dam break's impact on the far wall (the Martin & Moyce column, a = 0.146 m
wide, 2a high, far wall at 4a), from the experiment's front record (mps_petsc/data), not from any run."""
import os

import numpy as np
import pytest

from conftest import REFERENCE
from mps_petsc.post.validation import load_martin_moyce

RHO, G = 1000.0, 9.81
A = 0.146
MARTIN_MOYCE = load_martin_moyce(os.path.join(REFERENCE, "martin_moyce_1952.csv"))


def martin_moyce_arrival(a=A):
    """When Martin & Moyce's front reaches the far wall (Z = 4): their last two points (T = 2.961,
    Z = 3.679; T = 3.093, Z = 3.894) continued to Z = 4 give T = 3.158, t = T / sqrt(2 g / a) = 0.272 s."""
    T, Z = MARTIN_MOYCE
    T4 = T[-1] + (4.0 - Z[-1]) * (T[-1] - T[-2]) / (Z[-1] - Z[-2])
    assert T4 == pytest.approx(3.158, abs=0.002)
    return T4 / np.sqrt(2 * G / a)


def surge_stagnation_pressure(a=A):
    """rho U^2 / 2 of the surge front at Martin & Moyce's speed: dZ/dT fitted over Z >= 2 of the
    a = 2.25 in series is 1.39, so U = 1.39 sqrt(2 g a) = 2.35 m/s and rho U^2 / 2 = 2.77 kPa."""
    T, Z = MARTIN_MOYCE
    slope = np.polyfit(T[Z >= 2], Z[Z >= 2], 1)[0]
    assert slope == pytest.approx(1.39, abs=0.01)
    U = slope * np.sqrt(2 * G * a)
    return 0.5 * RHO * U * U


def impact_mean_pressure(d, wall_x=4 * A, window=0.1):
    """(arrival time, mean wall-probe pressure over `window` s after the front reaches the wall) of a
    read_probes record: the pressure impulse over the window divided by it, which the step-to-step
    MPS spikes (tens of kPa for one sample) hardly move."""
    t, p, front = d["time"], d["pressure"]["wall"], d["front"]
    hit = t[np.argmax(front >= wall_x - 1e-9)]
    after = (t >= hit) & (t < hit + window)
    assert t[-1] >= hit + window - 1e-9
    return float(hit), float(p[after].mean())

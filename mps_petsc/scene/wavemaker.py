"""Piston wavemaker: the wall particles of body PISTON follow a prescribed displacement X(t).

X(t) = (S/2)(1 - cos 2 pi t / T) for 0 <= t <= T (out to S at T/2 and back), then at rest at X = 0
(Takanashi et al., after Tanimoto et al. 1984). The particles are moved by the exact increment X(t + dt) - X(t), so their
positions stay x_initial + X(t) to rounding, and carry the velocity X'(t + dt) that the viscous term
and the collision model see.
"""
import math

import numpy as np

from ..particles import PISTON


class Piston:
    def __init__(self, stroke, period):
        self.stroke, self.period = stroke, period

    def displacement(self, t):
        t = np.asarray(t, float)
        inside = (t >= 0) & (t <= self.period)
        return np.where(inside, 0.5 * self.stroke * (1 - np.cos(2 * math.pi * t / self.period)), 0.0)

    def velocity(self, t):
        t = np.asarray(t, float)
        inside = (t >= 0) & (t <= self.period)
        return np.where(inside, math.pi * self.stroke / self.period * np.sin(2 * math.pi * t / self.period), 0.0)

    @property
    def peak_speed(self):
        return math.pi * self.stroke / self.period

    def move(self, parts, t, dt):
        """Advance the owned piston particles from t to t + dt."""
        n = parts.n_owned
        mine = parts.body[:n] == PISTON
        if mine.any():
            parts.x[:n][mine] += float(self.displacement(t + dt) - self.displacement(t))
            parts.u[:n][mine] = float(self.velocity(t + dt))
            parts.v[:n][mine] = 0.0


def make_wavemaker(case):
    w = case["wavemaker"]
    return Piston(w["stroke"], w["period"]) if w["kind"] == "piston" else None

"""Piston wavemakers: the wall particles of body PISTON follow a prescribed displacement X(t).

- "piston": X(t) = (S/2)(1 - cos 2 pi t / T) for 0 <= t <= T (out to S at T/2 and back), then at rest
  at X = 0 (Takanashi et al., after Tanimoto et al. 1984).
- "regular": X(t) = (S/2) r(t) (1 - cos 2 pi t / T), r rising as (1 - cos pi t / t_r)/2 over the
  ramp t_r = ramp periods: strokes of S about X = S/2 once the ramp is over, the piston never behind
  its rest position (no bed lies behind it); the height far from the piston is S times Biesel's
  transfer function. The ramp's mean push, S/2 over t_r, sends a set-up of about S h / (2 c t_r) ahead.
- "solitary": Goring's (1978) piston for a solitary wave of height H on depth h: dX/dt = c eta /
  (h + eta) with eta = H sech^2(k (c t' - X)), k = sqrt(3 H / 4 h^3), c = sqrt(g (h + H)); the
  stroke is S = 4 sqrt(H h / 3) and the motion takes 2 (3.8 + H/h) / (k c), centred on the crest.
The particles are moved by the exact increment X(t + dt) - X(t), so their positions stay
x_initial + X(t) to rounding, and carry the velocity X'(t + dt) that the viscous term and the
collision model see.
"""
import math

import numpy as np

from ..particles import PISTON


class Wavemaker:
    def move(self, parts, t, dt):
        """Advance the owned piston particles from t to t + dt."""
        n = parts.n_owned
        mine = parts.body[:n] == PISTON
        if mine.any():
            parts.x[:n][mine] += float(self.displacement(t + dt) - self.displacement(t))
            parts.u[:n][mine] = float(self.velocity(t + dt))
            parts.v[:n][mine] = 0.0


class Piston(Wavemaker):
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


class Regular(Wavemaker):
    def __init__(self, stroke, period, ramp_periods):
        self.stroke, self.period, self.ramp = stroke, period, ramp_periods * period

    def _ramp(self, t):
        if self.ramp <= 0:
            return np.ones_like(t), np.zeros_like(t)
        s = np.clip(t / self.ramp, 0.0, 1.0)
        inside = (t > 0) & (t < self.ramp)
        return 0.5 * (1 - np.cos(math.pi * s)), np.where(inside, 0.5 * math.pi / self.ramp * np.sin(math.pi * s), 0.0)

    def displacement(self, t):
        t = np.maximum(np.asarray(t, float), 0.0)
        r, _ = self._ramp(t)
        return 0.5 * self.stroke * r * (1 - np.cos(2 * math.pi * t / self.period))

    def velocity(self, t):
        t = np.maximum(np.asarray(t, float), 0.0)
        r, dr = self._ramp(t)
        w = 2 * math.pi / self.period
        return 0.5 * self.stroke * (dr * (1 - np.cos(w * t)) + r * w * np.sin(w * t))

    @property
    def peak_speed(self):
        """The fastest the piston moves: sampled over the ramp and one period after it (the ramp's
        growth adds to the oscillation's pi S / T, by up to 30 % for a ramp of half a period)."""
        t = np.linspace(0.0, self.ramp + self.period, 4001)
        return float(np.abs(self.velocity(t)).max())


def solitary_stroke(height, depth):
    """Goring's (1978) piston stroke for a solitary wave of height H on depth h: S = 4 sqrt(H h / 3)
    (S h is the wave's volume 2 H / k)."""
    return 4 * math.sqrt(height * depth / 3)


class Solitary(Wavemaker):
    def __init__(self, height, depth, g, samples=4000):
        h, H = depth, height
        self.height, self.depth = H, h
        self.k = math.sqrt(3 * H / (4 * h ** 3))
        self.c = math.sqrt(g * (h + H))
        self.stroke = solitary_stroke(H, h)
        self.duration = 2 * (3.8 + H / h) / (self.k * self.c)
        # X(t) by RK4 on a fine grid (t' = t - duration/2: the crest passes the piston's mid-stroke)
        self._t = np.linspace(0.0, self.duration, samples + 1)
        dt = self._t[1]
        x = np.empty_like(self._t)
        x[0] = 0.0
        for i in range(samples):
            t0, x0 = self._t[i], x[i]
            k1 = self._rate(t0, x0)
            k2 = self._rate(t0 + dt / 2, x0 + dt / 2 * k1)
            k3 = self._rate(t0 + dt / 2, x0 + dt / 2 * k2)
            k4 = self._rate(t0 + dt, x0 + dt * k3)
            x[i + 1] = x0 + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self._x = x
        self._v = np.array([self._rate(t, xi) for t, xi in zip(self._t, x)])

    def _rate(self, t, x):
        eta = self.height / math.cosh(self.k * (self.c * (t - self.duration / 2) - (x - self.stroke / 2))) ** 2
        return self.c * eta / (self.depth + eta)

    def displacement(self, t):
        t = np.asarray(t, float)
        return np.interp(t, self._t, self._x, left=0.0, right=self._x[-1])

    def velocity(self, t):
        t = np.asarray(t, float)
        return np.interp(t, self._t, self._v, left=0.0, right=0.0)

    @property
    def peak_speed(self):
        return float(self._v.max())


def make_wavemaker(case):
    w = case["wavemaker"]
    if w["kind"] == "piston":
        return Piston(w["stroke"], w["period"])
    if w["kind"] == "regular":
        return Regular(w["stroke"], w["period"], w["ramp"])
    if w["kind"] == "solitary":
        return Solitary(w["height"], case["scene"]["depth"], case["physics"]["g"])
    return None

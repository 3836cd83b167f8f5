"""A flume case by the shallow-water equations: the case's bed, piston, gauges and wall.

The piston is a moving boundary, not a flux at x = 0: the water lies between the piston face X(t) and
the wall, the mesh between the piston and the beach stretching with it (its cells stay on
the flat bed, where the bed under a moving cell does not change) and the cells over the beach fixed.
So the water's volume stays what it was, and the volume above the still water is h X(t) to rounding,
however long the stroke. A piston flux (h + eta) X'(t) through a fixed x = 0 would add the integral of
eta dX besides: in the seed case (4 m stroke, 0.44 m crest at the piston) 1.37 m^3/m on the way out,
a third more than h S = 4 m^3/m, and 1.09 m^3/m more on the way back (the water at the piston is
below the still level then), 2.5 m^3/m the flume would keep after the stroke (measured on this
solution's piston face).

Reported, as the MPS run reports them (post/analysis.py): the gauges' surface elevation above the
still water (over a dry bed, the bed's height above it), the depth at the wall face (the wall
Riemann problem of the last cell, above the wall foot) with its quasi-static pressure rho g h at the
foot and force rho g h^2 / 2 per metre, the impact (the wall depth's first rise by 5 % of its range),
the incident amplitude a_I (the offshore crest before the reflection can return), Tanimoto's
p1 = 2.2 rho g a_I and the shoaling, the front gauge's crest over a_I. The wall has no top in the model: water above wall_height is reported as
overtopping, not spilled.
"""
import math
import time

import numpy as np

from . import solver
from ..post import formulas
from ..scene.build import FlumeScene
from ..scene.wavemaker import make_wavemaker

DX = 0.02            # m: the default cell (2,000 cells over the 40 m flume)
MIN_MOVING_SHARE = 0.25   # the moving cells may shrink to this share of their width at rest
MIN_CELLS = 10


class Unsupported(ValueError):
    """A case the estimate cannot take; key names the case key at fault."""

    def __init__(self, key, why):
        super().__init__(key, why)
        self.key, self.why = key, why


class Flume:
    def __init__(self, case, dx=None, cells=None, order=2):
        if case["scene"]["kind"] != "flume":
            raise Unsupported("scene.kind", f"the shallow-water estimate needs a flume, not {case['scene']['kind']!r}")
        self.case = case
        self.scene = sc = FlumeScene(case)
        self.g, self.rho = case["physics"]["g"], case["physics"]["rho"]
        self.depth, self.length = sc.depth, sc.length
        self.piston = make_wavemaker(case)
        if cells is not None:
            dx = self.length / cells
        dx = DX if dx is None else dx
        if self.length / dx < MIN_CELLS - 0.5:
            raise Unsupported("--dx", f"{dx:g} m leaves fewer than {MIN_CELLS} cells in the {self.length:g} m flume")
        # fixed cells of width dx from the wall back over the beach; the cells from the piston to
        # `reach` (on the flat bed, at most a cell short of its end) move with the piston
        flat = min(sc.flat, self.length)
        n_fixed = math.ceil((self.length - flat) / dx - 1e-9)
        self.reach = self.length - n_fixed * dx
        if self.reach < 0.5 * flat:                   # cells as coarse as the flat bed: split at its end
            n_fixed, self.reach = max(1, round((self.length - flat) / dx)), flat
        self.n_moving = max(3, round(self.reach / dx))
        self.xi = np.linspace(0.0, 1.0, self.n_moving + 1)
        self.fixed = np.linspace(self.reach, self.length, n_fixed + 1)[1:] if n_fixed else np.empty(0)
        xe = self.edges(0.0)
        xc = 0.5 * (xe[1:] + xe[:-1])
        bed = sc.bed_height(xc)
        still = np.maximum(self.depth - bed, 0.0)
        self.sw = solver.ShallowWater(xe, bed, still, g=self.g, order=order)
        self.still = still
        self.bed_wall = sc.wall_foot
        self.gauges = ([dict(q) for q in case["probes"]["gauge"]]
                       + [dict(q) for q in sc.default_probes()[1]])
        self.gx = np.array([q["x"] for q in self.gauges], float)

    @property
    def cells(self):
        return self.sw.h.size

    @property
    def dx(self):
        return self.length / self.cells

    def edges(self, X):
        """The mesh with the piston face at X: uniform between it and `reach`, fixed beyond."""
        return np.concatenate([X + (self.reach - X) * self.xi, self.fixed])

    def displacement(self, t):
        return float(self.piston.displacement(t)) if self.piston else 0.0

    def check_stroke(self, end):
        """The moving cells must keep a share of their width: refuse a stroke that nearly reaches the beach."""
        x_max = float(np.max(self.piston.displacement(np.linspace(0.0, end, 20001)))) if self.piston else 0.0
        if self.reach - x_max < MIN_MOVING_SHARE * self.reach:
            raise Unsupported("wavemaker.stroke", f"the piston reaches {x_max:.3g} m along the {self.scene.flat:g} m "
                              f"flat bed: the estimate's moving cells, between it and the beach, would shrink below "
                              f"{MIN_MOVING_SHARE:.0%} of their width (keep the travel below "
                              f"{(1 - MIN_MOVING_SHARE) * self.reach:.3g} m)")

    def run(self, end, on_step=None):
        """Advance from rest to `end` (s); returns the time series (t, X, eta per gauge, wall depth).
        on_step(flume, X): called after every step (the tests' checks)."""
        self.check_stroke(end)
        sw = self.sw
        started = time.perf_counter()
        X = 0.0
        ts, xs, etas, walls = [0.0], [0.0], [self._eta(X)], [self._wall()]
        while sw.t < end * (1 - 1e-14):
            speed = abs(float(self.piston.velocity(sw.t))) if self.piston else 0.0
            dt = min(sw.stable_dt(speed), end - sw.t)
            X = self.displacement(sw.t + dt)
            sw.advance(dt, self.edges(X))
            ts.append(sw.t)
            xs.append(X)
            etas.append(self._eta(X))
            walls.append(self._wall())
            if on_step is not None:
                on_step(self, X)
        self.runtime = time.perf_counter() - started
        return {"t": np.array(ts), "X": np.array(xs), "eta": np.array(etas).reshape(len(ts), self.gx.size),
                "wall_depth": np.array(walls)}

    def _eta(self, X):
        eta = solver.stage_at(self.sw.h, self.sw.b, self.sw.xe, self.gx) - self.depth
        eta[self.gx < X] = np.nan            # under the piston
        return eta

    def _wall(self):
        # the depth at the wall face, above the wall foot (the last cell's bed lies half a cell lower)
        return max(self.sw.wall_depth() + self.sw.b[-1] - self.bed_wall, 0.0)

    def added_volume(self):
        """The water's volume above the still water between the piston and the wall (m^3 per metre):
        h X(t), the piston being on the flat bed (a cell keeps its still depth as it moves)."""
        return float(np.dot(self.sw.widths, self.sw.h - self.still))

    def summary(self, series):
        """The estimate's figures: gauges, wall, impact, incident amplitude, Tanimoto."""
        t, hw = series["t"], series["wall_depth"]
        rho, g = self.rho, self.g
        gauges = {}
        for k, q in enumerate(self.gauges):
            eta = series["eta"][:, k]
            i = int(np.nanargmax(eta))   # the first sample (X = 0) is never masked
            gauges[q["name"]] = {"x": q["x"], "distance_from_wall": q.get("distance_from_wall"),
                                 "max_eta": float(eta[i]), "t_max": float(t[i])}
        still_wall = max(self.depth - self.bed_wall, 0.0)
        k = int(np.argmax(hw))
        h_max = float(hw[k])
        rise = h_max - float(hw[0])
        impact = None
        if rise > 0.005 * self.depth:
            impact = float(t[np.argmax(hw - hw[0] > 0.05 * rise)])
        over = np.nonzero(hw > self.scene.wall_height)[0]
        a_i = None
        if "offshore" in gauges:
            eta = series["eta"][:, [q["name"] for q in self.gauges].index("offshore")]
            a_i = formulas.incident_amplitude(t, eta, impact, gauges["offshore"]["distance_from_wall"],
                                              self.depth, g)   # as the MPS flume's (post/analysis.py)
        p_foot = rho * g * h_max
        out = {
            "model": "1D nonlinear shallow water: HLL fluxes, hydrostatic reconstruction (Audusse et al. "
                     "2004), MUSCL-minmod + SSP-RK2, piston as a moving boundary, reflecting wall",
            "cells": self.cells, "dx_m": self.dx, "order": self.sw.order, "steps": self.sw.steps,
            "end_time": float(t[-1]), "runtime_s": getattr(self, "runtime", None),
            "still_water": self.depth, "volume_error_m3_per_m": self.added_volume() - self.depth * float(series["X"][-1]),
            "gauges": gauges,
            "wall": {"x": self.length, "foot": self.bed_wall, "height": self.scene.wall_height,
                     "still_depth": still_wall, "max_depth": h_max, "t_max": float(t[k]), "impact_time": impact,
                     "pressure_foot_pa": p_foot, "still_pressure_pa": rho * g * still_wall,
                     "force_n_per_m": 0.5 * rho * g * h_max ** 2,
                     "overtopped": bool(over.size), "overtop_time": float(t[over[0]]) if over.size else None},
            "incident_amplitude": a_i, "tanimoto": None,
            "front_offshore_ratio": None,
        }
        if a_i is not None and a_i > 1e-3 * self.depth:     # a wave, not rounding
            p1 = float(formulas.tanimoto_profile(0.0, a_i, rho, g))
            out["tanimoto"] = {"a_i": a_i, "p1_pa": p1, "ratio": (p_foot - rho * g * still_wall) / p1}
        if "front" in gauges and out["tanimoto"]:   # the shoaling: the front's crest over the incident one
            out["front_offshore_ratio"] = gauges["front"]["max_eta"] / a_i
        return out


def estimate(case, end=None, dx=None, cells=None):
    """Run the case's flume to `end` (default time.end): (summary, series, flume)."""
    flume = Flume(case, dx=dx, cells=cells)
    series = flume.run(case["time"]["end"] if end is None else end)
    return flume.summary(series), series, flume

"""Measures of a run against reference data (used by the tests and run/validate)."""
import csv

import numpy as np

from ..output.probes import read_probes


def load_martin_moyce(path, series=2.25):
    """(T, Z) of one series of the Martin & Moyce (1952) surge-front data."""
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if float(r["a_in"]) == series]
    return np.array([float(r["T"]) for r in rows]), np.array([float(r["Z"]) for r in rows])


def front_errors(probes_path, a, reference, g=9.81):
    """Front speed dZ/dT fitted over 2 <= Z <= 3.5, and the mean relative error of Z(T) for T <= 3
    against the reference (T, Z) points; no time shift."""
    d = read_probes(probes_path)
    T, Z = d["time"] * np.sqrt(2 * g / a), d["front"] / a
    fit = (Z >= 2) & (Z <= 3.5)
    speed = float(np.polyfit(T[fit], Z[fit], 1)[0])
    Tm, Zm = reference
    sel = Tm <= 3
    err = float(np.mean(np.abs(np.interp(Tm[sel], T, Z) - Zm[sel]) / Zm[sel]))
    return speed, err


def wall_force_error(probes_path, expected, after):
    """Relative error of the time-averaged force per metre on the right wall (probes.wall_force)."""
    d = read_probes(probes_path)
    return float(d["force"]["Fx"][d["time"] >= after].mean() / expected - 1)


def hydrostatic_error(probes_path, probe, expected, after):
    """Relative error of the time-averaged probe pressure after the start-up transient."""
    d = read_probes(probes_path)
    settled = d["time"] >= after
    return float(d["pressure"][probe][settled].mean() / expected - 1)

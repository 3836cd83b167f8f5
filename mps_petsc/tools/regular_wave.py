"""The height a regular-wave piston makes (`wavemaker.kind = "regular"`) against Biesel's transfer function.

    python -m mps_petsc.tools.regular_wave RUN [RUN ...]

For each wave gauge of a run: the first and second harmonics of the record, fitted by least squares
(a mean, a linear drift for the ramp's set-up, cos/sin of omega and 2 omega) over the whole periods
in which the gauge sees the full-stroke wave and not yet the wall's reflection: from the end of the
ramp plus the travel at the group velocity to the gauge, to the return of the first disturbance
(sqrt(g h), the fastest a linear wave travels) from the wall. Height = twice the first harmonic's
amplitude, against Biesel's H = S 2 (cosh 2kh - 1) / (sinh 2kh + 2kh). Gauges within two depths of
the piston still see its evanescent modes (they decay as exp(-pi x / h) or faster) and are marked.
A pressure probe on the flat bed (y = 0) is read the same way, its p / rho g times cosh kh (linear
theory's bed pressure under a wave of height H is rho g H / 2 / cosh kh): a second record of the same
wave that does not depend on where the gauge finds the surface.
"""
import argparse
import math
import os

import numpy as np

from ..output.probes import read_probes
from ..post.formulas import biesel_piston, group_velocity, wavenumber


def _fit(t, eta, period):
    w = 2 * math.pi / period
    m = np.c_[np.ones_like(t), t - t.mean(), np.cos(w * t), np.sin(w * t), np.cos(2 * w * t), np.sin(2 * w * t)]
    return np.linalg.lstsq(m, eta, rcond=None)[0]


def harmonics(t, eta, period):
    """(H1, H2): twice the amplitudes of the record's first and second harmonics of `period`, fitted
    by least squares with a mean and a linear drift."""
    c = _fit(t, eta, period)
    return 2 * math.hypot(c[2], c[3]), 2 * math.hypot(c[4], c[5])


def phase_speed(t, records, period):
    """omega / k of a progressive wave from the first harmonic's phase at several gauges over one
    window: records [(x, eta)], k the slope of the unwrapped phase against x (1/m)."""
    x = np.array([r[0] for r in records])
    phase = np.unwrap([math.atan2(c[3], c[2]) for c in (_fit(t, eta, period) for _, eta in records)])
    return 2 * math.pi / period / float(np.polyfit(x, phase, 1)[0])


def window(x, case, g, end=math.inf):
    """(t0, t1): the whole periods at a gauge x m from the piston's rest position that see the
    ramped-up wave and no reflection, up to the record's end (t1 <= t0 when there is not one)."""
    w, h, length = case["wavemaker"], case["scene"]["depth"], case["scene"]["length"]
    T = w["period"]
    t0 = w["ramp"] * T + x / group_velocity(h, T, g)
    t1 = min((2 * length - x) / math.sqrt(g * h), end)
    return t0, t0 + math.floor((t1 - t0) / T) * T


def load(run):
    """A regular-wave run's probe records (output.probes.read_probes) and its case."""
    d = read_probes(os.path.join(run, "probes.h5"))
    case = d["attrs"]["case"]
    if case["wavemaker"]["kind"] != "regular":
        raise ValueError(f"{run}: wavemaker.kind is {case['wavemaker']['kind']!r}, not 'regular'")
    return d, case


def gauge_heights(d, case):
    """Biesel's H and, per gauge and bed probe, (name, x, H1, H2, periods in the window) of a
    regular-wave run's records (a bed probe's heights are the surface's by linear theory)."""
    g, h, w = case["physics"]["g"], case["scene"]["depth"], case["wavemaker"]
    biesel = w["stroke"] * biesel_piston(wavenumber(h, w["period"], g) * h)
    to_surface = math.cosh(wavenumber(h, w["period"], g) * h) / (case["physics"]["rho"] * g)
    records = [(q, d["eta"][q["name"]]) for q in case["probes"]["gauge"]]
    records += [(q, d["pressure"][q["name"]] * to_surface) for q in case["probes"]["pressure"] if q["y"] == 0.0]
    t, rows = d["time"], []
    for q, eta in records:
        t0, t1 = window(q["x"], case, g, t[-1])
        m = (t >= t0) & (t <= t1)
        if t1 <= t0 or m.sum() < 8:
            continue
        h1, h2 = harmonics(t[m], eta[m], w["period"])
        rows.append((q["name"], q["x"], h1, h2, round((t1 - t0) / w["period"])))
    return biesel, rows


def gauges_phase_speed(d, case):
    """(measured, linear theory's) phase speed over the gauges that share a window of whole periods
    (the farthest dropped until the window holds one), or None with fewer than two such gauges."""
    g, h, T = case["physics"]["g"], case["scene"]["depth"], case["wavemaker"]["period"]
    qs = sorted(case["probes"]["gauge"], key=lambda q: q["x"])
    while len(qs) >= 2:
        t0 = max(window(q["x"], case, g, d["time"][-1])[0] for q in qs)
        t1 = min(window(q["x"], case, g, d["time"][-1])[1] for q in qs)
        if t1 - t0 >= T:
            t1 = t0 + math.floor((t1 - t0) / T) * T
            m = (d["time"] >= t0) & (d["time"] <= t1)
            speed = phase_speed(d["time"][m], [(q["x"], d["eta"][q["name"]][m]) for q in qs], T)
            return speed, 2 * math.pi / T / wavenumber(h, T, g)
        qs = qs[:-1]
    return None


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mps_petsc.tools.regular_wave", description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args(argv)
    for run in args.runs:
        d, case = load(run)
        h, w = case["scene"]["depth"], case["wavemaker"]
        kh = wavenumber(h, w["period"], case["physics"]["g"]) * h
        biesel, rows = gauge_heights(d, case)
        print(f"{run}: kh = {kh:.2f}, T = {w['period']:g} s, stroke {w['stroke']:g} m, Biesel H = {biesel:.4f} m")
        for name, x, h1, h2, n in rows:
            near = "  (within 2 depths: evanescent modes)" if x < 2 * h else ""
            print(f"  {name:>8} x = {x:5.2f} m ({x / h:4.1f} h): H = {h1:.4f} m, {h1 / biesel:.3f} of Biesel; "
                  f"second harmonic {h2:.4f} m; {n} periods{near}")
        speed = gauges_phase_speed(d, case)
        if speed:
            print(f"  phase speed over the gauges {speed[0]:.3f} m/s, {speed[0] / speed[1]:.3f} of linear theory's")


if __name__ == "__main__":
    main()

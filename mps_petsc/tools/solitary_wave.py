"""A solitary wave made by Goring's piston (`wavemaker.kind = "solitary"`) against its theory.

    python -m mps_petsc.tools.solitary_wave RUN [RUN ...]

Each wave gauge's record is fitted to A sech^2(kappa (t - t0)) + b: the crest A against the height H
the piston was set for, the width kappa against k c (k = sqrt(3 H / 4 h^3), c = sqrt(g (h + H)),
Boussinesq's solitary wave; Goring 1978), and the crest's speed, the slope of a straight line through
the gauges' (t0, x), against c. The speed is fitted over the first three gauges (the wave as made)
and over all of them.
"""
import argparse
import math
import os

import numpy as np

from ..output.probes import read_probes


def sech2_fit(t, eta):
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


def theory(height, depth, g):
    """(c, k c): the solitary wave's celerity and the width of its record at a fixed gauge (1/s)."""
    c = math.sqrt(g * (depth + height))
    return c, math.sqrt(3 * height / (4 * depth ** 3)) * c


def gauges(run, after=0.3):
    """The case and, per gauge in x order, (name, x, A, t0, kappa) of a solitary-wave run."""
    d = read_probes(os.path.join(run, "probes.h5"))
    case = d["attrs"]["case"]
    if case["wavemaker"]["kind"] != "solitary":
        raise ValueError(f"{run}: wavemaker.kind is {case['wavemaker']['kind']!r}, not 'solitary'")
    t = d["time"]
    m = t > after
    rows = [(q["name"], q["x"], *sech2_fit(t[m], d["eta"][q["name"]][m])) for q in case["probes"]["gauge"]]
    return case, sorted(rows, key=lambda r: r[1])


def crest_speed(rows):
    """Slope of the straight line x(t0) through the rows' crest times (m/s)."""
    x = np.array([r[1] for r in rows])
    t0 = np.array([r[3] for r in rows])
    return float(np.polyfit(t0, x, 1)[0])


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mps_petsc.tools.solitary_wave", description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args(argv)
    for run in args.runs:
        case, rows = gauges(run)
        big, h = case["wavemaker"]["height"], case["scene"]["depth"]
        c, kc = theory(big, h, case["physics"]["g"])
        print(f"{run}: H/h = {big / h:.2f} (H = {big:g} m, h = {h:g} m), c = sqrt(g (h + H)) = {c:.3f} m/s")
        for name, x, a, t0, kappa in rows:
            print(f"  {name:>8} x = {x:5.2f} m ({x / h:4.1f} h): crest {a:.4f} m = {a / big:.3f} H, "
                  f"kappa {kappa / kc:.2f} k c, t0 {t0:.3f} s")
        if len(rows) >= 3:
            print(f"  crest speed over the first three gauges {crest_speed(rows[:3]) / c:.3f} c, "
                  f"over all {crest_speed(rows) / c:.3f} c")


if __name__ == "__main__":
    main()

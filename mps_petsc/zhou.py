"""The Zhou et al. (1999) dam break as a validation: the experiment's records against a run's.

Time as tau = t sqrt(g/H), pressure in rho g H, heights in H; every record (experiment and run)
is put on one uniform tau grid and averaged over a centred window of 0.1 tau (about 25 ms at
H = 0.6 m), so the figures compare the same thing. The experiment's time starts at its first
sample (the release), with g = 9.8 as in the record's distribution.
"""
import csv
import os

import numpy as np

H = 0.6              # m, column height
G_RECORD = 9.8       # the records' own tau scale
WINDOW = 0.1         # tau, centred averaging window
GRID = 0.01          # tau, common grid
FIRST_PEAK = (2.3, 3.3)
PLATEAU = (3.5, 5.0)
SECOND_PEAK = (5.3, 6.8)
HEIGHTS = (2.0, 8.0)
RISE_LEVEL = 0.2     # rho g H: the sensor has risen past it


def _read(path):
    with open(path) as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    data = np.array([[float(a), float(b)] for a, b in rows[1:]])
    return data[:, 0], data[:, 1]


def experiment(folder):
    """{'p2', 'h1', 'h2': (tau, value)} of the experiment, p in rho g H and h in H."""
    out = {}
    for name in ("p2", "h1", "h2"):
        t, v = _read(os.path.join(folder, f"{name}.csv"))
        tau = (t - t[0]) * np.sqrt(G_RECORD / H)
        out[name] = (tau, v / (1000.0 * G_RECORD * H) if name == "p2" else v / H)
    return out


def smoothed(tau, value, upto=None):
    """The record on the common grid, averaged over WINDOW (centred); (grid, averaged)."""
    top = tau[-1] if upto is None else min(upto, tau[-1])
    grid = np.arange(0.0, top + 1e-9, GRID)
    v = np.interp(grid, tau, value)
    half = int(round(0.5 * WINDOW / GRID))
    kernel = np.ones(2 * half + 1) / (2 * half + 1)
    padded = np.concatenate([np.full(half, v[0]), v, np.full(half, v[-1])])
    return grid, np.convolve(padded, kernel, mode="valid")


def figures(p, h1=None, h2=None, ref=None):
    """The comparison figures of a pressure record (tau, p / rho g H) and, with the experiment's
    records `ref`, the heights' mean absolute errors over HEIGHTS (tau, h / H) in H."""
    g, s = smoothed(*p)

    def window(a, b):
        m = (g >= a) & (g <= b)
        return g[m], s[m]

    out = {}
    risen = np.flatnonzero(s > RISE_LEVEL)
    out["rise"] = float(g[risen[0]]) if risen.size else float("nan")
    for key, (a, b) in (("first_peak", FIRST_PEAK), ("second_peak", SECOND_PEAK)):
        wg, ws = window(a, b)
        k = int(np.argmax(ws)) if ws.size else 0
        out[key] = float(ws[k]) if ws.size else float("nan")
        out[key + "_tau"] = float(wg[k]) if ws.size else float("nan")
    out["plateau"] = float(np.mean(window(*PLATEAU)[1]))
    if ref is not None:
        for name, rec in (("h1", h1), ("h2", h2)):
            if rec is None:
                continue
            gr, sr = smoothed(*ref[name], upto=HEIGHTS[1])
            gm, sm = smoothed(*rec, upto=HEIGHTS[1])
            m = (gr >= HEIGHTS[0]) & (gr <= HEIGHTS[1]) & (gr <= gm[-1])
            out[name + "_mae"] = float(np.mean(np.abs(np.interp(gr[m], gm, sm) - sr[m])))
    return out


def run_records(probes, g=9.81, rho=1000.0):
    """(tau, p/rho g H), (tau, h1/H), (tau, h2/H) of a run's read_probes() dict."""
    tau = probes["time"] * np.sqrt(g / H)
    p = probes["pressure"]["p2"] / (rho * g * H)
    return (tau, p), (tau, probes["eta"]["h1"] / H), (tau, probes["eta"]["h2"] / H)

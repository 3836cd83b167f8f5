"""The long wave on a flat bed (cases/long_wave_flat.toml) against long-wave theory.

    python -m mps_petsc.tools.long_wave RUN [RUN ...]

For each bed probe (bed10, bed20, bed30: metres from the piston) and the wall foot (bottom): the crest
of eta = (p - p_still) / rho g, p_still the probe's mean over 0.5-2 s (before the wave), after a
0.25 s running mean; against a = h X'max / c (Takanashi et al.'s piston, shallow water) at the bed
probes and 2a at the wall (total reflection).
"""
import argparse
import json
import math
import os

import numpy as np

from ..output.probes import read_probes

PROBES = ("bed10", "bed20", "bed30", "bottom")


def crests(run):
    d = read_probes(os.path.join(run, "probes.h5"))
    case = d["attrs"]["case"]
    rho, g = case["physics"]["rho"], case["physics"]["g"]
    t = d["time"]
    k = max(1, int(round(0.25 / (t[1] - t[0]))))
    out = {}
    for name in PROBES:
        p = d["pressure"].get(name)
        if p is None:
            continue
        base = p[(t > 0.5) & (t < 2.0)].mean()
        eta = np.convolve((p - base) / (rho * g), np.ones(k) / k, mode="same")
        i = int(np.argmax(eta[: t.size - k]))
        out[name] = (float(eta[i]), float(t[i]))
    w, h = case["wavemaker"], case["scene"]["depth"]
    a = h * (math.pi * w["stroke"] / w["period"]) / math.sqrt(g * h)
    return out, a


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mps_petsc.tools.long_wave", description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args(argv)
    for run in args.runs:
        out, a = crests(run)
        s = json.load(open(os.path.join(run, "summary.json")))
        cells = []
        for name, (eta, t) in out.items():
            ref = 2 * a if name == "bottom" else a
            cells.append(f"{name} {eta:.4f} m at {t:.2f} s ({eta / ref:.2f} of {'2a' if name == 'bottom' else 'a'})")
        print(f"{run}: a = {a:.4f} m; " + "; ".join(cells) + f"; {1e3 * s['step_s']:.0f} ms/step")


if __name__ == "__main__":
    main()

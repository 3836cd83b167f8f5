"""The Zhou et al. (1999) dam break as a validation: the experiment's records against a run's.

Time as tau = t sqrt(g/H), pressure in rho g H, heights in H; every record (experiment and run)
is put on one uniform tau grid and averaged over a centred window of 0.1 tau (about 25 ms at
H = 0.6 m), so the figures compare the same thing. The experiment's time starts at its first
sample (the release), with g = 9.8 as in the record's distribution.
"""
import argparse
import csv
import os

import numpy as np

from ..output.probes import read_probes
from ..post.plotting import pyplot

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


def table(runs, data):
    """Markdown rows: the experiment and each label's runs ((label, read_probes() dict) pairs). Runs
    that share a label are samples of one scheme (runs that differ only in rounding part after the
    first impact): their row gives the median and, in brackets, the range of each figure."""
    ref = experiment(data)
    e = figures(ref["p2"])
    head = ("| record | runs | rise (tau) | first peak (rho g H) | plateau | second peak | h1 MAE (H) | h2 MAE (H) |\n"
            "|---|---|---|---|---|---|---|---|")
    rows = [head, f"| experiment | | {e['rise']:.2f} | {e['first_peak']:.3f} at {e['first_peak_tau']:.2f} | "
                  f"{e['plateau']:.3f} | {e['second_peak']:.3f} at {e['second_peak_tau']:.2f} | | |"]
    groups = {}
    for label, probes in runs:
        groups.setdefault(label, []).append(figures(*run_records(probes), ref=ref))
    for label, fs in groups.items():
        def cell(key, digits=3, rel=None):
            v = np.array([f.get(key, np.nan) for f in fs])
            text = f"{np.median(v):.{digits}f}"
            if rel is not None:
                text += f" ({np.median(v) / rel - 1:+.0%})"
            return text + (f" [{v.min():.{digits}f} to {v.max():.{digits}f}]" if v.size > 1 else "")
        at = lambda key: f" at {fs[0][key + '_tau']:.2f}" if len(fs) == 1 else ""
        rows.append(f"| {label} | {len(fs)} | {cell('rise', 2)} | {cell('first_peak')}{at('first_peak')} | "
                    f"{cell('plateau', rel=e['plateau'])} | {cell('second_peak')}{at('second_peak')} | "
                    f"{cell('h1_mae')} | {cell('h2_mae')} |")
    return "\n".join(rows)


def plot(runs, data, path):
    """Sensor pressure and the two heights against the experiment, averaged as in the table."""
    plt = pyplot()
    ref = experiment(data)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for ax, name, ylabel in zip(axes, ("p2", "h1", "h2"), ("p2 / rho g H", "h1 / H", "h2 / H")):
        ax.plot(*smoothed(*ref[name], upto=8.0), "k.", ms=2, label="Zhou et al. (1999)")
        for label, probes in runs:
            rec = dict(zip(("p2", "h1", "h2"), run_records(probes)))[name]
            ax.plot(*smoothed(*rec, upto=8.0), lw=1, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("tau = t sqrt(g/H)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    """python -m mps_petsc.tools.zhou DATA_DIR RUN_DIR[=label] ... [--plot PNG]: runs given one label
    are samples of one scheme (medians and ranges)"""
    ap = argparse.ArgumentParser(prog="python -m mps_petsc.tools.zhou", description=main.__doc__)
    ap.add_argument("data")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--plot")
    a = ap.parse_args(argv)
    runs = []
    for r in a.runs:
        folder, _, label = r.partition("=")
        runs.append((label or os.path.basename(folder.rstrip("/")), read_probes(os.path.join(folder, "probes.h5"))))
    print(table(runs, a.data))
    if a.plot:
        plot(runs, a.data, a.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

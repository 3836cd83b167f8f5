"""`mps-flume buffer DIR`: the wall force a run recorded, through rubber pads of several thicknesses.

Writes DIR/buffer/ (or --out): buffer.csv (time, applied and transmitted force per metre for each pad),
buffer.json (the table) and buffer.png; prints the table. Each file is written under a temporary
name and renamed, so an interrupted command leaves none half-written.
"""
import csv
import json
import os

import numpy as np

from ..output.hdf5 import read_probes
from ..post import buffer, stabilization
from ..post.plotting import pyplot, save
from .errors import UsageError


def _replace(path, write):
    stem, ext = os.path.splitext(path)
    tmp = f"{stem}.tmp{ext}"     # the extension stays last: matplotlib picks the format from it
    write(tmp)
    os.replace(tmp, path)


def _record(run_dir):
    probes = os.path.join(run_dir, "probes.h5")
    if not os.path.exists(probes):
        raise UsageError(f"{run_dir}: no probes.h5 (not a run folder)")
    d = read_probes(probes)
    if d["force"] is None:
        raise UsageError(f"{probes}: no wall force record (set probes.wall_force = true in the case and run it)")
    if d["time"].size < 3:
        raise UsageError(f"{probes}: the wall force record has {d['time'].size} samples, too short")
    case = d["attrs"].get("case") if isinstance(d["attrs"].get("case"), dict) else {}
    impact = None
    summary = os.path.join(run_dir, "summary.json")
    if os.path.exists(summary):
        with open(summary) as f:
            impact = json.load(f).get("impact_time")
    return d["time"], d["force"]["Fx"], case, impact


def run_buffer(opts):
    run_dir = opts["case"]
    if not os.path.isdir(run_dir):
        raise UsageError(f"{run_dir}: not a folder")
    pads = {k: opts[k] for k in buffer.DEFAULTS}
    for key, value in pads.items():
        if not value > 0 or (key == "damping" and value >= 1) or (key == "area_ratio" and value > 1):
            raise UsageError(f"--{key.replace('_', '-')}: {value:g} is out of range")
    if any(not th > 0 for th in opts["pad_thickness"]):
        raise UsageError("--pad-thickness: every thickness must be positive (m)")
    if not 20 <= pads["hardness"] <= 80:
        raise UsageError(f"--hardness: {pads['hardness']:g} Shore A is outside 20-80 (Gent's relation)")
    t, fx, case, impact = _record(run_dir)
    st = case.get("stabilization", {})
    hw, mw = st.get("half_width", stabilization.AVERAGE_HALF_WIDTH), st.get("median_window", stabilization.MEDIAN_WINDOW)
    window = st.get("impulsive_window", 0.5)
    rows = buffer.buffer_table(t, fx, opts["pad_thickness"], impact, window, hw, mw, **pads)
    grid = rows[0]["t"]
    applied = np.interp(grid, t, fx)
    out = opts["out"] or os.path.join(run_dir, "buffer")
    os.makedirs(out, exist_ok=True)
    _write(out, grid, applied, rows, pads, impact)
    print(buffer.markdown_table(rows, pads))
    print(f"buffer in {out}: buffer.csv, buffer.json, buffer.png")
    return 0


def _write(out, grid, applied, rows, pads, impact):
    def table(path):
        keep = [{k: v for k, v in r.items() if k not in ("t", "transmitted")} for r in rows]
        with open(path, "w") as f:
            json.dump({"pads": pads, "impact_time": impact, "rows": keep}, f, indent=2)

    def series(path):
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time_s", "applied_N_per_m"] + [f"transmitted_{r['thickness_m'] * 1e3:g}mm_N_per_m" for r in rows])
            for i, ti in enumerate(grid):
                w.writerow([f"{ti:.6g}", f"{applied[i]:.6g}"] + [f"{r['transmitted'][i]:.6g}" for r in rows])

    def figure(path):
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.plot(grid, applied / 1e3, color="0.6", lw=0.8, label="applied (raw wall force)")
        for r in rows:
            ax.plot(grid, r["transmitted"] / 1e3, lw=0.9,
                    label=f"{r['thickness_m'] * 1e3:g} mm pad (T_n {r['natural_period_s'] * 1e3:.2g} ms)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("force per metre (kN/m)")
        ax.set_title("Force through the rubber pads to the frame")
        ax.legend(fontsize=8)
        save(fig, path)

    _replace(os.path.join(out, "buffer.json"), table)
    _replace(os.path.join(out, "buffer.csv"), series)
    _replace(os.path.join(out, "buffer.png"), figure)

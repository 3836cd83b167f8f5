"""`mps-flume buffer DIR`: the wall force a run recorded, through rubber pads of several thicknesses.

Writes DIR/buffer/ (or --out): buffer.csv (time, applied and transmitted force per metre for each pad),
buffer.json (the table) and buffer.png; prints the table. The table and the records are written
atomically (output/atomic.py, post/plotting.py), so an interrupted command leaves none half-written.
"""
import csv
import io
import json
import os

from ..output.atomic import write_json_atomic, write_text_atomic
from ..output.probes import read_probes
from ..post import buffer
from ..post.plotting import pyplot, save
from .errors import UsageError


def _record(run_dir):
    probes = os.path.join(run_dir, "probes.h5")
    if not os.path.exists(probes):
        raise UsageError(f"{run_dir}: no probes.h5 (not a run folder)")
    try:
        d = read_probes(probes)
    except (OSError, KeyError) as e:
        raise UsageError(f"{probes}: cannot be read ({e.__class__.__name__}: {e})") from None
    if d["force"] is None:
        raise UsageError(f"{probes}: no wall force record (set probes.wall_force = true in the case and run it)")
    if d["time"].size < 3:
        raise UsageError(f"{probes}: the wall force record has {d['time'].size} samples, too short")
    impact = None
    summary = os.path.join(run_dir, "summary.json")
    if os.path.exists(summary):
        try:
            with open(summary) as f:
                impact = json.load(f).get("impact_time")
        except (OSError, ValueError) as e:
            raise UsageError(f"{summary}: cannot be read ({e.__class__.__name__}: {e})") from None
    return d, impact


def run_buffer(opts):
    run_dir = opts["case"]
    if not os.path.isdir(run_dir):
        raise UsageError(f"{run_dir}: not a folder")
    pads = {k: opts[k] for k in buffer.DEFAULTS}
    # positivity is the flags' own type (cli.py); these are the upper bounds
    for key, top in (("damping", 1.0), ("area_ratio", 1.0)):
        if pads[key] >= top if key == "damping" else pads[key] > top:
            raise UsageError(f"--{key.replace('_', '-')}: {pads[key]:g} is out of range (at most {top:g})")
    if not 20 <= pads["hardness"] <= 80:
        raise UsageError(f"--hardness: {pads['hardness']:g} Shore A is outside 20-80 (Gent's relation)")
    probes, impact = _record(run_dir)
    try:
        rows = buffer.run_table(probes, impact, opts["pad_thickness"], **pads)
    except ValueError as e:
        raise UsageError(f"{run_dir}/probes.h5: the wall force record: {e}") from None
    out = opts["out"] or os.path.join(run_dir, "buffer")
    if os.path.exists(out) and not os.path.isdir(out):
        raise UsageError(f"--out {out}: exists and is not a folder")
    os.makedirs(out, exist_ok=True)
    _write(out, probes["time"], probes["force"]["Fx"], rows, pads, impact)
    print(buffer.markdown_table(rows, pads))
    print(f"buffer in {out}: buffer.csv, buffer.json, buffer.png")
    return 0


def _write(out, grid, applied, rows, pads, impact):
    keep = [{k: v for k, v in r.items() if k != "transmitted"} for r in rows]
    write_json_atomic(os.path.join(out, "buffer.json"), {"pads": pads, "impact_time": impact, "rows": keep})
    text = io.StringIO()
    w = csv.writer(text, lineterminator="\n")
    w.writerow(["time_s", "applied_N_per_m"] + [f"transmitted_{r['thickness_m'] * 1e3:g}mm_N_per_m" for r in rows])
    for i, ti in enumerate(grid):
        w.writerow([f"{ti:.6g}", f"{applied[i]:.6g}"] + [f"{r['transmitted'][i]:.6g}" for r in rows])
    write_text_atomic(os.path.join(out, "buffer.csv"), text.getvalue())
    figure(os.path.join(out, "buffer.png"), grid, applied, rows)


def figure(path, grid, applied, rows):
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

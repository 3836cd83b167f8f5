"""The sweep report: fig06, fig07 and sweep.md over a folder of flume runs."""
from __future__ import annotations

import math
import os

import numpy as np

from .. import plotting
from .common import G, RHO, _bottom_probe, _dict, _fmt, _kpa, _load_json, _md_table, _num, _probe_info, _slope_label, _slope_value

FIG06, FIG07 = "fig06_pressure_vs_offshore.png", "fig07_pressure_vs_front.png"

def _sweep_row(name, s, fl):
    run = {"probes": None, "flume": fl}
    bottom = _bottom_probe(run)
    b = _probe_info(run).get(bottom, {}) if bottom else {}
    g = {k: _dict(v) for k, v in _dict(fl.get("gauges")).items()}
    tn = _dict(fl.get("tanimoto"))
    return {"run": name, "period": _num(fl.get("period")), "slope": fl.get("slope"),
            "particles": s.get("particles"), "wall_time": _num(s.get("wall_time_s")),
            "offshore": _num(g.get("offshore", {}).get("max_eta")),
            "front": _num(g.get("front", {}).get("max_eta")),
            "impulsive": _num(b.get("impulsive_pa")), "standing": _num(b.get("standing_pa")),
            "design": _num(b.get("design_pa")), "p1": _num(tn.get("p1_pa")), "ratio": _num(tn.get("ratio"))}


def _sweep_fig(rows, xkey, xlabel, what, path):
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    slopes = list(dict.fromkeys(_slope_label(r["slope"]) for r in rows))
    markers = dict(zip(slopes, "osD^vPX*<>h"))
    colours = {"design": "k", "impulsive": "tab:red", "standing": "tab:blue"}
    xs = []
    for r in rows:
        x = r[xkey]
        if x is None:
            continue
        for key, c in colours.items():
            if r[key] is not None:
                ax.plot(x, r[key] / 1e3, markers.get(_slope_label(r["slope"]), "o"), color=c, ms=7,
                        mfc=c if key == "design" else "none", mew=1.5)
                xs.append(x)
    if xs:
        a = np.linspace(0.0, max(xs) * 1.1, 2)
        ax.plot(a, 2.2 * RHO * G * a / 1e3, color="tab:green", lw=1.5)
    handles = [plt.Line2D([], [], ls="none", marker="o", color=c, mfc=c if k == "design" else "none",
                          label=f"{k} (bottom)") for k, c in colours.items()]
    handles.append(plt.Line2D([], [], color="tab:green", label="Tanimoto p1 = 2.2 ρ g a"))
    handles += [plt.Line2D([], [], ls="none", marker=markers[s], color="0.3", label=f"slope {s}") for s in slopes]
    ax.legend(handles=handles, fontsize=8, loc="upper left")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.set(xlabel=xlabel, ylabel="bottom pressure on the wall (kPa)",
           title=f"Sweep of {len(rows)} flume runs: bottom pressure vs {what}")
    ax.grid(alpha=0.3)
    plotting.save(fig, path)
    return bool(xs)


def write_sweep_report(runs_dir, out_dir) -> list[str]:
    """fig06, fig07 and sweep.md over the run folders in runs_dir; returns the file names written."""
    os.makedirs(out_dir, exist_ok=True)
    out_real = os.path.realpath(out_dir)
    rows, skipped = [], []
    for entry in sorted(os.scandir(runs_dir), key=lambda e: e.name):
        if not entry.is_dir() or os.path.realpath(entry.path) == out_real:
            continue
        try:
            s = _dict(_load_json(os.path.join(entry.path, "summary.json")))
        except FileNotFoundError:
            skipped.append((entry.name, "no summary.json (run not finished?)"))
            continue
        except (OSError, ValueError) as e:
            skipped.append((entry.name, f"unreadable summary.json ({e.__class__.__name__})"))
            continue
        fl = _dict(s.get("flume"))
        if not fl:
            skipped.append((entry.name, f"no flume summary (case {s.get('case', '?')})"))
            continue
        rows.append(_sweep_row(entry.name, s, fl))
    # steepest beach first, then period; unknowns last
    rows.sort(key=lambda r: (-_slope_value(r["slope"]) if math.isfinite(_slope_value(r["slope"])) else math.inf,
                             r["period"] if r["period"] is not None else math.inf, r["run"]))

    written, notes = [], []
    for name, key, xl, what in ((FIG06, "offshore", "offshore max η above SWL (m)", "offshore wave height"),
                                (FIG07, "front", "max η in front of the wall (m)", "front wave height")):
        if not rows:
            continue
        if _sweep_fig(rows, key, xl, what, os.path.join(out_dir, name)):
            written.append(name)
        else:
            os.remove(os.path.join(out_dir, name))  # an empty plot would look like a result
            notes.append(f"{name} not drawn: no run has a {what}")

    L = [f"# Sweep: {len(rows)} flume runs", "", f"Runs folder: `{os.fspath(runs_dir)}`", "",
         "Heights are the maximum surface elevation above SWL; pressures are at the bottom probe of the wall; "
         "ratio = (design bottom pressure - still-water pressure at the wall foot) / Tanimoto p1.", ""]
    if rows:
        L += _md_table(
            ["run", "T (s)", "slope", "particles", "offshore η max (m)", "front η max (m)", "impulsive (kPa)",
             "standing (kPa)", "design (kPa)", "Tanimoto p1 (kPa)", "ratio", "wall time (s)"],
            [[r["run"], _fmt(r["period"], 1), _slope_label(r["slope"]), r["particles"] if r["particles"]
              is not None else "n/a", _fmt(r["offshore"], 3), _fmt(r["front"], 3), _kpa(r["impulsive"]),
              _kpa(r["standing"]), _kpa(r["design"]), _kpa(r["p1"]), _fmt(r["ratio"], 2),
              _fmt(r["wall_time"], 0)] for r in rows])
        L.append("")
    else:
        notes.append("no flume runs found: no figures")
    if written:
        L += ["## Figures", ""] + [f"![{n}]({n})" for n in written] + [""]
    if skipped:
        L += ["## Skipped", ""] + [f"- Skipped `{n}`: {why}" for n, why in skipped] + [""]
    if notes:
        L += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    with open(os.path.join(out_dir, "sweep.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(L))
    return written + ["sweep.md"]

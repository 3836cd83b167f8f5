"""Design-report figures and markdown for one flume run, and for a sweep of runs.

    write_report(run_dir, out_dir)        -> file names written (fig04/09/10/11, snapshot_impact, fig12
                                             when the run has a wall-force record, report.md)
    write_sweep_report(runs_dir, out_dir) -> file names written (fig06, fig07, sweep.md)

Inputs are the run folder's summary.json, probes.h5 (plus its /stabilized group) and particles.h5.
A short or failed run leaves nulls and gaps: every figure is drawn only when its data exist, and
report.md says what was missing instead of raising, so a report is always produced.
"""

from __future__ import annotations

import json
import math
import os

import h5py
import numpy as np

from . import force as wall_force

__all__ = ["write_report", "write_sweep_report"]

RHO, G = 1000.0, 9.81
DPI = 150
STAGE_KEYS = ("mean", "band_min", "band_max", "median")
GAUGE_ORDER = ("offshore", "x20", "x10", "front")
FIG04, FIG09, FIG10, FIG11, SNAP = ("fig04_bottom_pressure.png", "fig09_wave_heights.png",
                                     "fig10_profile.png", "fig11_profiles.png", "snapshot_impact.png")
FIG06, FIG07 = "fig06_pressure_vs_offshore.png", "fig07_pressure_vs_front.png"


# ---------------------------------------------------------------- small helpers
def _plt():
    import matplotlib
    matplotlib.use("Agg")  # headless: reports are made on cluster nodes without a display
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    plt = _plt()
    try:
        fig.savefig(path, dpi=DPI, bbox_inches="tight")
    finally:
        plt.close(fig)  # pyplot keeps every open figure alive otherwise


def _num(v):
    """Finite float or None: summary.json writes null for anything not reached, and NaN is no better."""
    if isinstance(v, bool) or v is None:
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _fmt(v, nd=2, scale=1.0):
    v = _num(v)
    return "n/a" if v is None else f"{v * scale:.{nd}f}"


def _kpa(v, nd=2):
    return _fmt(v, nd, 1e-3)


def _dict(v):
    return v if isinstance(v, dict) else {}


def _slope_label(s):
    if isinstance(s, str) and s.strip():
        return s.strip()
    v = _num(s)
    # the case file gives the slope as the run per metre of rise (30 -> 1/30)
    return "?" if v is None else (f"1/{v:g}" if v >= 1 else f"{v:g}")


def _slope_value(s):
    """Steepness as a number, for sorting: '1/30' -> 0.0333."""
    if isinstance(s, str) and "/" in s:
        a, _, b = s.partition("/")
        a, b = _num(a), _num(b)
        return a / b if a is not None and b else math.inf
    v = _num(s)
    return math.inf if v is None else (1.0 / v if v >= 1 else v)


def _load_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


# ---------------------------------------------------------------- reading one run
def _read_run(run_dir):
    """Everything the report needs from a run folder; `missing` collects what was not there."""
    from ..output.hdf5 import read_probes

    run = {"dir": os.fspath(run_dir), "summary": {}, "flume": {}, "probes": None, "stab": {},
           "missing": []}
    miss = run["missing"]
    sp = os.path.join(run_dir, "summary.json")
    try:
        run["summary"] = _dict(_load_json(sp))
    except (OSError, ValueError) as e:
        miss.append(f"summary.json ({e.__class__.__name__}: {e})")
    s = run["summary"]
    run["case"] = str(s.get("case") or os.path.basename(os.path.abspath(run_dir)))
    run["flume"] = _dict(s.get("flume"))
    if not run["flume"]:
        miss.append("flume summary (not a flume run, or the run ended before it was written)")

    pp = os.path.join(run_dir, "probes.h5")
    try:
        run["probes"] = read_probes(pp)
    except (OSError, KeyError) as e:
        miss.append(f"probes.h5 ({e.__class__.__name__}: {e})")
    else:
        try:
            with h5py.File(pp, "r") as f:
                g = f.get("stabilized")
                if isinstance(g, h5py.Group):
                    for name, sub in g.items():
                        if isinstance(sub, h5py.Group):
                            run["stab"][name] = {k: sub[k][()] for k in STAGE_KEYS
                                                 if isinstance(sub.get(k), h5py.Dataset)}
            run["force_stab"] = wall_force.read_stabilized(pp)
        except OSError as e:
            miss.append(f"stabilized series ({e})")
    run["particles"] = os.path.join(run_dir, "particles.h5")
    return run


def _probe_info(run):
    return {k: _dict(v) for k, v in _dict(run["flume"].get("probes")).items()}


def _bottom_probe(run):
    """'bottom' if there is one, else the lowest probe (by z, else summary order, else probes.h5 order)."""
    names = list(run["probes"]["pressure"]) if run["probes"] else []
    info = _probe_info(run)
    if "bottom" in names or (not names and "bottom" in info):
        return "bottom"
    with_z = [(z, n) for n, d in info.items() if (z := _num(d.get("z"))) is not None
              and (not names or n in names)]
    if with_z:
        return min(with_z)[1]
    cand = [n for n in info if not names or n in names] or names
    return cand[0] if cand else None


def _title(run, what):
    fl = run["flume"]
    sub = []
    if _num(fl.get("period")) is not None:
        sub.append(f"T = {_num(fl['period']):g} s")
    if fl.get("slope") is not None:
        sub.append(f"slope {_slope_label(fl.get('slope'))}")
    if _num(fl.get("l0")) is not None:
        sub.append(f"l0 = {_num(fl['l0']):g} m")
    return f"{run['case']}: {what}" + (f"\n{', '.join(sub)}" if sub else "")


def _series(t, a):
    """Common length of a time axis and one series (a killed writer can leave them unequal)."""
    a = np.asarray(a, dtype=float).reshape(-1)
    n = min(len(t), len(a))
    return np.asarray(t[:n], dtype=float), a[:n]


# ---------------------------------------------------------------- figures of one run
def _fig_bottom(run, path):
    if not run["probes"] or not run["probes"]["pressure"]:
        run["missing"].append("pressure probes: no bottom-pressure figure")
        return False
    name = _bottom_probe(run)
    t = run["probes"]["time"]
    info = _probe_info(run).get(name, {})
    stab = run["stab"].get(name, {})
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    tt, raw = _series(t, run["probes"]["pressure"][name])
    ax.plot(tt, raw / 1e3, color="0.65", lw=0.5, label="raw MPS")
    if "band_min" in stab and "band_max" in stab:
        n = min(len(tt), len(stab["band_min"]), len(stab["band_max"]))
        ax.fill_between(tt[:n], stab["band_min"][:n] / 1e3, stab["band_max"][:n] / 1e3,
                        color="tab:blue", alpha=0.25, lw=0, label="stage-1 band")
    if "mean" in stab:
        ax.plot(*_scaled(tt, stab["mean"]), color="tab:blue", lw=1.0, label="stage-1 mean")
    if "median" in stab:
        ax.plot(*_scaled(tt, stab["median"]), color="k", lw=2.2, label="stage-2 median")
    missing_stages = [k for k in STAGE_KEYS if k not in stab]
    notes = []
    if missing_stages:
        run["missing"].append(f"stabilized {'/'.join(missing_stages)} series of probe {name}")
        notes.append(f"no stabilized {'/'.join(missing_stages)} in probes.h5")

    ti = _num(run["flume"].get("impact_time"))
    if ti is not None:
        ax.axvline(ti, color="tab:red", ls="--", lw=1, label=f"impact t = {ti:.2f} s")
    else:
        notes.append("no impact time recorded")
    if notes:  # say so on the figure too: it may be read without the report
        ax.text(0.99, 0.02, "; ".join(notes), transform=ax.transAxes, ha="right", va="bottom",
                fontsize=8, color="tab:red")
    for key, colour, mk in (("impulsive", "tab:red", "v"), ("standing", "tab:green", "s")):
        pv, tv = _num(info.get(f"{key}_pa")), _num(info.get(f"{key}_t"))
        if pv is None or tv is None:
            continue
        ax.plot([tv], [pv / 1e3], mk, color=colour, ms=8, mec="k",
                label=f"{key} {pv / 1e3:.2f} kPa at {tv:.2f} s")
        ax.annotate(f"{key}\n{pv / 1e3:.2f} kPa", (tv, pv / 1e3), xytext=(8, 6),
                    textcoords="offset points", fontsize=8, color=colour)
    pd = _num(info.get("design_pa"))
    if pd is not None:
        ax.axhline(pd / 1e3, color="tab:purple", ls=":", lw=1.2, label=f"design {pd / 1e3:.2f} kPa")
    z = _num(info.get("z"))
    where = f"probe {name}" + (f", z = {z:.3f} m above the wall foot" if z is not None else "")
    ax.set(xlabel="time t (s)", ylabel="pressure p (kPa)",
           title=_title(run, f"pressure at the wall bottom ({where})"))
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.12 * (hi - lo))  # room for the peak labels
    ax.grid(alpha=0.3)
    # outside the axes: a legend inside would hide part of the record wherever the impact falls
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    _save(fig, path)
    return True


def _scaled(t, a):
    tt, aa = _series(t, a)
    return tt, aa / 1e3


def _fig_gauges(run, path):
    eta = run["probes"]["eta"] if run["probes"] else {}
    gauges = {k: _dict(v) for k, v in _dict(run["flume"].get("gauges")).items()}
    if not eta:
        run["missing"].append("wave gauges (no /eta series): no wave-height figure")
        return False
    # offshore first, towards the wall: the order the wave meets them
    known = [n for n in GAUGE_ORDER if n in gauges] + [n for n in gauges if n not in GAUGE_ORDER]
    known.sort(key=lambda n: -(_num(gauges[n].get("distance_from_wall")) or 0.0))
    names = [n for n in known if n in eta] or list(eta)
    absent = [n for n in known if n not in eta]
    if absent:
        run["missing"].append(f"eta series of gauge(s) {', '.join(absent)}")
    t = run["probes"]["time"]
    pts = []
    for n in names:
        d = _num(gauges.get(n, {}).get("distance_from_wall"))
        m = _num(gauges.get(n, {}).get("max_eta"))
        if m is None and len(eta[n]) and np.isfinite(eta[n]).any():
            m = float(np.nanmax(eta[n]))
        if d is not None and m is not None:
            pts.append((d, m, n))

    plt = _plt()
    if pts:
        fig, (ax, ax2) = plt.subplots(2, 1, figsize=(9, 6.5), gridspec_kw={"height_ratios": [3, 1.4]})
    else:
        fig, ax = plt.subplots(figsize=(9, 4.5))
    for n in names:
        d = _num(gauges.get(n, {}).get("distance_from_wall"))
        ax.plot(*_series(t, eta[n]), lw=1, label=n + (f" ({d:g} m from the wall)" if d is not None else ""))
    ti = _num(run["flume"].get("impact_time"))
    if ti is not None:
        ax.axvline(ti, color="tab:red", ls="--", lw=1, label=f"impact t = {ti:.2f} s")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set(xlabel="time t (s)", ylabel="surface elevation η above SWL (m)",
           title=_title(run, "wave gauges (shoaling towards the wall)"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if pts:
        d, m, _ = zip(*sorted(pts, reverse=True))
        ax2.plot(d, m, "o-", color="tab:blue")
        for di, mi, li in pts:
            ax2.annotate(f"{li}: {mi:.3f} m", (di, mi), xytext=(4, 4), textcoords="offset points", fontsize=8)
        ax2.invert_xaxis()  # the wall on the right, as the wave travels
        ax2.set(xlabel="distance from the wall (m)", ylabel="max η (m)")
        ax2.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, path)
    return True


def _profiles(run):
    """Valid profiles as (label, t, z, p[Pa]) arrays; entries without data are skipped."""
    out = []
    raw = run["flume"].get("profiles")
    for i, pr in enumerate(raw if isinstance(raw, list) else []):
        pr = _dict(pr)
        try:
            z = np.asarray(pr.get("z"), dtype=float).reshape(-1)
            p = np.asarray(pr.get("p"), dtype=float).reshape(-1)
        except (TypeError, ValueError):
            continue
        if z.size == 0 or z.size != p.size:
            continue
        out.append((str(pr.get("label") or f"profile {i + 1}"), _num(pr.get("t")), z, p))
    return out


def _wall_levels(run):
    fl = run["flume"]
    swl, foot = _num(fl.get("swl")), _num(fl.get("wall_foot"))
    z_swl = swl - foot if swl is not None and foot is not None else None
    a = _num(fl.get("incident_amplitude"))
    if a is None:
        a = _num(_dict(fl.get("tanimoto")).get("a_i"))
    h = _num(fl.get("inundation_depth"))
    if h is None:
        h = _num(_dict(fl.get("asakura")).get("h"))
    return z_swl, a, h


def _tanimoto_profile(z_swl, a):
    """Tanimoto: p1 = 2.2 rho g a_I up to SWL, linear to 0 at 3 a_I above SWL; (p[Pa], z) from the foot up."""
    p1 = 2.2 * RHO * G * a
    top = z_swl + 3.0 * a
    if top <= 0:
        return None  # the whole Tanimoto diagram lies below the wall foot
    if z_swl > 0:
        return np.array([p1, p1, 0.0]), np.array([0.0, z_swl, top])
    # wall foot above SWL: the diagram starts part way up its triangle
    return np.array([p1 * top / (3.0 * a), 0.0]), np.array([0.0, top])


def _reference_lines(ax, run, top_hint):
    """Design-formula profiles on a (p kPa, z m) axes; returns the highest z drawn."""
    z_swl, a, h = _wall_levels(run)
    top = top_hint
    if z_swl is not None and z_swl > 0:
        ax.plot([RHO * G * z_swl / 1e3, 0.0], [0.0, z_swl], color="tab:cyan", lw=1.3,
                label=f"hydrostatic, still water {z_swl:.2f} m")
    if h is not None and h > 0:
        for k, ls in ((2.2, "--"), (3.0, "-.")):
            # Asakura-type triangle: rho g k h at the foot, zero at k h
            ax.plot([RHO * G * k * h / 1e3, 0.0], [0.0, k * h], color="tab:orange", ls=ls, lw=1.3,
                    label=f"{k:g} × hydrostatic of h = {h:.3f} m")
            top = max(top, k * h)
    else:
        run["missing"].append("inundation depth h: no Asakura-type lines in fig10")
    if a is not None and a > 0 and z_swl is not None:
        tp = _tanimoto_profile(z_swl, a)
        if tp is not None:
            ax.plot(tp[0] / 1e3, tp[1], color="tab:green", lw=1.6,
                    label=f"Tanimoto, a_I = {a:.3f} m (p1 = {2.2 * RHO * G * a / 1e3:.2f} kPa)")
            top = max(top, float(tp[1].max()))
    else:
        run["missing"].append("incident amplitude a_I (or SWL/wall foot): no Tanimoto profile in fig10")
    if z_swl is not None and 0 <= z_swl <= top * 1.05:
        ax.axhline(z_swl, color="tab:blue", ls=":", lw=1, label=f"SWL (z = {z_swl:.2f} m)")
    return top


def _fig_profile(run, path):
    profs = _profiles(run)
    if not profs:
        run["missing"].append("pressure profiles: no profile figures (fig10, fig11)")
        return False
    ti = _num(run["flume"].get("impact_time"))
    # the impact + 1 s profile is listed first; prefer the time match when the times are known
    pick = profs[0]
    if ti is not None:
        timed = [p for p in profs if p[1] is not None]
        if timed:
            pick = min(timed, key=lambda p: abs(p[1] - (ti + 1.0)))
    label, t, z, p = pick
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 6))
    ax.plot(p / 1e3, z, "o-", color="k", ms=3, lw=2, label=f"MPS stage-2, {label}"
            + (f" (t = {t:.2f} s)" if t is not None else ""))
    top = _reference_lines(ax, run, float(np.nanmax(z)) if np.isfinite(z).any() else 1.0)
    ax.set_xlim(left=0)
    ax.set_ylim(0, top * 1.05)
    ax.set(xlabel="pressure p (kPa)", ylabel="height z above the wall foot (m)",
           title=_title(run, f"pressure along the wall, {label}"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    _save(fig, path)
    return True


def _fig_profiles(run, path):
    profs = _profiles(run)
    if not profs:
        return False  # already reported by _fig_profile
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 6))
    # colour by time so the evolution after impact reads at a glance
    ts = [p[1] for p in profs if p[1] is not None]
    lo, hi = (min(ts), max(ts)) if ts else (0.0, 1.0)
    cmap = plt.get_cmap("viridis")
    for i, (label, t, z, p) in enumerate(profs):
        frac = (t - lo) / (hi - lo) if t is not None and hi > lo else i / max(len(profs) - 1, 1)
        ax.plot(p / 1e3, z, "-", marker=".", ms=3, lw=1.4, color=cmap(0.9 * frac),
                label=label + (f" (t = {t:.2f} s)" if t is not None else ""))
    z_swl, _, _ = _wall_levels(run)
    if z_swl is not None and z_swl >= 0:
        ax.axhline(z_swl, color="tab:blue", ls=":", lw=1, label=f"SWL (z = {z_swl:.2f} m)")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.set(xlabel="pressure p (kPa)", ylabel="height z above the wall foot (m)",
           title=_title(run, "stage-2 pressure profiles along the wall"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    _save(fig, path)
    return True


def _fig_snapshot(run, path):
    miss = run["missing"]
    try:
        f = h5py.File(run["particles"], "r")
    except OSError as e:
        miss.append(f"particles.h5 ({e.__class__.__name__}): no snapshot figure")
        return False
    with f:
        snaps = f.get("snapshots")
        keys = sorted(snaps) if isinstance(snaps, h5py.Group) else []
        times = [_num(snaps[k].attrs.get("time")) for k in keys]
        keys = [k for k, t in zip(keys, times) if t is not None and all(n in snaps[k] for n in "xyp")
                and "kind" in snaps[k]]
        if not keys:
            miss.append("particle snapshots: no snapshot figure")
            return False
        ti = _num(run["flume"].get("impact_time"))
        if ti is not None:
            key = min(keys, key=lambda k: abs(float(snaps[k].attrs["time"]) - ti))
            why = f"nearest the impact at {ti:.2f} s"
        else:
            key = keys[-1]
            why = "last snapshot; no impact time"
            miss.append("impact time: snapshot figure shows the last snapshot")
        g = snaps[key]
        ts = float(g.attrs["time"])
        x, y, p, kind = (g[n][()] for n in ("x", "y", "p", "kind"))

    fl = run["flume"]
    wall_x = _num(fl.get("wall_x"))
    l0 = _num(fl.get("l0")) or _num((run["probes"] or {}).get("attrs", {}).get("l0"))
    if l0 is None and x.size > 1:
        l0 = float(np.median(np.diff(np.unique(np.round(x, 9))))) or None
    # the last ~3 m before the wall, plus the wall and dummy layers behind it; full height
    x_lo = wall_x - 3.0 if wall_x is not None else float(x.min())
    sel = x >= x_lo - (l0 or 0.0)
    x, y, p, kind = x[sel], y[sel], p[sel], kind[sel]
    x_hi = float(x.max()) if x.size else x_lo + 3.0
    pad = 0.5 * (l0 or 0.0)
    y_lo, y_hi = (float(y.min()), float(y.max())) if y.size else (0.0, 1.0)

    plt = _plt()
    width = x_hi - x_lo + 2 * pad
    height = y_hi - y_lo + 2 * pad
    fig, ax = plt.subplots(figsize=(8, max(3.0, min(10.0, 7.0 * height / max(width, 1e-9)))))
    ax.set_xlim(x_lo - pad, x_hi + pad)
    ax.set_ylim(y_lo - pad, y_hi + pad)
    ax.set_aspect("equal")
    ax.apply_aspect()
    # marker about one particle spacing across, so the water reads as a continuum at any zoom
    pos = ax.get_position()  # equal aspect: the same scale in x and y
    pts_per_m = pos.width * fig.get_figwidth() * 72 / max(width, 1e-9)
    s = max(0.3, ((l0 or width / 200) * pts_per_m) ** 2)
    solid = kind != 0
    ax.scatter(x[solid], y[solid], s=s, c=np.where(kind[solid] == 1, "0.45", "0.75"), marker="s",
               lw=0, label="wall (dark) / dummy (light)")
    fluid = kind == 0
    pk = p[fluid] / 1e3
    if pk.size and np.isfinite(pk).any():
        vmax = float(np.nanpercentile(pk, 99.5))  # a few MPS pressure spikes would wash out the scale
        vmin = min(0.0, float(np.nanmin(pk)))
        vmax = vmax if vmax > vmin else vmin + 1.0
        sc = ax.scatter(x[fluid], y[fluid], s=s, c=pk, cmap="viridis", vmin=vmin, vmax=vmax, lw=0,
                        marker="s")  # squares of side l0 tile the lattice; circles leave gaps
        ext = "max" if np.nanmax(pk) > vmax else "neither"
        fig.colorbar(sc, ax=ax, label="fluid pressure p (kPa)", extend=ext, shrink=0.8)
    else:
        miss.append("fluid particles in the snapshot window")
    if wall_x is not None:
        ax.axvline(wall_x, color="tab:red", lw=0.6, ls="--")
    ax.set(xlabel="x (m)", ylabel="y (m)",
           title=_title(run, f"particles at t = {ts:.3f} s ({why})"))
    _save(fig, path)
    return True


# ---------------------------------------------------------------- report.md
def _md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out


def _report_md(run, figures):
    s, fl = run["summary"], run["flume"]
    L = [f"# Tsunami wall pressure: {run['case']}", "",
         f"Run folder: `{run['dir']}`", ""]
    wall = _num(s.get("wall_time_s"))
    L += ["| run | |", "|---|---|",
          f"| case | {run['case']} |",
          f"| particles | {s.get('particles', 'n/a')} |",
          f"| ranks | {s.get('ranks', 'n/a')} |",
          f"| steps | {s.get('steps', 'n/a')} |",
          f"| end time (s) | {_fmt(s.get('end_time'), 3)} |",
          f"| wall time | {_fmt(wall, 1)} s" + (f" ({wall / 3600:.2f} h)" if wall else "") + " |"]
    if s.get("status") not in (None, "ok"):
        L.append(f"| status | {s.get('status')}: {s.get('error') or ''} |")
    if fl:
        for key, lab, nd in (("swl", "still-water level SWL (m)", 3), ("wall_x", "wall position x (m)", 3),
                             ("wall_foot", "bed height at the wall (m)", 3), ("period", "period T (s)", 2),
                             ("stroke", "piston stroke (m)", 3), ("l0", "particle spacing l0 (m)", 4)):
            L.append(f"| {lab} | {_fmt(fl.get(key), nd)} |")
        L.append(f"| beach slope | {_slope_label(fl.get('slope')) if fl.get('slope') is not None else 'n/a'} |")
    ti = _num(fl.get("impact_time"))
    L += ["", f"**Impact time:** {f'{ti:.3f} s' if ti is not None else 'not reached / not recorded'}", ""]

    info = _probe_info(run)
    if info:
        L += ["## Wall pressure probes", "",
              "z is the height above the wall foot; pressures in kPa, times in s.", ""]
        L += _md_table(
            ["probe", "z (m)", "impulsive (kPa)", "t (s)", "standing (kPa)", "t (s)", "design (kPa)"],
            [[n, _fmt(d.get("z"), 3), _kpa(d.get("impulsive_pa")), _fmt(d.get("impulsive_t"), 3),
              _kpa(d.get("standing_pa")), _fmt(d.get("standing_t"), 3), _kpa(d.get("design_pa"))]
             for n, d in info.items()])
        L.append("")
    else:
        run["missing"].append("probe peak values (flume.probes)")

    if fl:
        tn, asa = _dict(fl.get("tanimoto")), _dict(fl.get("asakura"))
        L += ["## Design formulas", ""]
        L += _md_table(["quantity", "value"], [
            ["incident amplitude a_I (m)", _fmt(fl.get("incident_amplitude"), 3)],
            ["inundation depth h (m)", _fmt(fl.get("inundation_depth"), 3)],
            ["Tanimoto p1 = 2.2 ρ g a_I (kPa)", _kpa(tn.get("p1_pa"))],
            ["Tanimoto run-up 3 a_I (m)", _fmt(tn.get("runup_m"), 3)],
            ["still-water pressure at the wall foot (kPa)", _kpa(tn.get("still_water_pa"))],
            ["ratio (design bottom − still-water pressure at the foot) / Tanimoto p1", _fmt(tn.get("ratio"), 2)],
            ["Asakura p0 (kPa)", _kpa(asa.get("p0_pa"))],
            ["ratio design bottom / Asakura p0", _fmt(asa.get("ratio"), 2)],
        ])
        L.append("")
        for key, what in (("incident_amplitude", "incident amplitude"), ("inundation_depth", "inundation depth")):
            if _num(fl.get(key)) is None:
                run["missing"].append(what)
        if _num(tn.get("p1_pa")) is None:
            run["missing"].append("Tanimoto p1")
        if _num(asa.get("p0_pa")) is None:
            run["missing"].append("Asakura p0")

    gauges = {k: _dict(v) for k, v in _dict(fl.get("gauges")).items()}
    if gauges:
        L += ["## Wave gauges", ""]
        L += _md_table(["gauge", "distance from wall (m)", "max η above SWL (m)", "t of max (s)"],
                       [[n, _fmt(d.get("distance_from_wall"), 2), _fmt(d.get("max_eta"), 3),
                         _fmt(d.get("t_max"), 3)]
                        for n, d in sorted(gauges.items(),
                                           key=lambda kv: -(_num(kv[1].get("distance_from_wall")) or 0))])
        L.append("")
    elif fl:
        run["missing"].append("gauge maxima (flume.gauges)")

    captions = {FIG04: "Bottom pressure: raw, stage-1 mean and band, stage-2 median",
                FIG09: "Surface elevation at the wave gauges and max η towards the wall",
                FIG10: "Pressure profile at impact + 1 s with design-formula profiles",
                FIG11: "Stage-2 pressure profiles after impact",
                SNAP: "Particles near the wall, fluid coloured by pressure",
                wall_force.FIG: "Force and overturning moment per metre on the far wall: raw, stage-1, stage-2"}
    L += wall_force.force_md(run)
    if figures:
        L += ["## Figures", ""]
        for name in figures:
            L += [f"![{captions[name]}]({name})", ""]
    if run["missing"]:
        seen = list(dict.fromkeys(run["missing"]))
        L += ["## Missing", "", "Missing from this run: " + "; ".join(seen) + ".", ""]
    return "\n".join(L)


def write_report(run_dir, out_dir) -> list[str]:
    """Figures and report.md for one run folder into out_dir (created); returns the file names written."""
    run = _read_run(run_dir)
    os.makedirs(out_dir, exist_ok=True)
    written = []
    for name, fn in ((FIG04, _fig_bottom), (FIG09, _fig_gauges), (FIG10, _fig_profile),
                     (FIG11, _fig_profiles), (SNAP, _fig_snapshot),
                     (wall_force.FIG, lambda r, path: wall_force.fig_force(r, path, _plt()))):
        try:
            ok = fn(run, os.path.join(out_dir, name))
        except Exception as e:  # noqa: BLE001 - one bad data set must not cost the whole report
            run["missing"].append(f"{name} could not be drawn ({e.__class__.__name__}: {e})")
            _plt().close("all")
            ok = False
        if ok:
            written.append(name)
    with open(os.path.join(out_dir, "report.md"), "w", encoding="utf-8") as f:
        f.write(_report_md(run, written))
    return written + ["report.md"]


# ---------------------------------------------------------------- sweep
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
    plt = _plt()
    from matplotlib.lines import Line2D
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
    handles = [Line2D([], [], ls="none", marker="o", color=c, mfc=c if k == "design" else "none",
                      label=f"{k} (bottom)") for k, c in colours.items()]
    handles.append(Line2D([], [], color="tab:green", label="Tanimoto p1 = 2.2 ρ g a"))
    handles += [Line2D([], [], ls="none", marker=markers[s], color="0.3", label=f"slope {s}") for s in slopes]
    ax.legend(handles=handles, fontsize=8, loc="upper left")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.set(xlabel=xlabel, ylabel="bottom pressure on the wall (kPa)",
           title=f"Sweep of {len(rows)} flume runs: bottom pressure vs {what}")
    ax.grid(alpha=0.3)
    _save(fig, path)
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

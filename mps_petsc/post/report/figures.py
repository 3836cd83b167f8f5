"""The time-series figures of one run's report: fig04 (the bottom pressure and its stabilization),
fig09 (the wave gauges); the profiles are profiles.py, the impact snapshot snapshot.py."""
from __future__ import annotations

import numpy as np

from .. import plotting
from .common import GAUGE_ORDER, STAGE_KEYS, _bottom_probe, _dict, _num, _probe_info, _scaled, _series, _title

FIG04, FIG09 = "fig04_bottom_pressure.png", "fig09_wave_heights.png"


def _fig_bottom(run, path):
    if not run["probes"] or not run["probes"]["pressure"]:
        run["missing"].append("pressure probes: no bottom-pressure figure")
        return False
    name = _bottom_probe(run)
    t = run["probes"]["time"]
    info = _probe_info(run).get(name, {})
    stab = run["stab"].get(name, {})
    plt = plotting.pyplot()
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
    plotting.save(fig, path)
    return True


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

    plt = plotting.pyplot()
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
    plotting.save(fig, path)
    return True

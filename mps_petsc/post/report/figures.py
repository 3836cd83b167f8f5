"""The figures of one run's report (fig04, fig09-fig11, the impact snapshot)."""
from __future__ import annotations

import h5py
import numpy as np

from .. import plotting
from .common import G, GAUGE_ORDER, RHO, STAGE_KEYS, _bottom_probe, _dict, _num, _probe_info, _scaled, _series, _title

FIG04, FIG09, FIG10, FIG11, SNAP = ("fig04_bottom_pressure.png", "fig09_wave_heights.png",
                                     "fig10_profile.png", "fig11_profiles.png", "snapshot_impact.png")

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
    plt = plotting.pyplot()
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
    plotting.save(fig, path)
    return True


def _fig_profiles(run, path):
    profs = _profiles(run)
    if not profs:
        return False  # already reported by _fig_profile
    plt = plotting.pyplot()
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
    plotting.save(fig, path)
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

    plt = plotting.pyplot()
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
    plotting.save(fig, path)
    return True

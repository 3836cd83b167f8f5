"""The wall-pressure profiles of one run's report: fig10 (at impact + 1 s, with the design formulas'
profiles) and fig11 (every profile, coloured by time)."""
from __future__ import annotations

import numpy as np

from .. import plotting
from .common import G, RHO, _dict, _num, _title

FIG10, FIG11 = "fig10_profile.png", "fig11_profiles.png"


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

"""The far wall's force record (probes.wall_force): the seed's two-stage stabilization applied to the
force and the overturning moment as it is applied to each wall pressure probe, the summary's
`wall_force` object, and the report's figure and lines.

After a run (rank 0): /force_stabilized/<Fx|moment>/{mean, band_min, band_max, median} in probes.h5
beside /force/<Fx|moment>; summary.json `wall_force`: per record the raw maximum (and its time), the
stage-2 maximum and, when the flume found an impact, the impulsive / standing split of the stage-2 record
with the bottom probe's impact time, as for the pressures; beside them Tanimoto's and Asakura's force and
moment for the run's own incident amplitude and inundation depth (the flume analysis), and the design
record's ratio to each.
"""
import h5py
import numpy as np

from . import formulas, stabilization
from ..output.probes import FORCE_NAMES, FORCE_UNITS, read_probes

GROUP = "force_stabilized"
STAGES = ("mean", "band_min", "band_max", "median")
FIG = "fig12_wall_force.png"
LABELS = {"Fx": ("force per metre F", "kN/m"), "moment": ("overturning moment per metre M", "kN m/m")}


def _peak(t, a):
    if a.size == 0:
        return None, None
    k = int(np.argmax(a))
    return float(a[k]), float(t[k])


def formula_loads(flume, still_depth, rho, g):
    """{"tanimoto": ..., "asakura": ...}: each formula's force (N/m) and moment about the wall foot
    (N m/m), for the incident amplitude a_I and the inundation depth h the flume analysis measured.
    Tanimoto's is its excess profile plus the still water's hydrostatic load (still_depth of water at the
    wall), so that it compares with the MPS wall's whole load; a formula without its input is left out."""
    out = {}
    a = (flume or {}).get("incident_amplitude")
    if a:
        h = still_depth
        out["tanimoto"] = {"a_i": a, "still_depth": h,
                           "Fx": formulas.tanimoto_force(a, h, rho, g) + rho * g * h * h / 2,
                           "moment": formulas.tanimoto_moment(a, h, rho, g) + rho * g * h ** 3 / 6}
    h = (flume or {}).get("inundation_depth")
    if h:
        out["asakura"] = {"h": h, "Fx": formulas.asakura_force(h, rho, g), "moment": formulas.asakura_moment(h, rho, g)}
    return out


def analyze_force(probes_path, case, face, foot, impact=None, flume=None):
    """Stabilize /force/* into /force_stabilized/* (replacing an earlier segment's) and return the
    summary's `wall_force` object. A record too short or not uniform for the stabilization keeps its
    raw maximum and says why it has no stage-2 one. flume: the summary's flume analysis, for the
    formulas' loads."""
    st = case["stabilization"]
    d = read_probes(probes_path)
    t, rec = d["time"], d["force"]
    out = {"wall_x": face, "wall_foot": foot, "impact_time": impact}
    if rec is None:
        return out
    with h5py.File(probes_path, "a") as f:
        if GROUP in f:
            del f[GROUP]
        grp = f.create_group(GROUP, track_order=True)
        for name in FORCE_NAMES:
            a = rec[name]
            entry = {"unit": FORCE_UNITS[name]}
            entry["max"], entry["t_max"] = _peak(t, a)
            try:
                r = stabilization.stabilize(t, a, st["half_width"], st["median_window"])
            except ValueError as e:
                entry.update(stabilized_max=None, stabilized_t=None, not_stabilized=str(e))
                out[name] = entry
                continue
            g = grp.create_group(name)
            for k in STAGES:
                g.create_dataset(k, data=r[k])
            g.attrs["units"] = FORCE_UNITS[name]
            entry["stabilized_max"], entry["stabilized_t"] = _peak(t, r["median"])
            if impact is not None:
                s = stabilization.split(t, r["median"], impact, st["impulsive_window"])
                entry.update(impulsive=s["impulsive_pa"], impulsive_t=s["impulsive_t"],
                             standing=s["standing_pa"], standing_t=s["standing_t"], design=s["design_pa"])
            out[name] = entry
    if flume:
        ph = case["physics"]
        still = max(case["scene"]["depth"] - foot, 0.0)
        out["formulas"] = formula_loads(flume, still, ph["rho"], ph["g"])
        for f in out["formulas"].values():
            for name in FORCE_NAMES:
                design = (out.get(name) or {}).get("design")
                f[f"ratio_{name}"] = design / f[name] if design is not None and f[name] > 0 else None
    return out


def read_stabilized(probes_path):
    """{name: {stage: array}} from /force_stabilized (empty when there is none)."""
    out = {}
    with h5py.File(probes_path, "r") as f:
        g = f.get(GROUP)
        if isinstance(g, h5py.Group):
            for name, sub in g.items():
                if isinstance(sub, h5py.Group):
                    out[name] = {k: sub[k][()] for k in STAGES if isinstance(sub.get(k), h5py.Dataset)}
    return out


def fig_force(run, path, plt):
    """Raw record, stage-1 mean and band, stage-2 median of F and M; False (nothing drawn) when the run
    has no force record."""
    force = (run["probes"] or {}).get("force")
    if not force:
        return False
    t = run["probes"]["time"]
    stab = run.get("force_stab", {})
    info = run["summary"].get("wall_force") if isinstance(run["summary"].get("wall_force"), dict) else {}
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for ax, name in zip(axes, FORCE_NAMES):
        what, unit = LABELS[name]
        n = min(t.size, force[name].size)
        ax.plot(t[:n], force[name][:n] / 1e3, color="0.65", lw=0.5, label="raw MPS")
        s = stab.get(name, {})
        if "band_min" in s and "band_max" in s:
            ax.fill_between(t[:n], s["band_min"][:n] / 1e3, s["band_max"][:n] / 1e3, color="tab:blue",
                            alpha=0.25, lw=0, label="stage-1 band")
        if "mean" in s:
            ax.plot(t[:n], s["mean"][:n] / 1e3, color="tab:blue", lw=1.0, label="stage-1 mean")
        if "median" in s:
            ax.plot(t[:n], s["median"][:n] / 1e3, color="k", lw=2.0, label="stage-2 median")
        impact = info.get("impact_time")
        if impact is not None:
            ax.axvline(impact, color="tab:red", ls="--", lw=1, label=f"impact t = {impact:.2f} s")
        peak = (info.get(name) or {}).get("stabilized_max")
        if peak is not None:
            ax.axhline(peak / 1e3, color="tab:purple", ls=":", lw=1.2, label=f"stage-2 max {peak / 1e3:.3g} {unit}")
        ax.set(ylabel=f"{what} ({unit})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    foot = info.get("wall_foot")
    where = f"far wall at x = {info['wall_x']:g} m" if info.get("wall_x") is not None else "far wall"
    axes[0].set_title(f"{run['case']}: wall force and moment about the foot ({where}"
                      + (f", foot at y = {foot:.3g} m)" if foot is not None else ")"))
    axes[1].set(xlabel="time t (s)")
    fig.tight_layout()
    try:
        fig.savefig(path, dpi=150, bbox_inches="tight")
    finally:
        plt.close(fig)
    return True


def _kilo(v, nd=3):
    return "n/a" if v is None else f"{v / 1e3:.{nd}f}"


def _ratio(v):
    return "n/a" if v is None else f"{v:.2f}"


def _t(v):
    return "n/a" if v is None else f"{v:.3f}"


def force_md(run):
    """report.md lines on the wall force and the collision's impulse at walls ([] when neither is there)."""
    s = run["summary"]
    info = s.get("wall_force") if isinstance(s.get("wall_force"), dict) else None
    L = []
    if info:
        L += ["## Wall force", "",
              "Per metre of wall, integrated from the wall particles' pressure over the far wall above its foot; "
              "moment about the foot.", "",
              "| record | raw max | t (s) | stage-2 max | t (s) | impulsive | standing | design |",
              "|---|---|---|---|---|---|---|---|"]
        for name in FORCE_NAMES:
            e = info.get(name) or {}
            unit = LABELS[name][1]
            L.append(f"| {name} ({unit}) | {_kilo(e.get('max'))} | {_t(e.get('t_max'))} | "
                     f"{_kilo(e.get('stabilized_max'))} | {_t(e.get('stabilized_t'))} | {_kilo(e.get('impulsive'))} | "
                     f"{_kilo(e.get('standing'))} | {_kilo(e.get('design'))} |")
        L.append("")
        forms = info.get("formulas") or {}
        if forms:
            L += ["| design formula | input | Fx (kN/m) | moment (kN m/m) | design / formula: Fx | moment |",
                  "|---|---|---|---|---|---|"]
            for key, label, inp in (("tanimoto", "Tanimoto et al. (1984), with the still water",
                                     lambda f: f"a_I = {f['a_i']:.3g} m, still depth {f['still_depth']:.3g} m"),
                                    ("asakura", "Asakura et al. (2000)",
                                     lambda f: f"h = {f['h']:.3g} m (the front gauge's largest depth, its reflection in)")):
                f = forms.get(key)
                if f:
                    L.append(f"| {label} | {inp(f)} | {_kilo(f['Fx'])} | {_kilo(f['moment'])} | "
                             f"{_ratio(f.get('ratio_Fx'))} | {_ratio(f.get('ratio_moment'))} |")
            L.append("")
    j = s.get("collision_wall_impulse_Ns_per_m")
    if isinstance(j, list) and len(j) == 2:
        L += [f"Collision model at walls over the run: impulse ({j[0]:.4g}, {j[1]:.4g}) N s/m taken from the "
              "water (x, y), a load no pressure probe or wall force sees.", ""]
    r = s.get("wall_returns")
    if isinstance(r, dict) and r.get("count"):
        jr = r["impulse_Ns_per_m"]
        L += [f"Water put back out of the walls over the run: {r['count']} particles, impulse ({jr[0]:.4g}, "
              f"{jr[1]:.4g}) N s/m taken from the water (x, y), likewise unseen by the probes.", ""]
    c = s.get("close_pairs")
    if isinstance(c, dict) and c.get("count"):
        L += [f"Overlapping water particles opened before the pressure solve: {c['count']} moves, "
              f"{c['mean_shift_l0']:.3g} l0 on average (collision.min_separation).", ""]
    return L

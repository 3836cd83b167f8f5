"""After a flume run (rank 0): the seed's two-stage stabilization of every wall probe, the
impulsive / standing-wave split, wave heights at the gauges, and the design formulas beside them.

Definitions (Takanashi et al., *Study of tsunami force by the stabilized MPS method*):
- impact: the first time the stage-2 bottom pressure rises above its initial level by
  max(rho g l0, 5% of its range) — a dry wall foot (1/30) starts at 0, a wet one (1/50) at its
  still-water pressure;
- settled level of a gauge over the flat bed: its mean elevation from SETTLE_START s to SETTLE_MARGIN s
  before the piston's wave can reach it (its leading edge travels at sqrt(g h)): where the still
  water's surface settled, which a lattice start leaves a fraction of l0 below the nominal level. Over
  the beach the wave's arrival is not bounded so simply, and no settled level is given;
- incident amplitude a_I: the largest elevation at `offshore` above its settled level, before the wave
  reflected at the wall can return to it (impact + distance / sqrt(g (h + a)));
- inundation depth h: the largest water depth at `front` (0.02 m from the wall);
- Tanimoto compares the excess over the still-water pressure at the wall foot with p1 = 2.2 rho g a_I;
  Asakura compares the bottom design pressure with 3 rho g h.
"""

import h5py
import numpy as np

from . import formulas, stabilization
from ..output.probes import read_probes


SETTLE_START, SETTLE_MARGIN, SETTLE_MIN = 0.5, 0.5, 1.0   # s: the settled level's window, and its shortest


def settled_level(t, eta, x, flat_length, depth, g):
    """Mean elevation of a gauge at x (m from the piston at rest) over its settled window; None off the
    flat bed or for a window shorter than SETTLE_MIN."""
    if x > flat_length:
        return None
    end = x / np.sqrt(g * depth) - SETTLE_MARGIN
    m = (t >= SETTLE_START) & (t <= end)
    if not m.any() or min(end, t[-1]) - SETTLE_START < SETTLE_MIN:
        return None
    return float(np.mean(eta[m]))


def _impulsive_raw(t, raw, median, impact, st):
    """The impulsive window's raw peak, the duration of its excess over the stage-2 record (the width
    at half the excess's peak) and the share of a half-sine pulse of that duration the two stages keep."""
    end = impact + st["impulsive_window"]
    window = (t >= impact) & (t <= end)
    peak = float(np.max(raw[window])) if window.any() else None
    _, width = stabilization.peak_width(t, raw - median, impact, end)
    keep = stabilization.retention(width, stabilization.time_step(t), st["half_width"], st["median_window"]) \
        if width else None
    return {"impulsive_raw_pa": peak, "impulsive_width_s": width, "filter_retention": keep}


def _at(t, series, when):
    return float(series[int(np.argmin(np.abs(t - when)))])


def analyze(probes_path, scene, case, pressure_info, gauge_info):
    """Writes /stabilized/<probe>/{mean,band_min,band_max,median} into probes.h5 and returns the
    summary's `flume` object."""
    st = case["stabilization"]
    rho, g = case["physics"]["rho"], case["physics"]["g"]
    d = read_probes(probes_path)
    t = d["time"]
    out = {"swl": scene.still_water, "wall_x": scene.length, "wall_foot": scene.wall_foot,
           "slope": f"1/{scene.slope:g}", "l0": scene.l0, "impact_time": None, "probes": {},
           "profiles": [], "gauges": {}, "incident_amplitude": None, "inundation_depth": None,
           "tanimoto": None, "asakura": None}
    w = case["wavemaker"]
    if w["kind"] in ("piston", "regular"):
        out.update(period=w["period"], stroke=w["stroke"])
    elif w["kind"] == "solitary":
        out.update(solitary_height=w["height"])
    if t.size < 3:
        return out
    medians = {}
    with h5py.File(probes_path, "a") as f:
        grp = f.require_group("stabilized")
        for name, series in d["pressure"].items():
            r = stabilization.stabilize(t, series, st["half_width"], st["median_window"])
            g_probe = grp.require_group(name)
            for k, v in r.items():
                if k in g_probe:
                    del g_probe[k]
                g_probe.create_dataset(k, data=v)
            medians[name] = r["median"]

    bottom = medians.get("bottom")
    if bottom is not None:
        level = stabilization.initial_level(t, bottom)
        threshold = max(rho * g * scene.l0, 0.05 * (float(bottom.max()) - level))
        out["impact_time"] = stabilization.impact_time(t, bottom, threshold)
    impact = out["impact_time"]
    z = {p["name"]: p.get("z") for p in pressure_info}
    for name, med in medians.items():
        s = stabilization.split(t, med, impact, st["impulsive_window"]) if impact is not None else \
            {"impulsive_pa": None, "impulsive_t": None, "standing_pa": None, "standing_t": None,
             "design_pa": float(med.max())}
        if impact is not None:
            s.update(_impulsive_raw(t, d["pressure"][name], med, impact, st))
        out["probes"][name] = {"z": z.get(name), **s}

    wall = [n for n in medians if z.get(n) is not None]
    wall.sort(key=lambda n: z[n])
    if impact is not None and wall:
        times = [impact + 1.0] + [impact + 0.5 * k for k in range(1, 1 + int((t[-1] - impact) / 0.5))]
        for when in times:
            if when <= t[-1] + 1e-9:
                out["profiles"].append({"label": f"impact + {when - impact:.1f} s", "t": when,
                                        "z": [z[n] for n in wall], "p": [_at(t, medians[n], when) for n in wall]})

    for gi in gauge_info:
        name = gi["name"]
        eta = d["eta"][name]
        k = int(np.argmax(eta))
        settled = settled_level(t, eta, gi["x"], scene.flat, scene.depth, g) if w["kind"] != "none" else None
        out["gauges"][name] = {"distance_from_wall": gi.get("distance_from_wall"), "x": gi["x"],
                               "max_eta": float(eta[k]), "t_max": float(t[k]), "settled_eta": settled,
                               "max_eta_settled": float(eta[k]) - settled if settled is not None else None}
    if "offshore" in d["eta"]:
        settled = out["gauges"]["offshore"]["settled_eta"] or 0.0
        out["incident_amplitude"] = formulas.incident_amplitude(
            t, d["eta"]["offshore"] - settled, impact, out["gauges"]["offshore"]["distance_from_wall"], scene.depth, g)
    if "front" in d["eta"]:
        bed = float(scene.bed_height(out["gauges"]["front"]["x"]))
        out["inundation_depth"] = max(float((d["eta"]["front"] + scene.still_water - bed).max()), 0.0)

    design = out["probes"].get("bottom", {}).get("design_pa")
    still = rho * g * max(scene.still_water - scene.wall_foot, 0.0)
    a_i = out["incident_amplitude"]
    if a_i:
        p1 = float(formulas.tanimoto_profile(0.0, a_i, rho, g))
        out["tanimoto"] = {"a_i": a_i, "p1_pa": p1, "runup_m": formulas.tanimoto_runup(a_i),
                           "ratio": (design - still) / p1 if design is not None else None,
                           "still_water_pa": still}
    h = out["inundation_depth"]
    if h:
        p0 = float(formulas.asakura_profile(0.0, h, rho, g))
        out["asakura"] = {"h": h, "p0_pa": p0, "ratio": design / p0 if design is not None else None}
    return out

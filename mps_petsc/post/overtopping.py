"""Overtopping: the water a flume's wall let over its top, as the basin behind the wall caught it
(probes.h5 /overtopping, m^3 per metre of wall; measure/probes.py)."""
import numpy as np

from ..output.probes import read_probes


def analyze_overtopping(path, l0, basin_length):
    """summary.json's `overtopping`: the basin's volume at the end and at its largest, the particles
    it holds, the first time water reached it, and the largest rate over 0.1 s windows."""
    d = read_probes(path)
    t, v = d["time"], d["overtopping"]
    if v is None or v.size == 0:
        return None
    wet = np.flatnonzero(v > 0)
    rate = None
    if t.size > 1:
        k = max(1, int(round(0.1 / max(t[1] - t[0], 1e-12))))
        if v.size > k:
            rate = float(np.max((v[k:] - v[:-k]) / (t[k:] - t[:-k])))
    return {"volume_m3_per_m": float(v[-1]), "max_volume_m3_per_m": float(v.max()),
            "particles": int(round(v[-1] / (l0 * l0))), "first_time": float(t[wet[0]]) if wet.size else None,
            "max_rate_m3_per_m_s": rate, "basin_length_m": float(basin_length)}


def overtopping_md(run):
    """report.md lines on the overtopping ([] when the flume has no basin)."""
    o = run["summary"].get("overtopping")
    if not isinstance(o, dict):
        return []
    if o.get("first_time") is None:
        return ["## Overtopping", "", f"No water reached the {o['basin_length_m']:g} m basin behind the wall.", ""]
    rate = o.get("max_rate_m3_per_m_s")
    return ["## Overtopping", "",
            f"Water over the wall into the {o['basin_length_m']:g} m basin behind it: first at "
            f"t = {o['first_time']:.3f} s, {o['volume_m3_per_m']:.4g} m³ per metre of wall at the end "
            f"({o['particles']} particles)" + (f", at most {rate:.3g} m³/m/s over 0.1 s" if rate else "") + ".", ""]

"""The error measures: each scenario's errors against its reference (rho g h, Martin & Moyce, the
sweep's finest run) and the primary error its Pareto front is drawn on."""
import math
import os

import numpy as np

from ... import data
from ...case.load import load_case
from ...output.probes import read_probes
from ...post.validation import front_errors, load_martin_moyce, wall_force_error
from ...scene.build import make_scene
from .scenarios import A

MARTIN_MOYCE = data.path("martin_moyce_1952.csv")
MM_SPEED = 1.35    # Martin & Moyce front speed dZ/dT over 2 <= Z <= 3.5
HYDRO_AFTER = 0.5  # s: the hydrostatic average starts after the start-up transient
# the error each scenario's Pareto front is drawn on
PRIMARY = {"hydrostatic": ("|hydro_err|", "|wall force / (rho g h^2 / 2) - 1|"),
           "dam_break": ("front_z_err", "mean |Z - Z_MM| / Z_MM, T <= 3"),
           "flume": ("max |impulsive, standing vs finest|", "max |p / p_finest - 1| (bottom)")}


def measure(row, out, summary, case_path):
    """Each scenario's own errors (before the finest-run comparisons, which need every row)."""
    probes = os.path.join(out, "probes.h5")
    try:
        if row["scenario"] == "hydrostatic":
            case = load_case(case_path, [f"particles.l0={row['l0']!r}"])
            h = make_scene(case).fluid_height
            rho_g_h = case["physics"]["rho"] * case["physics"]["g"] * h
            # the side wall's force, rho g h^2 / 2 per metre (the floor probe averages over 4 l0 and reads low)
            row["hydro_err"] = wall_force_error(probes, rho_g_h * h / 2, after=HYDRO_AFTER)
        elif row["scenario"] == "dam_break":
            speed, err = front_errors(probes, A, load_martin_moyce(MARTIN_MOYCE))
            row.update(front_speed=speed, front_speed_err=speed / MM_SPEED - 1, front_z_err=err)
            d = read_probes(probes)
            row["_front"] = (d["time"] * math.sqrt(2 * 9.81 / A), d["front"] / A)
        elif row["scenario"] == "flume":
            b, fl = summary["probes"].get("bottom", {}), summary.get("flume") or {}
            row.update(impact_t=summary.get("impact_time"), impulsive_pa=b.get("impulsive_pa"),
                       standing_pa=b.get("standing_pa"), tanimoto_ratio=(fl.get("tanimoto") or {}).get("ratio"))
            if row["impact_t"] is None:
                row["note"] = "no impact on the wall before the end"
    except (ValueError, KeyError, TypeError, OSError, np.linalg.LinAlgError) as e:
        row["note"] = f"no error measured: {type(e).__name__}: {e}"
    return row


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _fineness(row):
    """Sort key: the finest run is the smallest l0, then dt, then the tightest rtol."""
    return (row["l0"], row["dt"], row["rtol"], -row["re_laplacian"])


def compare_to_finest(rows):
    """Per scenario: the finest ok run is the reference; the others' distance to it; the primary error."""
    mm_T = None
    for name in {r["scenario"] for r in rows}:
        mine = [r for r in rows if r["scenario"] == name and r.get("status") == "ok"]
        ref = min(mine, key=_fineness) if mine and name in ("dam_break", "flume") else None
        if ref is not None:
            ref["reference"] = "yes"
        for r in mine:
            if name == "dam_break" and ref.get("_front") and r.get("_front"):
                if mm_T is None:
                    T, _ = load_martin_moyce(MARTIN_MOYCE)
                    mm_T = T[T <= 3]
                z = np.interp(mm_T, *r["_front"])
                z_ref = np.interp(mm_T, *ref["_front"])
                r["front_vs_finest"] = float(np.mean(np.abs(z - z_ref) / z_ref))
            if name == "flume" and r is not ref:
                for k in ("impulsive_pa", "standing_pa"):
                    if _finite(r.get(k)) and _finite(ref.get(k)) and ref[k] > 0:
                        r[k.replace("_pa", "_vs_finest")] = r[k] / ref[k] - 1
    for r in rows:
        r["error"] = primary_error(r)
    return rows


def primary_error(r):
    if r.get("status") != "ok":
        return None
    if r["scenario"] == "hydrostatic":
        return abs(r["hydro_err"]) if _finite(r.get("hydro_err")) else None
    if r["scenario"] == "dam_break":
        return r.get("front_z_err") if _finite(r.get("front_z_err")) else None
    if r["scenario"] == "flume":
        v = [abs(r[k]) for k in ("impulsive_vs_finest", "standing_vs_finest") if _finite(r.get(k))]
        return max(v) if len(v) == 2 else None
    return None

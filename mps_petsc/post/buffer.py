"""A buffered wall: the load that reaches the frame through rubber pads, from a run's wall force.

The wall face is a rigid panel of mass m per m^2 on rubber pads (a spring-dashpot of stiffness k per
m^2 and damping ratio zeta) against its frame, which is taken as rigid: a single degree of freedom
driven by the water's force. The seed paper (Takanashi et al., *Study of tsunami force by the
stabilized MPS method*) proposes pads of 2-10 mm after the collision tests of Kajita et al. (2003),
where a 2 mm pad cut the impact force of two 300 kg steel bodies several times over. Per metre of wall
the face's mass and the pads' stiffness both scale with the face height, so the transmitted force
F_t = k x + c x' over the applied force F depends only on the natural frequency and zeta.

Pad stiffness: a square pad of side a and thickness t bonded to both faces, in compression.
Young's modulus from the Shore A hardness (Gent 1958: E = 0.0981 (56 + 7.62336 S) /
(0.137505 (254 - 2.54 S)) MPa); the bonded pad's compression modulus E_c = E (1 + 2 kappa S_f^2) with
the shape factor S_f = a / (4 t) (Gent & Lindley 1959; kappa = 0.6 near 60 Shore A, as elastomeric
bearing design takes it), in series with the rubber's bulk modulus (2 GPa), which bounds the thin pads;
k = E_c phi / t with phi the pads' share of the face area.

The response is integrated exactly for a load linear between samples (the state's map over one
interval is the exponential of the augmented system, scaling and squaring), so the answer does not
depend on how the record's step compares with the pad's natural period.
"""
import math

import numpy as np

from . import stabilization

BULK_MODULUS = 2.0e9   # Pa, rubber
KAPPA = 0.6            # Gent & Lindley's correction near 60 Shore A

# defaults, stated in the README: a 0.3 m concrete face (2400 kg/m^3), pads 0.2 m square of 60 Shore A
# covering 10 % of the face, 5 % of critical damping
DEFAULTS = {"face_mass": 720.0, "pad_size": 0.2, "hardness": 60.0, "area_ratio": 0.1, "damping": 0.05}
PAD_THICKNESSES = (0.002, 0.005, 0.010)   # m: the seed paper's 2-10 mm


def young_modulus(shore_a):
    """Rubber's Young's modulus (Pa) from its Shore A hardness (Gent 1958), for 20-80 Shore A."""
    s = shore_a
    return 0.0981e6 * (56.0 + 7.62336 * s) / (0.137505 * (254.0 - 2.54 * s))


def pad_stiffness(thickness, pad_size, hardness, area_ratio):
    """Stiffness per m^2 of face (N/m per m^2) of bonded square pads in compression."""
    shape = pad_size / (4.0 * thickness)
    ec = young_modulus(hardness) * (1.0 + 2.0 * KAPPA * shape * shape)
    ec = 1.0 / (1.0 / ec + 1.0 / BULK_MODULUS)
    return ec * area_ratio / thickness


def natural_period(stiffness, face_mass):
    return 2.0 * math.pi * math.sqrt(face_mass / stiffness)


def _expm(a):
    """exp(a) of a small matrix: scaling and squaring of a Taylor series (to rounding)."""
    norm = np.abs(a).sum(axis=1).max()
    s = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0 else 0
    b = a / 2.0 ** s
    term, out = np.eye(a.shape[0]), np.eye(a.shape[0])
    for k in range(1, 30):
        term = term @ b / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def response(t, force, period, zeta):
    """Transmitted force of the pads (F_t = k x + c x', same units as force) for the applied force
    record, the face at rest at the first sample: exact for a load linear between samples.
    The record must be uniform (ValueError naming the problem, as the stabilization's).
    Returns (F transmitted, spring force k x) at the record's samples."""
    f = np.asarray(force, float)
    dt = stabilization.time_step(t)
    w = 2.0 * math.pi / period
    # per unit mass: y = m x, y'' + 2 zeta w y' + w^2 y = F; state (y, y', F, F'), F' constant per interval
    a = np.array([[0.0, 1.0, 0.0, 0.0], [-w * w, -2 * zeta * w, 1.0, 0.0], [0, 0, 0, 1.0], [0, 0, 0, 0]])
    step = _expm(a * dt)[:2]
    y = np.zeros((f.size, 2))
    slope = np.diff(f) / dt
    for i in range(f.size - 1):
        y[i + 1] = step @ np.array([y[i, 0], y[i, 1], f[i], slope[i]])
    spring = w * w * y[:, 0]
    return spring + 2 * zeta * w * y[:, 1], spring


def _stage2(t, f, half_width, median_window, impact, impulsive_window):
    """{stage2_max, standing} of a record: the largest stage-2 median and, with the impact time, the
    standing load as the stabilization splits it (the report's wall-force table uses the same)."""
    median = stabilization.stabilize(t, f, half_width, median_window)["median"]
    out = {"stage2_max": float(median.max())}
    if impact is not None:
        out["standing"] = stabilization.split(t, median, impact, impulsive_window)["standing_pa"]
    return out


def buffer_table(t, force, thicknesses, impact=None, impulsive_window=0.5,
                 half_width=stabilization.AVERAGE_HALF_WIDTH, median_window=stabilization.MEDIAN_WINDOW, **kw):
    """For each pad thickness: natural period, the transmitted record, peak applied and transmitted
    force and their ratio; with the impact time, the peaks in the impulsive window after it and the
    standing loads of the seed's split; the largest stage-2 loads (absent when the record is too short
    for the stabilization). The record must be uniform (a run's probe rows are)."""
    p = {**DEFAULTS, **kw}
    t, f = np.asarray(t, float), np.asarray(force, float)
    try:
        applied = _stage2(t, f, half_width, median_window, impact, impulsive_window)
    except ValueError:
        applied = None   # too short for the stabilization: the raw peaks stand alone
    window = (t >= impact) & (t <= impact + impulsive_window) if impact is not None else np.zeros(t.size, bool)
    rows = []
    for th in thicknesses:
        k = pad_stiffness(th, p["pad_size"], p["hardness"], p["area_ratio"])
        tn = natural_period(k, p["face_mass"])
        ft, _ = response(t, f, tn, p["damping"])
        row = {"thickness_m": th, "stiffness_N_per_m3": k, "natural_period_s": tn,
               "peak_applied": float(f.max()), "peak_transmitted": float(ft.max()), "transmitted": ft}
        row["ratio"] = row["peak_transmitted"] / row["peak_applied"] if row["peak_applied"] > 0 else None
        if window.any():
            row["impulsive_applied"] = float(f[window].max())
            row["impulsive_transmitted"] = float(ft[window].max())
        if applied is not None:
            sent = _stage2(t, ft, half_width, median_window, impact, impulsive_window)
            row.update({f"{key}_applied": v for key, v in applied.items()})
            row.update({f"{key}_transmitted": v for key, v in sent.items()})
        rows.append(row)
    return rows


def run_table(probes, impact, thicknesses=PAD_THICKNESSES, **pads):
    """buffer_table of a run's far-wall force (read_probes' dict), with the run's own stabilization
    settings (its case is in the probes' attributes; the defaults without one)."""
    case = probes["attrs"].get("case")
    st = case.get("stabilization", {}) if isinstance(case, dict) else {}
    keys = ("impulsive_window", "half_width", "median_window")
    return buffer_table(probes["time"], probes["force"]["Fx"], thicknesses, impact,
                        **{k: st[k] for k in keys if k in st}, **pads)


def markdown_table(rows, pads):
    """The table of buffer_table's rows (kN/m), with a line naming the pads."""
    head = (f"Pads {pads['pad_size']:g} m square, {pads['hardness']:g} Shore A, {pads['area_ratio']:g} of the face; "
            f"face {pads['face_mass']:g} kg/m^2; damping {pads['damping']:g}.\n\n"
            "| pad (mm) | T_n (ms) | peak applied (kN/m) | peak transmitted | ratio | impulsive applied | "
            "impulsive transmitted | standing applied | standing transmitted | stage-2 max applied | "
            "stage-2 max transmitted |\n|" + "---|" * 11)

    def kn(r, key):
        return f"{r[key] / 1e3:.3g}" if r.get(key) is not None else "-"

    keys = ("peak_applied", "peak_transmitted", "ratio", "impulsive_applied", "impulsive_transmitted",
            "standing_applied", "standing_transmitted", "stage2_max_applied", "stage2_max_transmitted")
    lines = ["| " + " | ".join([f"{r['thickness_m'] * 1e3:g}", f"{r['natural_period_s'] * 1e3:.3g}"]
                               + [(f"{r[k]:.3f}" if r[k] is not None else "-") if k == "ratio" else kn(r, k)
                                  for k in keys]) + " |" for r in rows]
    return "\n".join([head] + lines)

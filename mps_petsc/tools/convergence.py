"""Grid convergence of the flume's bottom pressures and of the dam-break front (not a test).

    python -m mps_petsc.tools.convergence --out DIR [--flume-l0 0.2 0.1 0.05] [--cells 10 20 40] [--ranks 2]
                                    [--no-flume] [--no-dam-break]

Each spacing runs at the same Courant number (flume dt = l0 / 20 s/m, i.e. 0.01, 0.005, 0.0025 s; dam
break dt = 0.0005 s x 20 / cells). For every three successive spacings h1 > h2 > h3 with f1, f2, f3:
the observed order p = log(|f1 - f2| / |f2 - f3|) / log(r), r = h1 / h2 = h2 / h3, and the Richardson
estimate f3 + (f3 - f2) / (r^p - 1). When the differences change sign the convergence is oscillatory
and no order is given. Writes DIR/convergence.md and prints it.
"""
import argparse
import math
import os
import sys

import numpy as np

from . import tradeoff
from ..output.probes import read_probes
from ..post.validation import front_errors, load_martin_moyce

FLUME_DT_PER_L0 = 0.05      # s per m of l0: Courant 0.157 at sqrt(g h) = 3.13 m/s
DAM_DT_AT_A20 = 0.0005      # s at a/20, scaled with l0 (run/validate)
FRONT_T = (1.0, 2.0, 3.0)   # T = t sqrt(2 g / a) where the front position Z = z / a is compared


def observed_order(h, f):
    """(p, richardson, note) from three spacings h (coarse first) and their values f."""
    (h1, h2, h3), (f1, f2, f3) = h, f
    r12, r23 = h1 / h2, h2 / h3
    if not math.isclose(r12, r23, rel_tol=1e-3):
        return None, None, f"spacing ratios differ ({r12:.3g}, {r23:.3g})"
    d12, d23 = f1 - f2, f2 - f3
    if d23 == 0 or d12 == 0:
        return None, None, "no change between two spacings"
    if d12 * d23 < 0:
        return None, None, "oscillatory (the differences change sign)"
    p = math.log(abs(d12) / abs(d23)) / math.log(r12)
    if p <= 0:
        return p, None, "diverging (the finer difference is the larger)"
    return p, f3 + (f3 - f2) / (r12 ** p - 1), ""


def _row(scenario, l0, dt, end, ranks):
    return {"scenario": scenario, "label": f"l0={l0:g}", "l0": l0, "dt": dt, **tradeoff.BASE, "ranks": ranks,
            "end_time": end}


def run_spacings(scenario, case, spacings, dt_of, end, ranks, out, log):
    """One run per spacing (base numerics); [(l0, row, summary)] of the runs that finished."""
    results = []
    for l0 in spacings:
        row = _row(scenario, l0, dt_of(l0), end, ranks)
        run_dir = os.path.join(out, f"{scenario}-{l0:g}")
        done, summary = tradeoff.run_row(row, os.path.join(tradeoff.CASES, case), run_dir, 4 * 3600)
        log(f"{scenario} l0 = {l0:g} m, dt = {row['dt']:g} s: {done['status']}"
            + (f", {done['wall_s']:.0f} s" if tradeoff._finite(done.get("wall_s")) else "")
            + (f" ({done['note']})" if done.get("note") else ""))
        results.append((l0, done, summary, run_dir))
    return results


def flume_values(results):
    """Per quantity, [(l0, value)] of the runs that finished."""
    q = {"bottom standing (kPa)": [], "bottom impulsive (kPa)": [], "impact time (s)": []}
    for l0, done, s, _ in results:
        if done["status"] != "ok":
            continue
        b = s["probes"].get("bottom", {})
        for name, v in (("bottom standing (kPa)", b.get("standing_pa")), ("bottom impulsive (kPa)", b.get("impulsive_pa"))):
            if tradeoff._finite(v):
                q[name].append((l0, v / 1e3))
        if tradeoff._finite(s.get("impact_time")):
            q["impact time (s)"].append((l0, s["impact_time"]))
    return q


def martin_moyce_values():
    T, Z = load_martin_moyce(tradeoff.MARTIN_MOYCE)
    ref = {f"front Z at T = {Tq:g}": float(np.interp(Tq, T, Z)) for Tq in FRONT_T}
    ref["front speed dZ/dT"] = tradeoff.MM_SPEED
    return ref


def dam_values(results):
    mm = load_martin_moyce(tradeoff.MARTIN_MOYCE)
    q = {f"front Z at T = {T:g}": [] for T in FRONT_T}
    q["front speed dZ/dT"] = []
    for l0, done, _, run_dir in results:
        if done["status"] != "ok":
            continue
        probes = os.path.join(run_dir, "probes.h5")
        d = read_probes(probes)
        T, Z = d["time"] * math.sqrt(2 * 9.81 / tradeoff.A), d["front"] / tradeoff.A
        for Tq in FRONT_T:
            if T[-1] >= Tq:
                q[f"front Z at T = {Tq:g}"].append((l0, float(np.interp(Tq, T, Z))))
        q["front speed dZ/dT"].append((l0, front_errors(probes, tradeoff.A, mm)[0]))
    return q


def table(title, values, spacing_text, reference=None):
    """Markdown: one row per quantity, its value at each spacing, p and Richardson per triple, and
    the measured value where there is one (`reference`: quantity -> value)."""
    reference = reference or {}
    spacings = sorted({l0 for pts in values.values() for l0, _ in pts}, reverse=True)
    head = ["quantity"] + [spacing_text(h) for h in spacings] + ["observed order p", "Richardson", "note"] + \
        (["experiment"] if reference else [])
    lines = [f"### {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, pts in values.items():
        v = dict(pts)
        cells = [name] + [f"{v[h]:.4g}" if h in v else "failed" for h in spacings]
        orders, rich, notes = [], [], []
        for k in range(len(spacings) - 2):
            hs = spacings[k:k + 3]
            if all(h in v for h in hs):
                p, fr, note = observed_order(hs, [v[h] for h in hs])
                orders.append("n/a" if p is None else f"{p:.2f}")
                rich.append("n/a" if fr is None else f"{fr:.4g}")
                if note:
                    notes.append(note)
        cells += [", ".join(orders) or "n/a (needs 3 spacings)", ", ".join(rich) or "n/a", "; ".join(notes)]
        if reference:
            cells.append(f"{reference[name]:.4g}" if name in reference else "")
        lines.append("| " + " | ".join(cells) + " |")
    return lines + [""]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--flume-l0", type=float, nargs="+", default=[0.2, 0.1, 0.05])
    ap.add_argument("--cells", type=int, nargs="+", default=[10, 20, 40], help="dam break: l0 = a / cells")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--no-flume", action="store_true")
    ap.add_argument("--no-dam-break", action="store_true")
    args = ap.parse_args(argv)
    if any(v <= 0 for v in args.flume_l0 + args.cells) or args.ranks < 1:
        ap.error("spacings, cells and ranks must be positive")
    os.makedirs(args.out, exist_ok=True)
    log = lambda s: print(s, flush=True)   # noqa: E731
    md = ["# Grid convergence", "",
          "Same Courant number at every spacing; base numerics (CG + BoomerAMG, rtol 1e-8, the default radii). "
          "p from successive triples (coarse first); Richardson: f3 + (f3 - f2) / (r^p - 1).", ""]
    if not args.no_flume:
        res = run_spacings("flume", "flume_s30_T10.toml", sorted(args.flume_l0, reverse=True),
                           lambda l0: float(f"{FLUME_DT_PER_L0 * l0:.6g}"), 16.0, args.ranks, args.out, log)
        md += table("1/30 flume, T = 10 s, bottom probe (stage-2 median)", flume_values(res),
                    lambda h: f"l0 = {h:g} m")
    if not args.no_dam_break:
        cells = sorted(args.cells)
        res = run_spacings("dam_break", "dam_break.toml", [tradeoff._a(c) for c in cells],
                           lambda l0: float(f"{DAM_DT_AT_A20 * 20 * l0 / tradeoff.A:.6g}"), 0.35, args.ranks,
                           args.out, log)
        md += table("Dam break (a = 0.146 m): front Z = z / a at T = t sqrt(2g/a), and dZ/dT over 2 <= Z <= 3.5 "
                    "(experiment: Martin & Moyce 1952, a = 2.25 in)", dam_values(res), lambda h: f"a/{tradeoff.A / h:.0f}",
                    martin_moyce_values())
    text = "\n".join(md)
    with open(os.path.join(args.out, "convergence.md"), "w") as f:
        f.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

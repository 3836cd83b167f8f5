"""The MPS radii by data: cost and accuracy of (re_density, re_laplacian) pairs on three references.

    python -m mps_petsc.tools.radius DIR

DIR holds, for each pair LABEL (e.g. 4/4), the runs LABEL/hydrostatic, LABEL/dam_break and LABEL/zhou
that `run/radius` makes. Per pair: the hydrostatic tank's bottom probe (mean after 0.5 s against
rho g h, step-to-step scatter) and wall force against rho g h^2/2, its fluid's rms speed at the last
snapshot (still water should have none); the Martin & Moyce (1952) front speed and mean position
error; the Zhou et al. (1999) sensor's rise, first peak and plateau; and each run's ms per step, KSP
iterations and PPE non-zeros per row (the neighbours within re_laplacian on the lattice). A run that
failed is shown with its error.
"""
import argparse
import json
import math
import os

import numpy as np

from .. import data
from ..mps.weights import lattice_count
from ..output.probes import read_probes
from ..post.validation import front_errors, hydrostatic_error, load_martin_moyce, wall_force_error
from ..scene.build import make_scene
from .tradeoff.accuracy import HYDRO_AFTER, MM_SPEED
from . import noise, zhou


def nonzeros(re_over_l0):
    """PPE non-zeros per interior row on the square lattice: the diagonal and the neighbours with
    w > 0, i.e. r < re (lattice_count's neighbours within re less those at r = re, where w = 0)."""
    return lattice_count(re_over_l0 * (1 - 1e-9)) + 1


def _summary(run):
    with open(os.path.join(run, "summary.json")) as f:
        return json.load(f)


def hydrostatic(run):
    path = os.path.join(run, "probes.h5")
    d = read_probes(path)
    case = d["attrs"]["case"]
    h = make_scene(case).fluid_height   # the lattice's water depth
    rho_g_h = case["physics"]["rho"] * case["physics"]["g"] * h
    p = d["pressure"]["bottom"][d["time"] >= HYDRO_AFTER]
    snaps, rho, l0 = noise.snapshots(run)
    rms = noise.noise(snaps[-1][1], 0.1, rho, l0)[0]
    return {"bottom": hydrostatic_error(path, "bottom", rho_g_h, HYDRO_AFTER),
            "scatter": np.std(np.diff(p)) / math.sqrt(2) / p.mean(),
            "force": wall_force_error(path, rho_g_h * h / 2, HYDRO_AFTER), "rms_mm_s": 1e3 * rms}


def dam_break(run):
    a = read_probes(os.path.join(run, "probes.h5"))["attrs"]["case"]["scene"]["column_width"]
    speed, err = front_errors(os.path.join(run, "probes.h5"), a, load_martin_moyce(data.path("martin_moyce_1952.csv")))
    return {"speed": speed / MM_SPEED - 1, "position": err}


def zhou_figures(run):
    f = zhou.figures(*zhou.run_records(read_probes(os.path.join(run, "probes.h5"))),
                     ref=zhou.experiment(data.path("zhou_1999")))
    return {k: f[k] for k in ("rise", "first_peak", "plateau")}


def cost(run):
    s = _summary(run)
    return {"ms": 1e3 * s["step_s"], "its": s["ksp_iterations"]["mean"]}


def row(folder):
    """The table row of one pair's folder: {measure: value} or {"failed": message}."""
    out = {}
    for name, measure in (("hydrostatic", hydrostatic), ("dam_break", dam_break), ("zhou", zhou_figures)):
        run = os.path.join(folder, name)
        try:
            s = _summary(run)
        except OSError:
            out[name] = {"failed": "no summary.json"}
            continue
        if s["status"] != "ok":
            out[name] = {"failed": s.get("error") or s["status"]}
            continue
        out[name] = {**measure(run), **cost(run)}
    return out


def table(root):
    head = ("| re density / Laplacian | nnz/row | hydrostatic bottom | scatter | wall force | rms speed (mm/s) "
            "| ms/step, KSP its | M&M speed | M&M position | ms/step | Zhou rise (tau) | first peak | plateau "
            "| ms/step |\n|" + "---|" * 14)
    lines = [head]
    zref = zhou.figures(zhou.experiment(data.path("zhou_1999"))["p2"])
    labels = [s for s in os.listdir(root) if os.path.isdir(os.path.join(root, s))]
    for label in sorted(labels, key=lambda s: [-float(v) for v in s.split("_")]):
        folder = os.path.join(root, label)
        r = row(folder)
        re_l = float(label.split("_")[1])
        cells = [label.replace("_", " / "), str(nonzeros(re_l))]
        h, m, z = r["hydrostatic"], r["dam_break"], r["zhou"]
        cells += ([f"failed: {h['failed'][:60]}", "", "", "", ""] if "failed" in h else
                  [f"{h['bottom']:+.2%}", f"{h['scatter']:.1%}", f"{h['force']:+.1%}", f"{h['rms_mm_s']:.0f}",
                   f"{h['ms']:.1f}, {h['its']:.1f}"])
        cells += ([f"failed: {m['failed'][:60]}", "", ""] if "failed" in m else
                  [f"{m['speed']:+.1%}", f"{m['position']:.1%}", f"{m['ms']:.1f}"])
        cells += ([f"failed: {z['failed'][:60]}", "", "", ""] if "failed" in z else
                  [f"{z['rise']:.2f}", f"{z['first_peak']:.3f}", f"{z['plateau'] / zref['plateau'] - 1:+.0%}",
                   f"{z['ms']:.1f}"])
        lines.append("| " + " | ".join(cells) + " |")
    lines.append(f"\n(Zhou et al. 1999: rise {zref['rise']:.2f}, first peak {zref['first_peak']:.3f}, "
                 f"plateau {zref['plateau']:.3f} rho g H.)")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mps_petsc.tools.radius", description=__doc__.split("\n\n")[0])
    ap.add_argument("root", help="folder of the runs, one sub-folder per pair (run/radius)")
    print(table(ap.parse_args(argv).root))


if __name__ == "__main__":
    main()

"""Particle noise in a run, from its snapshots: what still water should not have.

    python -m mps_petsc.tools.noise RUN [RUN ...] [--box 0.1] [--profile 1.0]

For each snapshot: the fluid particles' rms speed, the part of it that is coherent over square boxes
of `--box` metres (the rms of the box-mean velocity) and the rest, and the fluid's kinetic energy per
metre of width (each particle rho l0^2). With `--profile B`, a flat-bed run's surface elevation from
particle counts: eta = (fluid particles in an x-bin of B m) l0^2 / B - the same at the first snapshot,
exact to one particle (l0^2 / B) and free of the surface's particle-scale roughness; the table gives
the highest bin (crest) and where it is. docs/validation.md ("Still water is not still") quotes it.
"""
import argparse
import os

import h5py
import numpy as np

from ..output.json_attrs import get_attrs
from ..particles import FLUID


def snapshots(run):
    """(time, {x, y, u, v} of the fluid particles) of every snapshot, and (rho, l0) of the run."""
    with h5py.File(os.path.join(run, "particles.h5"), "r") as f:
        attrs = get_attrs(f)
        rho, l0 = attrs["case"]["physics"]["rho"], float(attrs["l0"])
        out = []
        for name in sorted(f["snapshots"]):
            g = f["snapshots"][name]
            fluid = g["kind"][:] == FLUID
            out.append((float(g.attrs["time"]), {k: g[k][:][fluid] for k in ("x", "y", "u", "v")}))
    return out, rho, l0


def noise(p, box, rho, l0):
    """(rms speed, rms of the box-mean velocity, rms of the rest, kinetic energy per metre)."""
    if p["x"].size == 0:
        return 0.0, 0.0, 0.0, 0.0
    key = np.floor(p["x"] / box).astype(np.int64) * 1_000_003 + np.floor(p["y"] / box).astype(np.int64)
    _, cell, count = np.unique(key, return_inverse=True, return_counts=True)
    mean_u = np.bincount(cell, p["u"]) / count
    mean_v = np.bincount(cell, p["v"]) / count
    cu, cv = mean_u[cell], mean_v[cell]
    speed2 = p["u"] ** 2 + p["v"] ** 2
    return (float(np.sqrt(speed2.mean())), float(np.sqrt(np.mean(cu ** 2 + cv ** 2))),
            float(np.sqrt(np.mean((p["u"] - cu) ** 2 + (p["v"] - cv) ** 2))),
            float(0.5 * rho * l0 * l0 * speed2.sum()))


def counted_elevation(p, edges, l0, still_counts):
    """eta of each x-bin from the fluid particles in it, against the counts of still water."""
    counts, _ = np.histogram(p["x"], edges)
    return (counts - still_counts) * l0 * l0 / np.diff(edges)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mps_petsc.tools.noise", description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--box", type=float, default=0.1, help="box for the coherent part (m)")
    ap.add_argument("--profile", type=float, metavar="BIN", help="also the crest from counts in x-bins of BIN m")
    args = ap.parse_args(argv)
    for run in args.runs:
        snaps, rho, l0 = snapshots(run)
        print(f"{run}: t (s), rms speed / coherent / rest (mm/s), kinetic energy (J/m)"
              + (", crest from counts (m) at x (m)" if args.profile else ""))
        if args.profile:
            x0 = snaps[0][1]["x"]
            edges = np.arange(np.floor(x0.min()), np.ceil(x0.max()) + args.profile, args.profile)
            still, _ = np.histogram(x0, edges)
            centres = 0.5 * (edges[1:] + edges[:-1])
        for t, p in snaps:
            rms, coherent, rest, ke = noise(p, args.box, rho, l0)
            line = f"  {t:7.2f} {1e3 * rms:7.1f} {1e3 * coherent:7.1f} {1e3 * rest:7.1f} {ke:9.1f}"
            if args.profile:
                eta = counted_elevation(p, edges, l0, still)
                inside = edges[:-1] >= edges[0] + 2 * args.profile   # clear of the piston's bins
                k = int(np.argmax(np.where(inside, eta, -np.inf)))
                line += f"  {eta[k]:.4f} at {centres[k]:.1f}"
            print(line)


if __name__ == "__main__":
    main()

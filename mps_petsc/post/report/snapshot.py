"""The particles nearest the impact, coloured by pressure, for one run's report (snapshot_impact.png)."""
from __future__ import annotations

import h5py
import numpy as np

from .. import plotting
from .common import _num, _title

SNAP = "snapshot_impact.png"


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

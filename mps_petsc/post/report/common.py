"""What the report reads from a run folder, and the small formatting helpers its parts share."""
from __future__ import annotations

import json
import math
import os

import h5py
import numpy as np

from .. import force as wall_force
from ...output.probes import read_probes

RHO, G = 1000.0, 9.81
STAGE_KEYS = ("mean", "band_min", "band_max", "median")
GAUGE_ORDER = ("offshore", "x20", "x10", "front")


def _num(v):
    """Finite float or None: summary.json writes null for anything not reached, and NaN is no better."""
    if isinstance(v, bool) or v is None:
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _fmt(v, nd=2, scale=1.0):
    v = _num(v)
    return "n/a" if v is None else f"{v * scale:.{nd}f}"


def _kpa(v, nd=2):
    return _fmt(v, nd, 1e-3)


def _dict(v):
    return v if isinstance(v, dict) else {}


def _slope_label(s):
    if isinstance(s, str) and s.strip():
        return s.strip()
    v = _num(s)
    # the case file gives the slope as the run per metre of rise (30 -> 1/30)
    return "?" if v is None else (f"1/{v:g}" if v >= 1 else f"{v:g}")


def _slope_value(s):
    """Steepness as a number, for sorting: '1/30' -> 0.0333."""
    if isinstance(s, str) and "/" in s:
        a, _, b = s.partition("/")
        a, b = _num(a), _num(b)
        return a / b if a is not None and b else math.inf
    v = _num(s)
    return math.inf if v is None else (1.0 / v if v >= 1 else v)


def _load_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def _read_run(run_dir):
    """Everything the report needs from a run folder; `missing` collects what was not there."""
    run = {"dir": os.fspath(run_dir), "summary": {}, "flume": {}, "probes": None, "stab": {},
           "missing": []}
    miss = run["missing"]
    sp = os.path.join(run_dir, "summary.json")
    try:
        run["summary"] = _dict(_load_json(sp))
    except (OSError, ValueError) as e:
        miss.append(f"summary.json ({e.__class__.__name__}: {e})")
    s = run["summary"]
    run["case"] = str(s.get("case") or os.path.basename(os.path.abspath(run_dir)))
    run["flume"] = _dict(s.get("flume"))
    if not run["flume"]:
        miss.append("flume summary (not a flume run, or the run ended before it was written)")

    pp = os.path.join(run_dir, "probes.h5")
    try:
        run["probes"] = read_probes(pp)
    except (OSError, KeyError) as e:
        miss.append(f"probes.h5 ({e.__class__.__name__}: {e})")
    else:
        try:
            with h5py.File(pp, "r") as f:
                g = f.get("stabilized")
                if isinstance(g, h5py.Group):
                    for name, sub in g.items():
                        if isinstance(sub, h5py.Group):
                            run["stab"][name] = {k: sub[k][()] for k in STAGE_KEYS
                                                 if isinstance(sub.get(k), h5py.Dataset)}
            run["force_stab"] = wall_force.read_stabilized(pp)
        except OSError as e:
            miss.append(f"stabilized series ({e})")
    run["particles"] = os.path.join(run_dir, "particles.h5")
    return run


def _probe_info(run):
    return {k: _dict(v) for k, v in _dict(run["flume"].get("probes")).items()}


def _bottom_probe(run):
    """'bottom' if there is one, else the lowest probe (by z, else summary order, else probes.h5 order)."""
    names = list(run["probes"]["pressure"]) if run["probes"] else []
    info = _probe_info(run)
    if "bottom" in names or (not names and "bottom" in info):
        return "bottom"
    with_z = [(z, n) for n, d in info.items() if (z := _num(d.get("z"))) is not None
              and (not names or n in names)]
    if with_z:
        return min(with_z)[1]
    cand = [n for n in info if not names or n in names] or names
    return cand[0] if cand else None


def _title(run, what):
    fl = run["flume"]
    sub = []
    if _num(fl.get("period")) is not None:
        sub.append(f"T = {_num(fl['period']):g} s")
    if fl.get("slope") is not None:
        sub.append(f"slope {_slope_label(fl.get('slope'))}")
    if _num(fl.get("l0")) is not None:
        sub.append(f"l0 = {_num(fl['l0']):g} m")
    return f"{run['case']}: {what}" + (f"\n{', '.join(sub)}" if sub else "")


def _series(t, a):
    """Common length of a time axis and one series (a killed writer can leave them unequal)."""
    a = np.asarray(a, dtype=float).reshape(-1)
    n = min(len(t), len(a))
    return np.asarray(t[:n], dtype=float), a[:n]


def _scaled(t, a):
    tt, aa = _series(t, a)
    return tt, aa / 1e3


def _md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out

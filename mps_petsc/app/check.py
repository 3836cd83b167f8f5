"""`mps-flume check`: what a case will build and cost, without running it (no MPI, no PETSc)."""
import math

import numpy as np

from ..case import budget
from ..mps.weights import lattice_constants
from ..particles import KIND_NAMES
from ..case.presets import describe
from ..scene.build import make_scene


def case_facts(case):
    scene = make_scene(case)
    l0, m, t = scene.l0, case["mps"], case["time"]
    counts = {name: 0 for name in KIND_NAMES.values()}
    built = scene.build()
    for k, name in KIND_NAMES.items():
        counts[name] = int(np.sum(built["kind"] == k))
    n0, lam = lattice_constants(m["re_density"], l0)
    n0_l, lam_l = lattice_constants(m["re_laplacian"], l0)
    courant = scene.expected_speed * t["dt"] / l0
    moving = int(np.sum(built["body"] != 0))
    return {
        "particles": sum(counts.values()), "by_kind": counts,
        "n0": n0, "n0_laplacian": n0_l, "lambda_laplacian": lam_l, "lambda": lam,
        "expected_speed": scene.expected_speed, "courant": courant,
        "steps": math.ceil(t["end"] / t["dt"] - 1e-9), "scene": scene, "moving": moving,
    }


def check_report(case, path):
    """The report's text; CaseError if the case cannot fit in memory (checked before building)."""
    budget.check_fits(case, path)
    f = case_facts(case)
    s, m, t, l0 = f["scene"], case["mps"], case["time"], f["scene"].l0
    extra_p, extra_g = s.default_probes()
    lines = [
        f"case {path}: {case['case']['name']} ({case['scene']['kind']})",
        f"  particles  {f['particles']}: " + ", ".join(f"{k} {v}" for k, v in f["by_kind"].items()),
        f"  lattice    l0 = {l0:g} m, {s.layers} wall+dummy layers ({case['particles']['wall_layers']} wall)",
        f"  built      {s.describe()}",
        f"  density    re = {m['re_density']:g} l0: n0 = {f['n0']:.6g}, lambda = {f['lambda'] / l0**2:.6g} l0^2",
        f"  laplacian  re = {m['re_laplacian']:g} l0: n0 = {f['n0_laplacian']:.6g}, "
        f"lambda = {f['lambda_laplacian'] / l0**2:.6g} l0^2",
        *([f"  piston     {_wavemaker(case['wavemaker'])}: {f['moving']} wall particles move"] if f["moving"] else []),
        f"  probes     {len(case['probes']['pressure']) + len(extra_p)} pressure, "
        f"{len(case['probes']['gauge']) + len(extra_g)} gauges" + (", front" if case["probes"]["front"] else ""),
        *([f"  preset     {describe(case['case']['preset'])}; solver.options {case['solver']['options']!r}"]
          if case["case"]["preset"] != "none" else []),
        f"  time       dt = {t['dt']:g} s to {t['end']:g} s: {f['steps']} steps"
        + (f" at least (adaptive, Courant {t['courant_max']:g})" if t["adaptive"] else ""),
        f"  memory     {budget.describe(case)}",
        f"  courant    {f['courant']:.3f} at the expected speed {f['expected_speed']:.3f} m/s "
        f"(limit {t['courant_max']:g})" + ("  (adaptive: steps shrink to keep it)" if t["adaptive"] else
                                            "  WARNING: above the limit" if f["courant"] > t["courant_max"] else ""),
    ]
    return "\n".join(lines)


def _wavemaker(w):
    if w["kind"] == "solitary":
        return f"solitary wave of height {w['height']:g} m (Goring)"
    what = f"stroke {w['stroke']:g} m, period {w['period']:g} s"
    return what + (f", regular, ramped over {w['ramp']:g} periods" if w["kind"] == "regular" else "")

"""`mps-flume estimate CASE`: the case's flume by the 1D shallow-water equations, in seconds.

Prints the gauge maxima, the depth at the wall, its quasi-static pressure rho g h at the foot, the
force rho g h^2 / 2 and Tanimoto's p1 beside them. With --out DIR, writes DIR/estimate.json (the
table) and DIR/estimate.h5 (the time series; shallow/files.py); an earlier estimate's are replaced.
The case's time.dt is not used: the scheme takes its own CFL steps (shallow/solver.py).
"""
import os

from ..case.errors import CaseError
from ..shallow.files import write
from ..shallow.flume import Unsupported, estimate
from .errors import UsageError

MAX_CELLS = 200_000


def run_estimate(case, opts):
    path = opts["case"]
    if opts.get("petsc"):
        raise UsageError(f"{opts['petsc'][0]}: a PETSc flag, and the estimate runs no PETSc")
    length = case["scene"].get("length") or 0.0
    cells, dx = opts.get("cells"), opts.get("dx")
    n = cells if cells else (length / dx if dx else 0)
    if n > MAX_CELLS:
        raise UsageError(f"{'--cells' if cells else '--dx'}: more than {MAX_CELLS:,} cells; "
                         f"the estimate is meant to take seconds")
    out = opts.get("out")
    if out and os.path.exists(out) and not os.path.isdir(out):
        raise UsageError(f"--out {out}: exists and is not a folder")
    try:
        summary, series, flume = estimate(case, end=opts.get("end_time"), dx=dx, cells=cells)
    except Unsupported as e:
        if e.key.startswith("--"):
            raise UsageError(f"{e.key}: {e.why}") from None
        raise CaseError(path, e.key, e.why) from None
    summary = {"case": case["case"]["name"], "case_file": os.fspath(path), **summary}
    print(table(summary))
    if out:
        try:
            os.makedirs(out, exist_ok=True)
            write(out, case, summary, series, flume)
        except OSError as e:
            raise UsageError(f"--out {out}: cannot write the estimate ({e.strerror or e})") from None
        print(f"estimate in {out}: estimate.json, estimate.h5")
    return 0


def table(s):
    w = s["wall"]
    lines = [f"{s['case']}: shallow-water estimate, {s['cells']} cells (dx {s['dx_m']:.3g} m), "
             f"{s['steps']} steps to t = {s['end_time']:g} s, {s['runtime_s']:.1f} s",
             f"{'gauge':<10} {'x (m)':>8} {'max eta (m)':>12} {'at t (s)':>9}"]
    for name, q in s["gauges"].items():
        lines.append(f"{name:<10} {q['x']:>8.2f} {q['max_eta']:>12.3f} {q['t_max']:>9.2f}")
    impact = "no impact" if w["impact_time"] is None else f"impact {w['impact_time']:.2f} s"
    lines.append(f"wall at {w['x']:g} m: max depth {w['max_depth']:.3f} m above the foot at t = {w['t_max']:.2f} s "
                 f"({impact}); still water {w['still_depth']:.3g} m")
    lines.append(f"quasi-static foot pressure rho g h = {w['pressure_foot_pa'] / 1e3:.2f} kPa "
                 f"(still water {w['still_pressure_pa'] / 1e3:.2f} kPa); force rho g h^2/2 = "
                 f"{w['force_n_per_m'] / 1e3:.2f} kN/m")
    if s["tanimoto"]:
        tn = s["tanimoto"]
        lines.append(f"incident a_I = {tn['a_i']:.3f} m: Tanimoto p1 = 2.2 rho g a_I = {tn['p1_pa'] / 1e3:.2f} kPa; "
                     f"(rho g h - still) / p1 = {tn['ratio']:.2f}")
    if s["front_offshore_ratio"] is not None:
        lines.append(f"shoaling: front crest / a_I = {s['front_offshore_ratio']:.2f}")
    if w["overtopped"]:
        lines.append(f"OVERTOPPED: the wall depth passed the {w['height']:g} m wall at t = {w['overtop_time']:.2f} s "
                     f"(the model's wall has no top: the water piles on above it)")
    lines.append("no dispersion, no vertical acceleration, bores lose energy at their shocks, no impulsive pressure")
    return "\n".join(lines)

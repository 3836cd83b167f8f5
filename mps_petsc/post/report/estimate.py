"""report.md's "Shallow-water cross-check": the run's own case (probes.h5's `case` attribute) by the 1D
shallow-water estimate (shallow/, as `mps-flume estimate`) to the run's end time, its figures beside
the MPS's, and fig13: the gauge nearest the wall by both.

The estimate is kept in the run folder (estimate.json, estimate.h5: shallow/files.py) and read back by
the next report while its case, end time and cells are the run's; otherwise it is solved again."""
from __future__ import annotations

import json
import math

from .. import plotting
from ...shallow import files
from ...shallow.flume import Flume, Unsupported
from .common import _bottom_probe, _dict, _fmt, _kpa, _md_table, _num, _probe_info, _series, _title

FIG = "fig13_shallow_water.png"
LEAVES_OUT = ("What the shallow-water model leaves out: dispersion, vertical acceleration (its pressure is "
              "hydrostatic: no jet up the wall) and impulsive pressure, and its bores lose energy at their "
              "shocks; so set ρ g h against the MPS's standing pressure, never against an impact peak.")


def load(run):
    """The estimate for the report: None when the run is not a flume (no section), else a dict with
    `note` (why there is no estimate, or why it was not kept) and/or `summary`, `series`, `cached`."""
    attrs = (run["probes"] or {}).get("attrs", {})
    case = attrs.get("case")
    if not isinstance(case, dict):
        return {"note": "probes.h5 holds no case to solve"} if run["flume"] else None
    if _dict(case.get("scene")).get("kind") != "flume":
        return None
    end = _num(run["summary"].get("end_time"))
    if end is None or end <= 0:
        return {"note": "the run has no end time to solve to"}
    try:
        return _estimate(run["dir"], case, end, attrs.get("case_file"))
    except Unsupported as e:
        return {"note": f"the shallow-water model does not take this case ({e.key}: {e.why})"}
    except Exception as e:  # noqa: BLE001 - a cross-check that fails must not cost the report
        return {"note": f"the estimate failed ({e.__class__.__name__}: {e})"}


def _same_case(a, b):
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def _estimate(run_dir, case, end, case_file):
    flume = Flume(case)
    got = files.read(run_dir)
    if got is not None:
        old_case, summary, series = got
        old_end = _num(summary.get("end_time"))
        if (_same_case(old_case, case) and summary.get("cells") == flume.cells and old_end is not None
                and math.isclose(old_end, end, rel_tol=1e-9)):
            return {"summary": summary, "series": series, "cached": True}
    series = flume.run(end)
    summary = {"case": case["case"]["name"], "case_file": case_file, **flume.summary(series)}
    out = {"summary": summary, "cached": False,
           "series": {"t": series["t"], "wall_depth": series["wall_depth"],
                      "eta": {q["name"]: series["eta"][:, k] for k, q in enumerate(flume.gauges)}}}
    try:
        files.write(run_dir, case, summary, series, flume)
    except OSError as e:
        out["note"] = f"not kept in the run folder ({e.strerror or e})"
    return out


def _ratio(est, mps):
    est, mps = _num(est), _num(mps)
    return f"{est / mps:.2f}" if est is not None and mps else ""


def estimate_md(run):
    """The section's lines ([] when the run is not a flume)."""
    e = run.get("estimate")
    if e is None:
        return []
    L = ["## Shallow-water cross-check", ""]
    if "summary" not in e:
        return L + [f"No estimate: {e['note']}.", ""]
    s, fl = e["summary"], run["flume"]
    w = _dict(s.get("wall"))
    kept = "read back from" if e["cached"] else "written to"
    L += [f"The run's case by the 1D nonlinear shallow-water equations, as `mps-flume estimate` ({s.get('cells')} "
          f"cells of {_fmt(s.get('dx_m'), 3)} m, {s.get('steps')} steps to t = {_fmt(s.get('end_time'), 2)} s; "
          f"{kept} the run folder's estimate.json and estimate.h5), beside the MPS."
          + (f" The estimate was {e['note']}." if e.get("note") else ""), ""]
    mps_g = {k: _dict(v) for k, v in _dict(fl.get("gauges")).items()}
    est_g = {k: _dict(v) for k, v in _dict(s.get("gauges")).items()}

    def dist(n):
        d = _num(est_g.get(n, {}).get("distance_from_wall"))
        return _num(mps_g.get(n, {}).get("distance_from_wall")) if d is None else d

    rows = []
    for n in sorted(set(est_g) | set(mps_g), key=lambda n: -(dist(n) or 0.0)):   # as the wave meets them
        m, q, d = mps_g.get(n, {}), est_g.get(n, {}), dist(n)
        rows.append([f"max η at {n}" + (f", {d:g} m from the wall" if d is not None else "") + " (m)",
                     _fmt(m.get("max_eta"), 3), _fmt(m.get("t_max")), _fmt(q.get("max_eta"), 3),
                     _fmt(q.get("t_max")), _ratio(q.get("max_eta"), m.get("max_eta"))])
    rows.append(["impact (s)", _fmt(fl.get("impact_time")), "", _fmt(w.get("impact_time")), "", ""])
    rows.append(["largest depth at the wall (m)", _fmt(fl.get("inundation_depth"), 3),
                 _fmt(mps_g.get("front", {}).get("t_max")), _fmt(w.get("max_depth"), 3), _fmt(w.get("t_max")),
                 _ratio(w.get("max_depth"), fl.get("inundation_depth"))])
    bottom = _bottom_probe(run)
    b = _probe_info(run).get(bottom, {})
    rows.append([f"foot pressure (kPa): MPS standing at `{bottom}`, estimate ρ g h", _kpa(b.get("standing_pa")),
                 _fmt(b.get("standing_t")), _kpa(w.get("pressure_foot_pa")), _fmt(w.get("t_max")),
                 _ratio(w.get("pressure_foot_pa"), b.get("standing_pa"))])
    fx = _dict(_dict(run["summary"].get("wall_force")).get("Fx"))
    rows.append(["wall force (kN/m): MPS standing Fx, estimate ρ g h²/2", _kpa(fx.get("standing")),
                 _fmt(fx.get("standing_t")), _kpa(w.get("force_n_per_m")), _fmt(w.get("t_max")),
                 _ratio(w.get("force_n_per_m"), fx.get("standing"))])
    L += _md_table(["quantity", "MPS", "t (s)", "estimate", "t (s)", "estimate / MPS"], rows)
    front = _num(mps_g.get("front", {}).get("distance_from_wall"))
    L += ["", "MPS: the impact where the stage-2 bottom pressure first rises, the depth at the front gauge"
          + (f" ({front:g} m from the wall)" if front is not None else "")
          + "; estimate: the impact where the depth at the wall face first rises by 5 % of its range, the "
          "depth at the face, above its foot.", ""]
    if w.get("overtopped"):
        L += [f"The estimate's water passed the {_fmt(w.get('height'), 3)} m wall at t = "
              f"{_fmt(w.get('overtop_time'))} s (its wall has no top: the water piles up above it).", ""]
    return L + [LEAVES_OUT, ""]


def fig_estimate(run, path):
    """The gauge nearest the wall by the MPS and by the estimate on one axis; False without both."""
    e = run.get("estimate") or {}
    eta = (run["probes"] or {}).get("eta") or {}
    if "series" not in e or not eta:
        return False
    est = e["series"]["eta"]
    gauges = _dict(e["summary"].get("gauges"))
    common = [n for n in est if n in eta]
    if not common:
        run["missing"].append("a gauge the MPS and the estimate share: no fig13")
        return False

    def dist(n):
        d = _num(_dict(gauges.get(n)).get("distance_from_wall"))
        return math.inf if d is None else d

    name = "front" if "front" in common else min(common, key=dist)
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(*_series(run["probes"]["time"], eta[name]), color="tab:blue", lw=1, label="MPS")
    ax.plot(*_series(e["series"]["t"], est[name]), color="tab:orange", lw=1.6, ls="--",
            label="shallow-water estimate")
    for ti, colour, ls, who in ((_num(run["flume"].get("impact_time")), "tab:red", "--", "MPS"),
                                (_num(_dict(e["summary"].get("wall")).get("impact_time")), "tab:orange", ":",
                                 "estimate")):
        if ti is not None:
            ax.axvline(ti, color=colour, ls=ls, lw=1, label=f"{who} impact t = {ti:.2f} s")
    ax.axhline(0.0, color="k", lw=0.5)
    where = f"gauge {name}" + (f", {dist(name):g} m from the wall" if math.isfinite(dist(name)) else "")
    ax.set(xlabel="time t (s)", ylabel="surface elevation η above SWL (m)",
           title=_title(run, f"{where}: MPS and the shallow-water estimate"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    plotting.save(fig, path)
    return True

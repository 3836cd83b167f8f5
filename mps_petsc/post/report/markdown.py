"""report.md of one run, and write_report: the figures, then the markdown."""
from __future__ import annotations

import os

from .figures import FIG04, FIG09, _fig_bottom, _fig_gauges
from .. import plotting
from .buffered import buffer_md
from .estimate import FIG as FIG13, estimate_md, fig_estimate, load as load_estimate
from .. import force as wall_force
from ..overtopping import overtopping_md
from .common import _dict, _fmt, _kpa, _md_table, _num, _probe_info, _read_run, _slope_label
from .profiles import FIG10, FIG11, _fig_profile, _fig_profiles
from .snapshot import SNAP, _fig_snapshot


def _report_md(run, figures):
    s, fl = run["summary"], run["flume"]
    L = [f"# Tsunami wall pressure: {run['case']}", "",
         f"Run folder: `{run['dir']}`", ""]
    wall = _num(s.get("wall_time_s"))
    L += ["| run | |", "|---|---|",
          f"| case | {run['case']} |",
          f"| particles | {s.get('particles', 'n/a')} |",
          f"| ranks | {s.get('ranks', 'n/a')} |",
          f"| steps | {s.get('steps', 'n/a')} |",
          f"| end time (s) | {_fmt(s.get('end_time'), 3)} |",
          f"| wall time | {_fmt(wall, 1)} s" + (f" ({wall / 3600:.2f} h)" if wall else "") + " |"]
    if s.get("status") not in (None, "ok"):
        L.append(f"| status | {s.get('status')}: {s.get('error') or ''} |")
    if fl:
        for key, lab, nd in (("swl", "still-water level SWL (m)", 3), ("wall_x", "wall position x (m)", 3),
                             ("wall_foot", "bed height at the wall (m)", 3), ("period", "period T (s)", 2),
                             ("stroke", "piston stroke (m)", 3), ("l0", "particle spacing l0 (m)", 4)):
            L.append(f"| {lab} | {_fmt(fl.get(key), nd)} |")
        L.append(f"| beach slope | {_slope_label(fl.get('slope')) if fl.get('slope') is not None else 'n/a'} |")
    ti = _num(fl.get("impact_time"))
    L += ["", f"**Impact time:** {f'{ti:.3f} s' if ti is not None else 'not reached / not recorded'}", ""]

    info = _probe_info(run)
    if info:
        L += ["## Wall pressure probes", "",
              "z is the height above the wall foot; pressures in kPa, times in s. Raw: the raw record's "
              "peak in the impulsive window; width: how long its excess over the stage-2 record stays above half "
              "its peak; kept: the share of a half-sine pulse of that width the two stages keep.", ""]
        L += _md_table(
            ["probe", "z (m)", "impulsive (kPa)", "t (s)", "standing (kPa)", "t (s)", "design (kPa)",
             "raw impulsive (kPa)", "width (s)", "kept"],
            [[n, _fmt(d.get("z"), 3), _kpa(d.get("impulsive_pa")), _fmt(d.get("impulsive_t"), 3),
              _kpa(d.get("standing_pa")), _fmt(d.get("standing_t"), 3), _kpa(d.get("design_pa")),
              _kpa(d.get("impulsive_raw_pa")), _fmt(d.get("impulsive_width_s"), 3), _fmt(d.get("filter_retention"), 2)]
             for n, d in info.items()])
        L.append("")
    else:
        run["missing"].append("probe peak values (flume.probes)")

    if fl:
        tn, asa = _dict(fl.get("tanimoto")), _dict(fl.get("asakura"))
        L += ["## Design formulas", ""]
        L += _md_table(["quantity", "value"], [
            ["incident amplitude a_I (m)", _fmt(fl.get("incident_amplitude"), 3)],
            ["inundation depth h (m)", _fmt(fl.get("inundation_depth"), 3)],
            ["Tanimoto p1 = 2.2 ρ g a_I (kPa)", _kpa(tn.get("p1_pa"))],
            ["Tanimoto run-up 3 a_I (m)", _fmt(tn.get("runup_m"), 3)],
            ["still-water pressure at the wall foot (kPa)", _kpa(tn.get("still_water_pa"))],
            ["ratio (design bottom − still-water pressure at the foot) / Tanimoto p1", _fmt(tn.get("ratio"), 2)],
            ["Asakura p0 (kPa)", _kpa(asa.get("p0_pa"))],
            ["ratio design bottom / Asakura p0", _fmt(asa.get("ratio"), 2)],
        ])
        L.append("")
        for key, what in (("incident_amplitude", "incident amplitude"), ("inundation_depth", "inundation depth")):
            if _num(fl.get(key)) is None:
                run["missing"].append(what)
        if _num(tn.get("p1_pa")) is None:
            run["missing"].append("Tanimoto p1")
        if _num(asa.get("p0_pa")) is None:
            run["missing"].append("Asakura p0")

    gauges = {k: _dict(v) for k, v in _dict(fl.get("gauges")).items()}
    if gauges:
        L += ["## Wave gauges", ""]
        L += ["η above the still-water level, and above the level the still water settled at before the "
              "wave (a wet gauge's mean from 0.5 s to 0.5 s before the wave can reach it; a_I is taken "
              "above it).", ""]
        L += _md_table(["gauge", "distance from wall (m)", "max η above SWL (m)", "t of max (s)",
                        "settled level (m)", "max η above it (m)"],
                       [[n, _fmt(d.get("distance_from_wall"), 2), _fmt(d.get("max_eta"), 3),
                         _fmt(d.get("t_max"), 3), _fmt(d.get("settled_eta"), 4), _fmt(d.get("max_eta_settled"), 3)]
                        for n, d in sorted(gauges.items(),
                                           key=lambda kv: -(_num(kv[1].get("distance_from_wall")) or 0))])
        L.append("")
    elif fl:
        run["missing"].append("gauge maxima (flume.gauges)")

    captions = {FIG04: "Bottom pressure: raw, stage-1 mean and band, stage-2 median",
                FIG09: "Surface elevation at the wave gauges and max η towards the wall",
                FIG10: "Pressure profile at impact + 1 s with design-formula profiles",
                FIG11: "Stage-2 pressure profiles after impact",
                SNAP: "Particles near the wall, fluid coloured by pressure",
                wall_force.FIG: "Force and overturning moment per metre on the far wall: raw, stage-1, stage-2",
                FIG13: "The gauge nearest the wall: MPS and the shallow-water estimate"}
    L += wall_force.force_md(run)
    L += overtopping_md(run)
    L += buffer_md(run)
    L += estimate_md(run)
    if figures:
        L += ["## Figures", ""]
        for name in figures:
            L += [f"![{captions[name]}]({name})", ""]
    if run["missing"]:
        seen = list(dict.fromkeys(run["missing"]))
        L += ["## Missing", "", "Missing from this run: " + "; ".join(seen) + ".", ""]
    return "\n".join(L)


def write_report(run_dir, out_dir) -> list[str]:
    """Figures and report.md for one run folder into out_dir (created); returns the file names written."""
    run = _read_run(run_dir)
    os.makedirs(out_dir, exist_ok=True)
    run["estimate"] = load_estimate(run)     # before the figures: fig13 draws it
    written = []
    for name, fn in ((FIG04, _fig_bottom), (FIG09, _fig_gauges), (FIG10, _fig_profile),
                     (FIG11, _fig_profiles), (SNAP, _fig_snapshot),
                     (wall_force.FIG, lambda r, path: wall_force.fig_force(r, path, plotting.pyplot())),
                     (FIG13, fig_estimate)):
        try:
            ok = fn(run, os.path.join(out_dir, name))
        except Exception as e:  # noqa: BLE001 - one bad data set must not cost the whole report
            run["missing"].append(f"{name} could not be drawn ({e.__class__.__name__}: {e})")
            plotting.pyplot().close("all")
            ok = False
        if ok:
            written.append(name)
    with open(os.path.join(out_dir, "report.md"), "w", encoding="utf-8") as f:
        f.write(_report_md(run, written))
    return written + ["report.md"]

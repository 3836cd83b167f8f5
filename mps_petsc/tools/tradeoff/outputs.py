"""The sweep's files: tradeoff.csv (and read_csv back), tradeoff.md and pareto.png."""
import csv
import os
import re

from ...post.plotting import pyplot, save
from .accuracy import PRIMARY, _finite, compare_to_finest
from .pareto_front import ERROR_TIE, mark_pareto
from .scenarios import SETTINGS

COLUMNS = ("scenario", "label") + SETTINGS + (
    "status", "particles", "steps", "wall_s", "total_s", "ms_per_step", "pstep_per_s_rank", "ksp_mean",
    "ksp_max", "max_courant", "hydro_err", "front_speed", "front_speed_err", "front_z_err",
    "front_vs_finest", "impact_t", "impulsive_pa", "standing_pa", "tanimoto_ratio", "impulsive_vs_finest",
    "standing_vs_finest", "error", "pareto", "reference", "note")


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def write_csv(rows, path):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([_cell(r.get(c)) for c in COLUMNS])
    os.replace(tmp, path)


def read_csv(path):
    """Rows back from tradeoff.csv, numbers as numbers (for re-drawing or --resume)."""
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            row = {}
            for k, v in r.items():
                if v == "":
                    row[k] = None
                elif k == "warm_start":
                    row[k] = v == "on"
                else:
                    try:
                        row[k] = int(v) if re.fullmatch(r"-?\d+", v) else float(v)
                    except ValueError:
                        row[k] = v
            out.append(row)
    return out


def _pct(v, nd=2, sign="+"):
    return "" if not _finite(v) else f"{100 * v:{sign}.{nd}f} %"


def _num(v, fmt):
    return "" if not _finite(v) else format(v, fmt)


MD_COLUMNS = {
    "hydrostatic": [("wall force err", lambda r: _pct(r.get("hydro_err")))],
    "dam_break": [("front err (MM)", lambda r: _pct(r.get("front_z_err"), 1, "")),
                  ("dZ/dT vs 1.35", lambda r: _pct(r.get("front_speed_err"), 1)),
                  ("front vs finest", lambda r: _pct(r.get("front_vs_finest"), 1, ""))],
    "flume": [("impulsive kPa", lambda r: _num(r.get("impulsive_pa") and r["impulsive_pa"] / 1e3, ".2f")),
              ("standing kPa", lambda r: _num(r.get("standing_pa") and r["standing_pa"] / 1e3, ".2f")),
              ("impulsive vs finest", lambda r: _pct(r.get("impulsive_vs_finest"), 1)),
              ("standing vs finest", lambda r: _pct(r.get("standing_vs_finest"), 1)),
              ("design / Tanimoto", lambda r: _num(r.get("tanimoto_ratio"), ".2f"))],
}


def write_markdown(rows, path, title="Speed against accuracy"):
    lines = [f"# {title}", "",
             "One run per row, one setting changed at a time around the base row, plus corners. "
             "Wall time is the time loop (summary.json wall_time_s); Pareto: no other row of the scenario "
             f"is as fast and as accurate on the primary error and better on one (errors within "
             f"{100 * ERROR_TIE:g} % of each other count as equal). Times on a shared machine are noisy "
             "(~±30 % between identical runs).", ""]
    for name in dict.fromkeys(r["scenario"] for r in rows):
        mine = [r for r in rows if r["scenario"] == name]
        lines += [f"## {name}: primary error {PRIMARY[name][1]}", ""]
        head = ["row", "l0", "C", "dt", "re dens/lap", "rtol", "pc", "reuse", "pc radius", "warm", "ranks", "status",
                "particles", "wall s", "ms/step", "kpart-steps/s/rank", "KSP mean/max"] + \
               [h for h, _ in MD_COLUMNS[name]] + ["Pareto"]
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in mine:
            status = r.get("status") or ""
            if status != "ok" and r.get("note"):
                status += ": " + str(r["note"]).replace("|", "/")[:120]
            cells = [r["label"] + (" (reference)" if r.get("reference") else ""),
                     _num(r.get("l0"), ".4g"), _num(r.get("courant"), ".3g"), _num(r.get("dt"), ".3g"),
                     f"{r.get('re_density'):g}/{r.get('re_laplacian'):g}", _num(r.get("rtol"), ".0e"),
                     str(r.get("pc")), str(r.get("pc_reuse")), _num(r.get("pc_radius"), "g"), _cell(r.get("warm_start")), str(r.get("ranks")),
                     status, _num(r.get("particles"), "d"), _num(r.get("wall_s"), ".1f"),
                     _num(r.get("ms_per_step"), ".1f"),
                     _num(r.get("pstep_per_s_rank") and r["pstep_per_s_rank"] / 1e3, ".0f"),
                     "" if not _finite(r.get("ksp_mean")) else f"{r['ksp_mean']:.1f}/{r.get('ksp_max')}"]
            cells += [f(r) for _, f in MD_COLUMNS[name]]
            cells.append("**yes**" if r.get("pareto") == "yes" else "")
            lines.append("| " + " | ".join(cells) + " |")
        front = sorted((r for r in mine if r.get("pareto") == "yes"), key=lambda r: r["wall_s"])
        if front:
            lines += ["", "Pareto front, fastest first: " + "; ".join(
                f"{r['label']} ({r['wall_s']:.1f} s, {100 * r['error']:.2f} %)" for r in front)]
        lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines))


def write_pareto_png(rows, path):
    plt = pyplot()
    names = list(dict.fromkeys(r["scenario"] for r in rows))
    fig, axes = plt.subplots(1, max(len(names), 1), figsize=(5.5 * max(len(names), 1), 4.5), squeeze=False)
    for ax, name in zip(axes[0], names):
        mine = [r for r in rows if r["scenario"] == name]
        pts = [r for r in mine if _finite(r.get("error")) and _finite(r.get("wall_s"))
               and not (name == "flume" and r.get("reference"))]
        pos = [r for r in pts if r["error"] > 0]
        ax.scatter([r["wall_s"] for r in pos], [r["error"] for r in pos], s=18, c="0.55", zorder=2)
        front = sorted((r for r in pos if r.get("pareto") == "yes"), key=lambda r: r["wall_s"])
        ax.plot([r["wall_s"] for r in front], [r["error"] for r in front], "o-", color="tab:red", ms=5,
                zorder=3, label="Pareto front")
        for r in pos:
            ax.annotate(r["label"], (r["wall_s"], r["error"]), fontsize=6, xytext=(3, 2),
                        textcoords="offset points")
        if pos:
            ax.set_xscale("log")
            ax.set_yscale("log")
        bad = [f"{r['label']}: {r.get('status')}" for r in mine if r.get("status") != "ok"]
        ref = [r["label"] for r in mine if r.get("reference") and name == "flume"]
        text = (["reference (finest, not drawn): " + ref[0]] if ref else []) + (["not ok: " + "; ".join(bad)] if bad else [])
        if text:   # under the axes, where it hides no point
            ax.text(0.0, -0.16, "\n".join(text), transform=ax.transAxes, fontsize=6, va="top", wrap=True)
        ax.margins(x=0.15, y=0.1)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("wall time of the time loop (s)")
        ax.set_ylabel(PRIMARY[name][1], fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        if front:
            ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    save(fig, path)


def write_outputs(rows, out):
    rows = mark_pareto(compare_to_finest([dict(r) for r in rows]))
    write_csv(rows, os.path.join(out, "tradeoff.csv"))
    write_markdown(rows, os.path.join(out, "tradeoff.md"))
    write_pareto_png(rows, os.path.join(out, "pareto.png"))
    return rows

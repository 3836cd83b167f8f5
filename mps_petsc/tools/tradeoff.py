"""`mps-flume tradeoff`: what each cost-saving setting does to the answer.

    mps-flume tradeoff [--quick] --out DIR [--ranks 1 2] [--scenarios hydrostatic dam_break flume]
                       [--repeat N] [--resume | --overwrite] [--dry-run]

One run per row, each `mpirun -n R mps-flume run ...` in a subprocess, varying one setting at a time
around a base point (particle spacing, Courant number, the two MPS radii, -ksp_rtol, preconditioner,
preconditioner reuse, warm start, rank count) plus a few corners, on three scenarios with a reference:
- hydrostatic: bottom pressure averaged over t >= 0.5 s against rho g h (h the lattice water depth);
- dam_break: the surge front against Martin & Moyce (1952), mean |dZ|/Z for T <= 3, and its speed;
- flume (1/30, T = 10 s): bottom impulsive and standing pressures against the sweep's finest run,
  and the design pressure against Tanimoto p1.
dt = C l0 / expected speed, the scene's own speed scale (`mps-flume check` prints it).
The last --ranks value runs every row; the others give the rank-count rows.
Writes DIR/tradeoff.csv (after every row), DIR/pareto.png and DIR/tradeoff.md; a run that fails is a
row with its status and message. --resume keeps the rows already measured in DIR/runs; --repeat N
runs each row N times and keeps the fastest (a shared machine only ever adds time).
"""
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from .. import data
from ..app.errors import UsageError, error
from ..post.plotting import pyplot, save

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CASES = data.path("cases")
MARTIN_MOYCE = data.path("martin_moyce_1952.csv")
A = 0.146          # dam-break column width (m), cases/dam_break.toml
MM_SPEED = 1.35    # Martin & Moyce front speed dZ/dT over 2 <= Z <= 3.5
HYDRO_AFTER = 0.5  # s: the hydrostatic average starts after the start-up transient
BASE = {"re_density": 4.0, "re_laplacian": 4.0, "rtol": 1e-8, "pc": "hypre", "pc_reuse": 1, "warm_start": True}
SETTINGS = ("l0", "courant", "dt", "re_density", "re_laplacian", "rtol", "pc", "pc_reuse", "warm_start",
            "ranks", "end_time")
COLUMNS = ("scenario", "label") + SETTINGS + (
    "status", "particles", "steps", "wall_s", "total_s", "ms_per_step", "pstep_per_s_rank", "ksp_mean",
    "ksp_max", "max_courant", "hydro_err", "front_speed", "front_speed_err", "front_z_err",
    "front_vs_finest", "impact_t", "impulsive_pa", "standing_pa", "tanimoto_ratio", "impulsive_vs_finest",
    "standing_vs_finest", "error", "pareto", "reference", "note")
# the error each scenario's Pareto front is drawn on
PRIMARY = {"hydrostatic": ("|hydro_err|", "|wall force / (rho g h^2 / 2) - 1|"),
           "dam_break": ("front_z_err", "mean |Z - Z_MM| / Z_MM, T <= 3"),
           "flume": ("max |impulsive, standing vs finest|", "max |p / p_finest - 1| (bottom)")}


@dataclass
class Scenario:
    name: str
    case: str                     # file in cases/
    end: float                    # s simulated
    l0: float                     # base spacing
    courant: float                # base Courant number
    l0s: tuple = ()               # the spacing sweep (base included or not)
    courants: tuple = ()
    timeout: float = 900.0        # s of wall time before a row is stopped
    factors: dict = field(default_factory=dict)   # setting -> values around the base
    corners: list = field(default_factory=list)   # dicts of settings; courant_x scales the base C

    def l0_text(self, l0):
        return f"a/{A / l0:.0f}" if self.name == "dam_break" else f"{l0:g}"


SOLVER_FACTORS = {"re_laplacian": (2.1, 3.1), "re_density": (2.1, 3.1), "rtol": (1e-4, 1e-6, 1e-10),
                  "pc": ("gamg", "jacobi", "bjacobi"), "pc_reuse": (5, 20), "warm_start": (False,)}
CORNERS = [{"label": "re 3.1/3.1", "re_density": 3.1, "re_laplacian": 3.1},
           {"label": "2C rtol 1e-5", "courant_x": 2.0, "rtol": 1e-5},
           {"label": "2C rtol 1e-5 re 3.1/3.1", "courant_x": 2.0, "rtol": 1e-5, "re_density": 3.1,
            "re_laplacian": 3.1},
           {"label": "C/2 rtol 1e-10", "courant_x": 0.5, "rtol": 1e-10}]


def _a(cells):
    """The dam-break spacing a / cells, rounded so the command line stays readable."""
    return float(f"{A / cells:.6g}")


def full_plan():
    return [
        Scenario("hydrostatic", "hydrostatic.toml", 2.0, 0.02, 0.05, (0.05, 0.025, 0.02, 0.0125),
                 (0.025, 0.05, 0.1, 0.2), 900, SOLVER_FACTORS, CORNERS),
        Scenario("dam_break", "dam_break.toml", 0.35, _a(20), 0.16, (_a(10), _a(20), _a(40)),
                 (0.08, 0.16, 0.32), 900, SOLVER_FACTORS, CORNERS),
        Scenario("flume", "flume_s30_T10.toml", 16.0, 0.1, 0.16, (0.1, 0.0625, 0.05), (0.1, 0.16, 0.25),
                 3600, SOLVER_FACTORS, CORNERS[:3]),
    ]


def quick_plan():
    """A few minutes on 2 cores: coarse lattices, the settings that matter most."""
    return [
        Scenario("hydrostatic", "hydrostatic.toml", 1.5, 0.05, 0.05, (), (0.1,), 300,
                 {"rtol": (1e-4, 1e-6), "pc": ("jacobi",), "re_density": (2.1,), "pc_reuse": (5,)},
                 [CORNERS[0], CORNERS[1], CORNERS[3]]),
        Scenario("dam_break", "dam_break.toml", 0.35, _a(10), 0.16, (_a(20),), (0.32,), 300,
                 {"rtol": (1e-4, 1e-6), "pc": ("gamg",), "warm_start": (False,)},
                 [CORNERS[0], CORNERS[1], CORNERS[3]]),
    ]


def _fmt_value(v):
    if isinstance(v, float) and 0 < v < 1e-3:
        return f"{v:.0e}"
    return ("on" if v else "off") if isinstance(v, bool) else f"{v:g}" if isinstance(v, float) else str(v)


def rows_of(sc, ranks):
    """The rows of one scenario: base first, then one factor at a time, then the corners."""
    base = {"scenario": sc.name, "l0": sc.l0, "courant": sc.courant, **BASE, "ranks": ranks[-1],
            "end_time": sc.end}
    rows, seen = [], set()

    def add(label, **change):
        row = {**base, **change, "label": label}
        key = tuple(row[k] for k in SETTINGS if k in row)
        if key not in seen:
            seen.add(key)
            rows.append(row)

    add("base")
    for l0 in sc.l0s:
        add(f"l0={sc.l0_text(l0)}", l0=l0)
    for c in sc.courants:
        add(f"C={c:g}", courant=c)
    for name, values in sc.factors.items():
        for v in values:
            add(f"{name}={_fmt_value(v)}", **{name: v})
    for r in ranks[:-1]:
        add(f"ranks={r}", ranks=r)
    for corner in sc.corners:
        c = dict(corner)
        label = c.pop("label")
        add(label, courant=sc.courant * c.pop("courant_x", 1.0), **c)
    return rows


def expected_speed(case_path, l0):
    """The scene's speed scale at this spacing (the tank's depends on l0)."""
    from ..case.schema import load_case
    from ..scene.build import make_scene
    return make_scene(load_case(case_path, [f"particles.l0={l0!r}"])).expected_speed


def with_dt(row, case_path):
    row = dict(row)
    row["dt"] = float(f"{row['courant'] * row['l0'] / expected_speed(case_path, row['l0']):.4g}")
    return row


def command(row, case_path, out):
    exe = os.path.join(os.path.dirname(sys.executable), "mps-flume")
    cli = [exe] if os.path.exists(exe) else [sys.executable, "-m", "mps_petsc.app.cli"]
    cmd = ["mpirun", "--oversubscribe", "-n", str(row["ranks"]), *cli, "run", case_path, "--out", out,
           "--overwrite", "--end-time", repr(row["end_time"]),
           "--set", f"particles.l0={row['l0']!r}", "--set", f"time.dt={row['dt']!r}",
           "--set", f"mps.re_density={row['re_density']!r}", "--set", f"mps.re_laplacian={row['re_laplacian']!r}",
           "--set", f"output.interval={10 * row['end_time']!r}"]
    if row["pc_reuse"] != 1:   # only then: the key is new, and the base rows must not depend on it
        cmd += ["--set", f"solver.pc_reuse={row['pc_reuse']}"]
    cmd += ["-ksp_rtol", f"{row['rtol']:g}", "-pc_type", row["pc"]]
    if not row["warm_start"]:
        cmd += ["-ksp_initial_guess_nonzero", "0"]
    return cmd


def _env():
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")


def _last_error(text):
    lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
    errs = [ln for ln in lines if ln.startswith("error:")]
    return (errs or lines or ["(no message)"])[-1][:300]


def run_row(row, case_path, out, timeout):
    """Run one row in `out`; the row with status, timings and the run's own figures (no errors yet)."""
    row = dict(row)
    os.makedirs(out, exist_ok=True)
    cmd = command(row, case_path, out)
    for name in ("summary.json", "probes.h5"):     # a rejected run writes none: no stale figures
        if os.path.exists(os.path.join(out, name)):
            os.remove(os.path.join(out, name))
    t0 = time.perf_counter()
    try:
        # own session: on a timeout the whole mpirun group (and only it) is stopped
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(),
                             cwd=ROOT, start_new_session=True)
    except OSError as e:
        return dict(row, status="crashed", note=f"cannot start {cmd[0]}: {e.strerror or e}"), {}
    try:
        stdout, stderr = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGTERM)
        stdout, stderr = p.communicate()
        row.update(status="timeout", note=f"stopped after {timeout:g} s")
    row["total_s"] = time.perf_counter() - t0
    with open(os.path.join(out, "run.log"), "w") as f:
        f.write(" ".join(cmd) + "\n\n" + stdout + stderr)
    summary = {}
    if os.path.exists(os.path.join(out, "summary.json")):
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    if "status" not in row:
        status = {0: "ok", 2: "rejected", 3: "failed"}.get(p.returncode, "crashed")
        row["status"] = status
        if status != "ok":
            row["note"] = ((summary.get("error") or _last_error(stderr)) if status == "failed"
                           else f"exit {p.returncode}: {_last_error(stderr)}")
    if summary:
        steps, wall = summary["steps"], summary["wall_time_s"]
        row.update(particles=summary["particles"], steps=steps, wall_s=wall, ms_per_step=1e3 * summary["step_s"],
                   pstep_per_s_rank=summary["particles"] * steps / wall / row["ranks"] if wall > 0 else None,
                   ksp_mean=summary["ksp_iterations"]["mean"], ksp_max=summary["ksp_iterations"]["max"],
                   max_courant=summary["max_courant"])
    return row, summary


# ---------------------------------------------------------------- errors against the references

def measure(row, out, summary, case_path):
    """Each scenario's own errors (before the finest-run comparisons, which need every row)."""
    from ..output.probes import read_probes
    from ..post.validation import front_errors, load_martin_moyce, wall_force_error
    probes = os.path.join(out, "probes.h5")
    try:
        if row["scenario"] == "hydrostatic":
            from ..case.schema import load_case
            from ..scene.build import make_scene
            case = load_case(case_path, [f"particles.l0={row['l0']!r}"])
            h = make_scene(case).fluid_height
            rho_g_h = case["physics"]["rho"] * case["physics"]["g"] * h
            # the side wall's force, rho g h^2 / 2 per metre (the floor probe averages over 4 l0 and reads low)
            row["hydro_err"] = wall_force_error(probes, rho_g_h * h / 2, after=HYDRO_AFTER)
        elif row["scenario"] == "dam_break":
            speed, err = front_errors(probes, A, load_martin_moyce(MARTIN_MOYCE))
            row.update(front_speed=speed, front_speed_err=speed / MM_SPEED - 1, front_z_err=err)
            d = read_probes(probes)
            row["_front"] = (d["time"] * math.sqrt(2 * 9.81 / A), d["front"] / A)
        elif row["scenario"] == "flume":
            b, fl = summary["probes"].get("bottom", {}), summary.get("flume") or {}
            row.update(impact_t=summary.get("impact_time"), impulsive_pa=b.get("impulsive_pa"),
                       standing_pa=b.get("standing_pa"), tanimoto_ratio=(fl.get("tanimoto") or {}).get("ratio"))
            if row["impact_t"] is None:
                row["note"] = "no impact on the wall before the end"
    except (ValueError, KeyError, TypeError, OSError, np.linalg.LinAlgError) as e:
        row["note"] = f"no error measured: {type(e).__name__}: {e}"
    return row


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _fineness(row):
    """Sort key: the finest run is the smallest l0, then dt, then the tightest rtol."""
    return (row["l0"], row["dt"], row["rtol"], -row["re_laplacian"])


def compare_to_finest(rows):
    """Per scenario: the finest ok run is the reference; the others' distance to it; the primary error."""
    mm_T = None
    for name in {r["scenario"] for r in rows}:
        mine = [r for r in rows if r["scenario"] == name and r.get("status") == "ok"]
        ref = min(mine, key=_fineness) if mine and name in ("dam_break", "flume") else None
        if ref is not None:
            ref["reference"] = "yes"
        for r in mine:
            if name == "dam_break" and ref.get("_front") and r.get("_front"):
                if mm_T is None:
                    from ..post.validation import load_martin_moyce
                    T, _ = load_martin_moyce(MARTIN_MOYCE)
                    mm_T = T[T <= 3]
                z = np.interp(mm_T, *r["_front"])
                z_ref = np.interp(mm_T, *ref["_front"])
                r["front_vs_finest"] = float(np.mean(np.abs(z - z_ref) / z_ref))
            if name == "flume" and r is not ref:
                for k in ("impulsive_pa", "standing_pa"):
                    if _finite(r.get(k)) and _finite(ref.get(k)) and ref[k] > 0:
                        r[k.replace("_pa", "_vs_finest")] = r[k] / ref[k] - 1
    for r in rows:
        r["error"] = primary_error(r)
    return rows


def primary_error(r):
    if r.get("status") != "ok":
        return None
    if r["scenario"] == "hydrostatic":
        return abs(r["hydro_err"]) if _finite(r.get("hydro_err")) else None
    if r["scenario"] == "dam_break":
        return r.get("front_z_err") if _finite(r.get("front_z_err")) else None
    if r["scenario"] == "flume":
        v = [abs(r[k]) for k in ("impulsive_vs_finest", "standing_vs_finest") if _finite(r.get(k))]
        return max(v) if len(v) == 2 else None
    return None


def pareto(points, tie=0.0):
    """Indices of the points (time, error) that no other point beats: no slower and no worse, and
    faster or better. Errors within `tie` (relative) of each other count as equal."""
    def same(a, b):
        return abs(a - b) <= tie * max(abs(a), abs(b))

    def beats(j, i):
        (tj, ej), (ti, ei) = points[j], points[i]
        no_worse = ej <= ei or same(ej, ei)
        return tj <= ti and no_worse and (tj < ti or (ej < ei and not same(ej, ei)))

    return [i for i in range(len(points)) if not any(beats(j, i) for j in range(len(points)) if j != i)]


ERROR_TIE = 0.005   # errors that agree to 0.5 % are the same answer: the faster row wins


def mark_pareto(rows):
    for name in dict.fromkeys(r["scenario"] for r in rows):
        idx = [k for k, r in enumerate(rows) if r["scenario"] == name and _finite(r.get("error"))
               and _finite(r.get("wall_s")) and not (name == "flume" and r.get("reference"))]
        for k in idx:
            rows[k]["pareto"] = ""
        for j in pareto([(rows[k]["wall_s"], rows[k]["error"]) for k in idx], ERROR_TIE):
            rows[idx[j]]["pareto"] = "yes"
    return rows


# ---------------------------------------------------------------- CSV, markdown, figure

def _cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def write_csv(rows, path):
    import csv
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([_cell(r.get(c)) for c in COLUMNS])
    os.replace(tmp, path)


def read_csv(path):
    """Rows back from tradeoff.csv, numbers as numbers (for re-drawing or --resume)."""
    import csv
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
        head = ["row", "l0", "C", "dt", "re dens/lap", "rtol", "pc", "reuse", "warm", "ranks", "status",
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
                     str(r.get("pc")), str(r.get("pc_reuse")), _cell(r.get("warm_start")), str(r.get("ranks")),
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


# ---------------------------------------------------------------- the sweep

def _slug(text):
    return re.sub(r"[^A-Za-z0-9.]+", "_", text).strip("_")


def plan(scenarios, ranks):
    """[(scenario, row with dt, run-folder name)] in run order."""
    out = []
    for sc in scenarios:
        case_path = os.path.join(CASES, sc.case)
        for k, row in enumerate(rows_of(sc, ranks)):
            out.append((sc, with_dt(row, case_path), f"{sc.name}-{k:02d}-{_slug(row['label'])}"))
    return out


def run_best(row, case_path, out, timeout, repeat):
    """run_row `repeat` times; the fastest repeat's timings stand for the row (load only adds time).
    The run is deterministic for a given rank count, so the last repeat's outputs serve for the errors."""
    best = None
    for _ in range(repeat):
        done, summary = run_row(row, case_path, out, timeout)
        if done["status"] != "ok":
            return done, summary
        if best is None or done["wall_s"] < best[0]["wall_s"]:
            best = (done, summary)
    return best[0], summary


def sweep(scenarios, ranks, out, resume=False, repeat=1, log=print):
    """Run every row (or reuse it from out/runs with resume), writing the outputs after each row."""
    rows = []
    todo = plan(scenarios, ranks)
    for n, (sc, row, folder) in enumerate(todo, 1):
        run_dir = os.path.join(out, "runs", folder)
        case_path = os.path.join(CASES, sc.case)
        saved = os.path.join(run_dir, "row.json")
        measured = None
        if resume and os.path.exists(saved):
            with open(saved) as f:
                measured = json.load(f)
            if measured.get("command") != command(row, case_path, run_dir)[1:]:
                measured = None            # the plan changed since: run it again
        if measured is None:
            done, summary = run_best(row, case_path, run_dir, sc.timeout, repeat)
            if done["status"] == "ok":
                done = measure(done, run_dir, summary, case_path)
            measured = dict(done, command=command(row, case_path, run_dir)[1:])
            if "_front" in measured:
                measured["_front"] = [np.asarray(a).tolist() for a in measured["_front"]]
            with open(saved, "w") as f:
                json.dump(measured, f)
        measured.pop("command", None)
        if measured.get("_front"):
            measured["_front"] = tuple(np.asarray(a) for a in measured["_front"])
        rows.append(measured)
        log(f"[{n}/{len(todo)}] {sc.name} {row['label']}: {measured['status']}"
            + (f", {measured['wall_s']:.1f} s" if _finite(measured.get("wall_s")) else "")
            + (f" ({measured['note']})" if measured.get("note") else ""))
        write_outputs(rows, out)
    return write_outputs(rows, out)


# ---------------------------------------------------------------- command line

def parse(argv):
    opts = {"quick": False, "out": None, "ranks": [1, 2], "scenarios": None, "resume": False,
            "overwrite": False, "dry_run": False, "repeat": 1}
    k = 0
    while k < len(argv):
        w = argv[k]
        if w in ("-h", "--help"):
            raise UsageError(__doc__.split("\n\n")[1])
        if w in ("--quick", "--resume", "--overwrite", "--dry-run"):
            opts[w[2:].replace("-", "_")] = True
        elif w in ("--out", "--repeat"):
            if k + 1 >= len(argv):
                raise UsageError(f"{w}: needs a value")
            opts[w[2:]] = argv[k + 1]
            k += 1
        elif w in ("--ranks", "--scenarios"):
            values = []
            while k + 1 < len(argv) and not argv[k + 1].startswith("--"):
                values.append(argv[k + 1])
                k += 1
            if not values:
                raise UsageError(f"{w}: needs at least one value")
            if w == "--ranks":
                if not all(re.fullmatch(r"[1-9]\d*", v) for v in values):
                    raise UsageError(f"--ranks: expected positive integers, got {' '.join(values)}")
                opts["ranks"] = [int(v) for v in values]
            else:
                opts["scenarios"] = values
        else:
            raise UsageError(f"{w}: unknown flag or argument")
        k += 1
    if opts["out"] is None:
        raise UsageError("--out is needed for tradeoff")
    if not re.fullmatch(r"[1-9]\d*", str(opts["repeat"])):
        raise UsageError(f"--repeat: expected a positive integer, got {opts['repeat']!r}")
    opts["repeat"] = int(opts["repeat"])
    if opts["resume"] and opts["overwrite"]:
        raise UsageError("--resume and --overwrite: choose one")
    return opts


def main(argv):
    try:
        opts = parse(argv)
        scenarios = quick_plan() if opts["quick"] else full_plan()
        known = [s.name for s in scenarios]
        if opts["scenarios"]:
            for name in opts["scenarios"]:
                if name not in known:
                    raise UsageError(f"--scenarios: unknown scenario {name!r} (one of {', '.join(known)})")
            scenarios = [s for s in scenarios if s.name in opts["scenarios"]]
        out = opts["out"]
        if os.path.exists(out) and not os.path.isdir(out):
            raise UsageError(f"--out {out}: exists and is not a folder")
        if not opts["dry_run"] and os.path.isdir(out) and os.listdir(out) and not (opts["resume"] or opts["overwrite"]):
            raise UsageError(f"--out {out}: folder is not empty (use --resume to keep its rows, "
                             f"--overwrite to measure them again)")
    except UsageError as e:
        return error(str(e))
    todo = plan(scenarios, opts["ranks"])
    if opts["dry_run"]:
        for sc, row, folder in todo:
            print(folder + ": " + " ".join(command(row, os.path.join(CASES, sc.case),
                                                   os.path.join(out, "runs", folder))[4:]))
        print(f"{len(todo)} rows")
        return 0
    if opts["overwrite"] and os.path.isdir(os.path.join(out, "runs")):
        shutil.rmtree(os.path.join(out, "runs"))
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    t0 = time.perf_counter()
    rows = sweep(scenarios, opts["ranks"], out, resume=opts["resume"], repeat=opts["repeat"])
    ok = sum(r["status"] == "ok" for r in rows)
    print(f"tradeoff: {len(rows)} rows ({ok} ok) in {time.perf_counter() - t0:.0f} s; "
          f"{out}/tradeoff.csv, tradeoff.md, pareto.png")
    return 0

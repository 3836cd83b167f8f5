"""Benchmarks (not tests): dam-break runs at a given resolution and rank count, timed phases.

    python -m mps_petsc.tools.benchmark phases  [--cells 90 175] [--ranks 1 2] [--steps 30] [--re 4.0 2.1]
    python -m mps_petsc.tools.benchmark flume   [--l0 0.02] [--ranks 1 2] [--steps 20] [--re 4.0 2.1] [--at 0 3 ...]
                                                [--repeat 3]
                                                [--variant KEY=VALUE[,KEY=VALUE] ...]  (settings compared, interleaved)
    python -m mps_petsc.tools.benchmark scaling [--cells 175] [--ranks 1 2 3 4] [--steps 20]
    python -m mps_petsc.tools.benchmark seed    (flume at the seed's l0 = 0.02 m, dt = 0.002 s, the default
                                                 radii, 1 and 2 ranks, with the time the 7,250 steps would take)
Time loop only (start-up and numba compilation are reported apart). Ranks beyond the machine's
cores run oversubscribed: they check correctness, their times mean nothing.
"""
import argparse
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile

import numpy as np

from .. import data

SEED_STEPS = 7250   # the seed case to 14.5 s (impact plus 2 s) at dt = 0.002 s
PHASES = ("neighbors", "assembly", "solve", "halo", "probes", "other")
CASES = data.path("cases")
CASE = os.path.join(CASES, "dam_break.toml")
FLUME = os.path.join(CASES, "flume_s30_T10.toml")


def _launch(ranks, case, out, l0, dt, end, extra, restart=False):
    """`mps-flume run` of the case at l0, dt to `end` under mpirun; its summary."""
    cmd = ["mpirun", "--oversubscribe", "-n", str(ranks), os.path.join(os.path.dirname(sys.executable), "mps-flume"),
           "run", case, "--out", out, "--restart" if restart else "--overwrite", "--set", f"particles.l0={l0}",
           "--set", f"time.dt={dt}", "--set", "output.interval=100", "--end-time", repr(end), *extra]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode:
        sys.exit(f"benchmark run failed: {' '.join(cmd)}\n{r.stderr}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def run_one(cells, ranks, steps, out, extra=(), case=CASE, l0=None, dt=None):
    """The dam break at l0 = a/cells, dt scaled to keep the case's Courant number (or the case
    given at l0, dt); its summary."""
    if l0 is None:
        l0, dt = 0.146 / cells, 0.0005 * 20 / cells
    return _launch(ranks, case, out, l0, dt, dt * steps, extra)


def segment(ranks, steps, out, start, extra, case, l0, dt):
    """The phases of `steps` steps from the checkpoint in `start` (a run to some time t): the run goes
    on in a copy of that folder with --restart; its summary minus the checkpoint's is the segment."""
    shutil.copytree(start, out)
    with open(os.path.join(out, "summary.json")) as f:
        before = json.load(f)
    s = _launch(ranks, case, out, l0, dt, before["end_time"] + dt * steps, extra, restart=True)
    its = s["ksp_iterations"]["mean"] * s["steps"] - before["ksp_iterations"]["mean"] * before["steps"]
    s["steps"] -= before["steps"]
    s["ksp_iterations"] = {**s["ksp_iterations"], "mean": its / s["steps"]}   # the segment's own
    s["pc_setups"] -= before.get("pc_setups", 0)
    s["wall_time_s"] -= before["wall_time_s"]
    s["step_s"] = s["wall_time_s"] / s["steps"]
    s["phase_seconds"] = {k: v - before["phase_seconds"].get(k, 0.0) for k, v in s["phase_seconds"].items()}
    s["startup_s"] -= before["startup_s"]
    return s


def variant_args(var):
    """A variant's command-line arguments: each comma-separated item a --set KEY=VALUE, or PETSc flags
    (an item starting with '-', e.g. "-ksp_rtol 1e-6"), which a restart takes where a changed
    solver.options would make it another case."""
    return [a for kv in var.split(",") if kv.strip()
            for a in (shlex.split(kv) if kv.strip().startswith("-") else ("--set", kv))]


def start_run(args, tmp, re, at, extra):
    """The flume run to time `at` (on the most ranks asked for) that the timed steps restart from: the
    run to the next earlier `at` continued, so a list of times costs one run to the last."""
    start = os.path.join(tmp, f"{re}-l0{args.l0:g}-dt{args.dt:g}-start-{at:g}")
    if not os.path.exists(start):
        earlier = [t for t in args.at if 0 < t < at]
        if earlier:
            shutil.copytree(start_run(args, tmp, re, max(earlier), extra), start)
            _launch(max(args.ranks), FLUME, start, args.l0, args.dt, at, extra, restart=True)
        else:
            run_one(None, max(args.ranks), at / args.dt, start, extra, FLUME, args.l0, args.dt)
    return start


def phases(args, tmp):
    print(f"{'particles':>9} {'re/l0':>5} {'t0 s':>5} {'ranks':>5} {'ms/step':>8} " + " ".join(f"{p:>9}" for p in PHASES)
          + f" {'rest/solve':>10} {'KSP it':>6} {'AMG/step':>8} {'p-steps/s/rank':>14} {'start-up s':>10} {'builds':>6}"
          + (f" {'7250 steps':>10}" if args.what == "seed" else ""))
    runs = ([dict(l0=args.l0, dt=args.dt, case=FLUME)] if args.what in ("flume", "seed")
            else [dict(cells=c) for c in args.cells])
    variants = args.variant or [""]
    configs = [(spec, re, ranks, var, at) for spec in runs for at in args.at for re in args.re
               for ranks in args.ranks for var in variants]
    rows = {k: [] for k in range(len(configs))}
    for rep in range(args.repeat):  # repeats interleaved, so that a noisy minute hits every config alike
        for k, (spec, re, ranks, var, at) in enumerate(configs):
            extra = (*(("--set", f"mps.re_density={re}", "--set", f"mps.re_laplacian={re}") if re else ()),
                     *variant_args(var))
            out = os.path.join(tmp, f"{re}-{ranks}-{k}-{rep}")
            shutil.rmtree(out, ignore_errors=True)   # a --work folder's leftover of an interrupted call
            if at:  # the steps after a run to `at` (on the most ranks asked for), restarted
                s = segment(ranks, args.steps, out, start_run(args, tmp, re, at, extra), extra, FLUME,
                            args.l0, args.dt)
            else:
                s = run_one(spec.get("cells"), ranks, args.steps, out, extra, spec.get("case", CASE),
                            spec.get("l0"), spec.get("dt"))
            shutil.rmtree(out)
            ph, n = s["phase_seconds"], s["steps"]
            rows[k].append([1e3 * s["step_s"]] + [1e3 * ph[p] / n for p in PHASES]
                           + [sum(ph[p] for p in PHASES if p != "solve") / ph["solve"], s["ksp_iterations"]["mean"],
                              s["particles"] * n / s["wall_time_s"] / ranks, s["startup_s"], s["halo_builds"],
                              s["particles"], s["pc_setups"] / n])
    for k, (spec, re, ranks, var, at) in enumerate(configs):
        v = np.median(np.array(rows[k]), axis=0)
        ratios = [r[7] for r in rows[k]]
        print(f"{v[12]:>9.0f} {re or 'case':>5} {at:>5g} {ranks:>5} {v[0]:>8.1f} " + " ".join(f"{x:>9.2f}" for x in v[1:7])
              + f" {v[7]:>10.2f} {v[8]:>6.1f} {v[13]:>8.2f} {v[9]:>14.0f} {v[10]:>10.1f} {v[11]:>6.0f}"
              + (f" {v[0] * SEED_STEPS / 6e4:>8.0f} min" if args.what == "seed" else "")
              + (f"   {min(ratios):.2f}-{max(ratios):.2f}" if len(ratios) > 1 else "") + (f"   {var}" if var else ""))
    print(f"medians of {args.repeat} runs each; phase columns: ms per step, maximum over ranks; time loop only; "
          "rest/solve: every phase but the KSP solve over the solve (last column: its range over the runs); "
          "builds: halo builds (migration, cell order, new ghosts) in the steps; AMG/step: preconditioner setups "
          "per step" + (f"; 7250 steps: this step time times the seed case's {SEED_STEPS} steps (from rest: "
                        "the developed wave costs more, 0.61 s a step on 2 ranks before the AMG tuning)"
                        if args.what == "seed" else "")
          + "; t0: the steps timed start from rest (0) or from a run to that time, restarted")


def scaling(args, tmp):
    cores = os.cpu_count() or 1
    print(f"{'particles':>9} {'ranks':>5} {'ms/step':>8} {'speed-up':>8} {'efficiency':>10} "
          f"{'halo %':>6} {'imbalance':>9}")
    base = None
    for ranks in args.ranks:
        s = run_one(args.cells[0], ranks, args.steps, os.path.join(tmp, f"s-{ranks}"))
        ms = 1e3 * s["step_s"]
        base = base or ms * ranks
        speedup = base / ms
        note = "  (oversubscribed: correctness only)" if ranks > cores else ""
        print(f"{s['particles']:>9} {ranks:>5} {ms:>8.1f} {speedup:>8.2f} {100 * speedup / ranks:>9.0f}% "
              f"{100 * s['phase_seconds']['halo'] / s['wall_time_s']:>6.1f} {s['imbalance']:>9.3f}{note}")
    print("halo %: halo exchange + migration + rebalancing share of the step (maximum over ranks)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("phases", "flume", "scaling", "seed"))
    ap.add_argument("--re", type=float, nargs="+", default=[None], help="re/l0 of both radii (default: the case's)")
    ap.add_argument("--l0", type=float, default=0.02, help="flume spacing (0.02: ~74k particles)")
    ap.add_argument("--dt", type=float, default=0.002)
    ap.add_argument("--cells", type=int, nargs="+", help="a / l0 of the dam break (90: ~20k, 175: ~70k particles)")
    ap.add_argument("--ranks", type=int, nargs="+")
    ap.add_argument("--steps", type=int)
    ap.add_argument("--repeat", type=int, default=3, help="runs of each configuration (medians are printed)")
    ap.add_argument("--variant", nargs="+", metavar="KEY=VALUE[,KEY=VALUE]",
                    help="settings to compare, interleaved: each a comma-separated list of --set values "
                         "and PETSc flags (\"-ksp_rtol 1e-6\")")
    ap.add_argument("--work", help="folder for the runs (default: a temporary one); the runs to --at times "
                                   "are kept there and reused by the next call with the same --work")
    ap.add_argument("--at", type=float, nargs="+", default=[0.0],
                    help="flume: time the steps from rest (0) and/or after a run to these times (s)")
    args = ap.parse_args()
    default = {"phases": ([90, 175], [1, 2], 30), "flume": ([0], [1, 2], 20), "seed": ([0], [1, 2], 20),
               "scaling": ([175], [1, 2, 3, 4], 20)}[args.what]
    args.cells, args.ranks, args.steps = args.cells or default[0], args.ranks or default[1], args.steps or default[2]
    if args.work:
        os.makedirs(args.work, exist_ok=True)
        (scaling if args.what == "scaling" else phases)(args, args.work)
        return
    with tempfile.TemporaryDirectory() as tmp:
        (scaling if args.what == "scaling" else phases)(args, tmp)


if __name__ == "__main__":
    main()

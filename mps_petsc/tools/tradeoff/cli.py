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
# The command line: its flags, the checks of --out, the dry run, the sweep. The docstring is the
# command's help (app/parser.py shows it for `mps-flume tradeoff --help`).
import os
import re
import shutil
import time

from ...app.errors import UsageError, error
from .run import command, sweep
from .scenarios import CASES, full_plan, plan, quick_plan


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

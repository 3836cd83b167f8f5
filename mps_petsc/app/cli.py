"""mps-flume: run, check, report, stabilize.

    mps-flume run CASE --out DIR [--overwrite] [--end-time T] [--set sec.key=value ...] [--preset P]
                  [--checkpoint-wall S] [--restart] [PETSc flags]
    mps-flume check CASE [--set ...] [--preset fast|balanced|accurate]
    mps-flume report DIR [--out DIR/report]      (a folder of runs: the sweep report)
    mps-flume tradeoff [--quick] --out DIR [--ranks 1 2] [--scenarios ...] [--resume | --overwrite]
    mps-flume stabilize RECORD.csv --out OUT.csv [--half-width S] [--median-window S]
                        [--impulsive-window S] [--threshold PA]

A run writes DIR/checkpoint.h5 at its end, every output.checkpoint_interval simulated seconds,
every --checkpoint-wall S seconds of wall-clock time, and on SIGTERM/SIGINT (then exits 143/130).
--restart continues the run in DIR from it: the same command line (CASE and its --set options),
plus --restart and, to go on past the old end, a later --end-time.

Words that start with a single dash (-ksp_type cg, -pc_type gamg, -log_view) go to PETSc
untouched; bad input gives one line `error: ...` and exit 2, a run that goes wrong exit 3.
"""
import os
import sys

USAGE = __doc__.split("\n\n")[1]


class UsageError(Exception):
    pass


def split_petsc(argv):
    """Separate PETSc options (single dash) and their values from our own arguments."""
    ours, petsc = [], []
    k = 0
    while k < len(argv):
        w = argv[k]
        if w.startswith("-") and not w.startswith("--") and len(w) > 1 and not _number(w):
            petsc.append(w)
            if k + 1 < len(argv) and (not argv[k + 1].startswith("-") or _number(argv[k + 1])):
                petsc.append(argv[k + 1])
                k += 1
        else:
            ours.append(w)
        k += 1
    return ours, petsc


def _number(w):
    try:
        float(w)
        return True
    except ValueError:
        return False


def parse(argv):
    ours, petsc = split_petsc(argv)
    if not ours or ours[0] in ("-h", "--help", "help"):
        raise UsageError(USAGE)
    cmd, rest = ours[0], ours[1:]
    if cmd not in ("run", "check", "report", "stabilize"):
        raise UsageError(f"unknown command {cmd!r}\n{USAGE}")
    opts = {"cmd": cmd, "case": None, "out": None, "overwrite": False, "end_time": None, "set": [],
            "petsc": petsc, "half_width": None, "median_window": None, "impulsive_window": None,
            "threshold": None, "restart": False, "checkpoint_wall": None, "preset": None}
    flags_with_value = {"--out": "out", "--end-time": "end_time", "--set": "set", "--checkpoint-wall": "checkpoint_wall",
                        "--preset": "preset"}
    if cmd == "stabilize":
        flags_with_value = {"--out": "out", "--half-width": "half_width", "--median-window": "median_window",
                            "--impulsive-window": "impulsive_window", "--threshold": "threshold"}
    elif cmd == "report":
        flags_with_value = {"--out": "out"}
    k = 0
    while k < len(rest):
        w = rest[k]
        key, _, inline = w.partition("=") if w.startswith("--") else (w, "", "")
        if key in flags_with_value:
            if inline:
                value = inline
            elif k + 1 < len(rest):
                value = rest[k + 1]
                k += 1
            else:
                raise UsageError(f"{key}: needs a value")
            name = flags_with_value[key]
            if name == "set":
                opts["set"].append(value)
            else:
                opts[name] = value
        elif w == "--overwrite":
            opts["overwrite"] = True
        elif w == "--restart" and cmd == "run":
            opts["restart"] = True
        elif w.startswith("--"):
            raise UsageError(f"{w}: unknown flag")
        elif opts["case"] is None:
            opts["case"] = w
        else:
            raise UsageError(f"{w}: unexpected argument (one case file per run)")
        k += 1
    if opts["preset"] is not None:
        from ..case.presets import names
        if opts["preset"] not in names():
            raise UsageError(f"--preset: must be one of {', '.join(names())}, got {opts['preset']!r}")
        opts["set"].append(f"case.preset={opts['preset']}")   # after the --set words: the flag wins
    if opts["case"] is None:
        raise UsageError({"report": "a run folder is needed", "stabilize": "a record (CSV) is needed"}.get(
            cmd, "a case file is needed"))
    if cmd in ("run", "stabilize") and opts["out"] is None:
        raise UsageError(f"--out is needed for {cmd}")
    if opts["restart"] and opts["overwrite"]:
        raise UsageError("--restart: continues the run in --out, which --overwrite would delete")
    for key in ("half_width", "median_window", "impulsive_window", "threshold", "checkpoint_wall", "end_time"):
        if opts[key] is not None:
            flag = "--" + key.replace("_", "-")
            try:
                opts[key] = float(opts[key])
            except ValueError:
                raise UsageError(f"{flag}: expected a number, got {opts[key]!r}") from None
            if not (0 < opts[key] < float("inf")):
                raise UsageError(f"{flag}: must be > 0 and finite, got {opts[key]}")
    return opts


def is_rank0():
    """Without starting MPI: mpirun tells each process its rank in the environment."""
    for var in ("OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "SLURM_PROCID"):
        if var in os.environ:
            return os.environ[var] == "0"
    return True


def error(msg, code=2):
    if is_rank0():
        print(msg if msg.startswith("usage") or "\n" in msg else f"error: {msg}", file=sys.stderr)
    return code


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["tradeoff"]:          # a sweep of runs: its own flags (see tools/tradeoff.py)
        from ..tools.tradeoff import main as tradeoff
        return tradeoff(argv[1:])
    from ..case.schema import CaseError, load_case
    try:
        opts = parse(argv)
        if opts["cmd"] == "report":
            return report(opts)
        if opts["cmd"] == "stabilize":
            return stabilize(opts)
        case = load_case(opts["case"], opts["set"])
    except (UsageError, CaseError) as e:
        return error(str(e))
    if opts["cmd"] == "check":
        from .check import check_report
        try:
            text = check_report(case, opts["case"])
        except CaseError as e:
            return error(str(e))
        if is_rank0():
            print(text)
        return 0
    from .run import run
    return run(case, opts)


def report(opts):
    from ..post.report import write_report, write_sweep_report
    run_dir = opts["case"]
    if not os.path.isdir(run_dir):
        raise UsageError(f"{run_dir}: not a folder")
    sweep = not os.path.exists(os.path.join(run_dir, "summary.json"))
    if sweep and not any(os.path.exists(os.path.join(run_dir, d, "summary.json")) for d in os.listdir(run_dir)):
        raise UsageError(f"{run_dir}: no summary.json in it or in its folders (not a run or a sweep)")
    out = opts["out"] or os.path.join(run_dir, "report")
    files = (write_sweep_report if sweep else write_report)(run_dir, out)
    print(f"{'sweep ' if sweep else ''}report in {out}: " + ", ".join(files))
    return 0


def stabilize(opts):
    from ..post.stabilization import AVERAGE_HALF_WIDTH, MEDIAN_WINDOW, StabilizeError, stabilize_csv
    try:
        r = stabilize_csv(opts["case"], opts["out"], opts["half_width"] or AVERAGE_HALF_WIDTH,
                          opts["median_window"] or MEDIAN_WINDOW, opts["impulsive_window"] or 0.5,
                          opts["threshold"])
    except StabilizeError as e:
        return error(str(e))

    def pa(v, t):
        return "none" if t is None else f"{v:.1f} Pa at t = {t:.3f} s"

    impact = "none" if r["impact_time"] is None else f"at t = {r['impact_time']:.3f} s"
    print(f"{opts['out']}: impact {impact}; "
          f"impulsive {pa(r['impulsive_pa'], r['impulsive_t'])}; standing {pa(r['standing_pa'], r['standing_t'])}; "
          f"design {r['design_pa']:.1f} Pa")
    return 0


if __name__ == "__main__":
    sys.exit(main())

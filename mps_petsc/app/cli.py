"""mps-flume: run, check, estimate, report, stabilize, buffer, tradeoff (argparse subcommands).

    mps-flume run CASE --out DIR [--overwrite] [--end-time T] [--set sec.key=value ...] [--preset P]
                  [--checkpoint-wall S] [--restart] [--progress-every S] [PETSc flags]
    mps-flume check CASE [--set ...] [--preset none|fast|balanced|accurate]
    mps-flume estimate CASE [--out DIR] [--end-time T] [--cells N | --dx DX] [--set ...]
    mps-flume report DIR [--out DIR/report]      (a folder of runs: the sweep report)
    mps-flume stabilize RECORD.csv --out OUT.csv [--half-width S] [--median-window S]
                        [--impulsive-window S] [--threshold PA]
    mps-flume buffer DIR [--pad-thickness M ...] [--face-mass X] [--pad-size X] [--hardness X]
                     [--area-ratio X] [--damping X] [--out DIR/buffer]
    mps-flume tradeoff [--quick] --out DIR [--ranks 1 2] [--scenarios ...] [--resume | --overwrite]
    mps-flume --version;  mps-flume COMMAND --help

A run writes DIR/checkpoint.h5 at its end, every output.checkpoint_interval simulated seconds,
every --checkpoint-wall S seconds of wall-clock time, and on SIGTERM/SIGINT (then exits 143/130).
--restart continues the run in DIR from it: the same command line (CASE and its --set options),
plus --restart and, to go on past the old end, a later --end-time. Its progress goes to stderr:
a bar on a terminal, one line every --progress-every S seconds in a batch log (0: none).

Words that start with a single dash go to PETSc untouched; the flags and their checks are
app/parser.py. Bad input gives one line `error: ...` on rank 0 and exit 2, a run that goes wrong
exit 3. `tradeoff` parses its own flags (tools/tradeoff/cli.py): main hands it the rest as it is.
"""
import importlib.metadata
import os
import sys
import tomllib

from ..case.errors import CaseError
from ..case.load import load_case
from ..post.report import write_report, write_sweep_report
from ..post.stabilization import StabilizeError, stabilize_csv
from ..tools import tradeoff
from .buffer import run_buffer
from .check import check_report
from .errors import UsageError, error, is_rank0
from .estimate import run_estimate
from .parser import parse
from .run import run

PYPROJECT = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                         "pyproject.toml")
HELP = ("-h", "--help")


def version():
    """The installed package's version; from pyproject.toml when run from a source tree not installed."""
    try:
        return importlib.metadata.version("mps_petsc")
    except importlib.metadata.PackageNotFoundError:
        try:
            with open(PYPROJECT, "rb") as f:
                return tomllib.load(f)["project"]["version"]
        except (OSError, KeyError, tomllib.TOMLDecodeError):
            return "unknown"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    if argv[:1] == ["tradeoff"] and not set(HELP) & set(argv[1:]):
        return tradeoff.main(argv[1:])          # a sweep of runs: its own flags (tools/tradeoff/cli.py)
    try:
        opts = parse(argv)
        if opts["cmd"] == "version":
            if is_rank0():
                print(f"mps-flume {version()}")
            return 0
        if opts["cmd"] == "report":
            return report(opts)
        if opts["cmd"] == "stabilize":
            return stabilize(opts)
        if opts["cmd"] == "buffer":
            return run_buffer(opts)
        case = load_case(opts["case"], opts["set"])
        if opts["cmd"] == "check":
            text = check_report(case, opts["case"])
            if is_rank0():
                print(text)
            return 0
        if opts["cmd"] == "estimate":
            return run_estimate(case, opts)
    except (UsageError, CaseError) as e:
        return error(str(e))
    except SystemExit as e:                    # --help: printed, exit 0
        return e.code
    return run(case, opts)


def report(opts):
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
    try:
        r = stabilize_csv(opts["case"], opts["out"], opts["half_width"], opts["median_window"],
                          opts["impulsive_window"], opts["threshold"])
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

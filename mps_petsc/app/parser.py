"""mps-flume's command line as argparse subcommands (app/cli.py runs what they ask).

Words that start with a single dash (-ksp_type cg, -pc_type gamg, -log_view) go to PETSc
untouched (split_petsc, before argparse sees the rest; -h stays ours). Bad input gives one line
`error: ...` on rank 0 and exit 2 (Parser.error raises UsageError; cli.main prints it).
"""
import argparse
import math
import re

from ..case.presets import names as preset_names
from ..post.buffer import DEFAULTS as PAD_DEFAULTS, PAD_THICKNESSES
from ..post.stabilization import AVERAGE_HALF_WIDTH, MEDIAN_WINDOW
from ..tools.tradeoff import cli as tradeoff_cli
from .errors import UsageError, is_rank0

# our flags that take a value: `--flag value` is read as `--flag=value`, so that a value may start with
# a dash (--end-time -1 is refused as not > 0, not taken for a flag)
VALUE_FLAGS = ("--out", "--end-time", "--set", "--preset", "--checkpoint-wall", "--progress-every",
               "--half-width", "--median-window", "--impulsive-window", "--threshold", "--cells", "--dx")
PETSC_HELP = """PETSc flags: words with a single dash and their values go to PETSc untouched, e.g.
  -ksp_type cg -pc_type gamg -ksp_rtol 1e-6 -ksp_monitor -log_view :log.txt
(checked before anything is written: a misspelt or unknown PETSc option is refused)."""


def split_petsc(argv):
    """Separate PETSc options (single dash) and their values from our own arguments."""
    ours, petsc = [], []
    k = 0
    while k < len(argv):
        w = argv[k]
        if w.startswith("-") and not w.startswith("--") and len(w) > 1 and not _number(w) and w != "-h":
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


def _join_values(words):
    out, k = [], 0
    while k < len(words):
        if words[k] in VALUE_FLAGS and k + 1 < len(words):
            out.append(f"{words[k]}={words[k + 1]}")
            k += 2
        else:
            out.append(words[k])
            k += 1
    return out


class Parser(argparse.ArgumentParser):
    """argparse with our errors: one line naming the flag, raised as UsageError; help on rank 0 only.
    needs: what to say when a required argument (by its metavar or flag) is missing."""

    def __init__(self, *args, needs=None, **kw):
        super().__init__(*args, **kw)
        self.needs = needs or {}

    def error(self, message):
        m = re.fullmatch(r"argument \S+: invalid choice: '(.*?)' \(choose from (.*)\)", message)
        if m:
            raise UsageError(f"unknown command {m[1]!r} (one of {m[2].replace(chr(39), '')})")
        m = re.fullmatch(r"the following arguments are required: (.*)", message)
        if m:
            missing = m[1].split(", ")
            raise UsageError(self.needs.get(missing[0], f"{missing[0]} is needed"))
        message = re.sub(r"^argument (\S+): ", r"\1: ", message).replace("expected one argument", "needs a value")
        raise UsageError(message)

    def print_help(self, file=None):
        if is_rank0():
            super().print_help(file)


def _number_type(zero_ok=False):
    def parse_number(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not (math.isfinite(v) and (v >= 0 if zero_ok else v > 0)):
            raise argparse.ArgumentTypeError(f"must be {'>=' if zero_ok else '>'} 0 and finite, got {v}")
        return v
    return parse_number


def _cells(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 10:
        raise argparse.ArgumentTypeError(f"must be at least 10, got {n}")
    return n


def _preset(text):
    if text not in preset_names():
        raise argparse.ArgumentTypeError(f"must be one of {', '.join(preset_names())}, got {text!r}")
    return text


def _case_flags(p):
    p.add_argument("--set", action="append", default=[], metavar="SEC.KEY=VALUE",
                   help="override one key of the case file (repeatable; TOML value, e.g. particles.l0=0.01)")
    p.add_argument("--preset", type=_preset, metavar="|".join(preset_names()),
                   help="a speed/accuracy preset (`mps-flume check` shows what it sets); wins over --set")


def build_parser():
    raw = argparse.RawDescriptionHelpFormatter
    top = Parser(prog="mps-flume", allow_abbrev=False, formatter_class=raw,
                 description="2D MPS particle solver (PETSc pressure solve, MPI slabs) for tsunami "
                             "pressure on walls.", epilog=PETSC_HELP)
    top.add_argument("--version", action="store_true", help="print the version and exit")
    sub = top.add_subparsers(dest="cmd", metavar="COMMAND", parser_class=Parser)

    def command(name, text, **kw):
        return sub.add_parser(name, help=text, description=text, allow_abbrev=False, formatter_class=raw, **kw)

    p = command("run", "run a case; results (probes.h5, particles.h5/.xdmf, summary.json) in --out",
                epilog=PETSC_HELP, needs={"CASE": "a case file is needed", "--out": "--out is needed for run"})
    p.add_argument("case", metavar="CASE", help="the case file (TOML), e.g. cases/dam_break.toml")
    p.add_argument("--out", metavar="DIR", required=True, help="the output folder (new, or empty)")
    p.add_argument("--overwrite", action="store_true", help="replace the results already in --out")
    p.add_argument("--end-time", type=_number_type(), metavar="T", help="simulated end time (s), instead of time.end")
    _case_flags(p)
    p.add_argument("--checkpoint-wall", type=_number_type(), metavar="S",
                   help="also write DIR/checkpoint.h5 every S seconds of wall-clock time")
    p.add_argument("--restart", action="store_true",
                   help="continue the run in --out from its checkpoint (same CASE and --set; a later --end-time)")
    p.add_argument("--progress-every", type=_number_type(zero_ok=True), default=30.0, metavar="S",
                   help="off a terminal, one progress line (t, step, dt, KSP iterations, ETA) on stderr "
                        "every S seconds of wall time (default 30; 0: no progress, also no terminal bar)")
    p = command("check", "what a case builds and costs (particles, constants, steps, memory), without running it",
                needs={"CASE": "a case file is needed"})
    p.add_argument("case", metavar="CASE", help="the case file (TOML)")
    _case_flags(p)
    p = command("estimate", "the flume by the 1D shallow-water equations in seconds: gauges, depth and "
                            "quasi-static pressure at the wall (a cross-check, no MPI)",
                needs={"CASE": "a case file is needed"})
    p.add_argument("case", metavar="CASE", help="the case file (TOML) of a flume")
    p.add_argument("--out", metavar="DIR", help="write estimate.json and estimate.h5 here (replacing an earlier "
                                                "estimate's); without it, the table only")
    p.add_argument("--end-time", type=_number_type(), metavar="T", help="simulated end time (s), instead of time.end")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--cells", type=_cells, metavar="N", help="cells over the flume's length")
    size.add_argument("--dx", type=_number_type(), metavar="DX", help="cell width (m; default 0.02)")
    p.add_argument("--set", action="append", default=[], metavar="SEC.KEY=VALUE",
                   help="override one key of the case file (repeatable; TOML value, e.g. wavemaker.stroke=3)")
    p = command("report", "figures and report.md of a run folder (of a folder of runs: the sweep report)",
                needs={"DIR": "a run folder is needed"})
    p.add_argument("case", metavar="DIR", help="a run's --out folder, or a folder of them")
    p.add_argument("--out", metavar="DIR", help="where the report goes (default DIR/report)")
    p = command("stabilize", "the seed paper's stabilization of a pressure record: impulsive, standing, "
                             "design pressure",
                needs={"RECORD.csv": "a record (CSV) is needed", "--out": "--out is needed for stabilize"})
    p.add_argument("case", metavar="RECORD.csv", help="a record: CSV with columns time,pressure")
    p.add_argument("--out", metavar="OUT.csv", required=True, help="the stabilized record")
    p.add_argument("--half-width", type=_number_type(), default=AVERAGE_HALF_WIDTH, metavar="S",
                   help="stage 1: half width of the moving average (s; default %(default)g)")
    p.add_argument("--median-window", type=_number_type(), default=MEDIAN_WINDOW, metavar="S",
                   help="stage 2: full width of the moving median (s; default %(default)g)")
    p.add_argument("--impulsive-window", type=_number_type(), default=0.5, metavar="S",
                   help="the impulsive peak is looked for this long after the impact (s; default %(default)g)")
    p.add_argument("--threshold", type=_number_type(), metavar="PA",
                   help="impact threshold (Pa; default 5%% of the median's rise, at least 1 Pa)")
    p = command("buffer", "the wall force of a run through rubber pads of given thicknesses: the load "
                          "the frame receives (a buffered wall)", needs={"DIR": "a run folder is needed"})
    p.add_argument("case", metavar="DIR", help="a run's --out folder (its case had probes.wall_force = true)")
    p.add_argument("--pad-thickness", type=_number_type(), nargs="+", default=list(PAD_THICKNESSES), metavar="M",
                   help="pad thicknesses (m; default 0.002 0.005 0.01)")
    for key, unit in (("face_mass", "kg per m^2 of wall face"), ("pad_size", "m, side of a square pad"),
                      ("hardness", "Shore A"), ("area_ratio", "the pads' share of the face area"),
                      ("damping", "fraction of critical")):
        p.add_argument("--" + key.replace("_", "-"), type=_number_type(), default=PAD_DEFAULTS[key], metavar="X",
                       help=f"{unit} (default %(default)g)")
    p.add_argument("--out", metavar="DIR", help="where the results go (default DIR/buffer)")
    tradeoff_usage, tradeoff_about = tradeoff_cli.__doc__.split("\n\n", 2)[1:]
    command("tradeoff", "what each cost-saving setting does to the answer (a sweep of runs)",
            usage=tradeoff_usage.strip(), epilog=tradeoff_about)
    return top


PARSER = build_parser()


def parse(argv):
    """Our options as a dict (cmd, case, out, ..., petsc: the PETSc words); UsageError if bad."""
    ours, petsc = split_petsc(list(argv))
    if ours[:1] == ["help"]:
        ours[0] = "--help"
    ns, extra = PARSER.parse_known_args(_join_values(ours))
    opts = {"case": None, "out": None, "overwrite": False, "end_time": None, "set": [], "preset": None,
            "cells": None, "dx": None,
            "restart": False, "checkpoint_wall": None, "progress_every": 30.0, **vars(ns), "petsc": petsc}
    if ns.version:
        return {**opts, "cmd": "version"}
    if extra:
        w = extra[0]
        raise UsageError(f"{w.partition('=')[0]}: unknown flag" if w.startswith("-")
                         else f"{w}: unexpected argument (one case file per run)")
    if ns.cmd is None:
        raise UsageError(PARSER.format_help())
    if opts["preset"] is not None:
        opts["set"].append(f"case.preset={opts['preset']}")   # after the --set words: the flag wins
    if ns.cmd in ("run", "stabilize") and not opts["out"]:      # --out= (empty)
        raise UsageError(f"--out is needed for {ns.cmd}")
    if opts["restart"] and opts["overwrite"]:
        raise UsageError("--restart: continues the run in --out, which --overwrite would delete")
    return opts

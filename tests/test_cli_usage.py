"""The command line as a user meets it: --help on every subcommand, --version, one-line errors naming
the flag, PETSc's flags passed through, a plain shell (nothing sourced), progress lines in a batch log."""
import importlib.metadata
import io
import json
import os
import subprocess
import sys
import tomllib

import pytest

from conftest import CASES, MPS, ROOT, mps_flume
from mps_petsc.app import cli, parser
from mps_petsc.app.errors import UsageError
from mps_petsc.app.progress import Progress, clock

DAM = os.path.join(CASES, "dam_break.toml")
TANK = os.path.join(CASES, "hydrostatic.toml")
COARSE = ["--set", f"particles.l0={0.146 / 8}"]
PLAIN = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root")}   # a plain shell
MPI_ROOT = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
FLAGS = {
    None: ["run", "check", "estimate", "report", "stabilize", "tradeoff", "--version"],
    "run": ["CASE", "--out", "--overwrite", "--end-time", "--set", "--preset", "--checkpoint-wall", "--restart",
            "--progress-every", "-ksp_type"],
    "check": ["CASE", "--set", "--preset"],
    "estimate": ["CASE", "--out", "--end-time", "--cells", "--dx", "--set"],
    "report": ["DIR", "--out"],
    "stabilize": ["RECORD.csv", "--out", "--half-width", "--median-window", "--impulsive-window", "--threshold"],
    "tradeoff": ["--quick", "--out", "--ranks", "--scenarios", "--repeat", "--resume", "--overwrite", "--dry-run"],
}


def in_process(capsys, *args):
    rc = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def one_line(rc, err, *fragments):
    assert rc == 2, (rc, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, err
    for f in fragments:
        assert f in lines[0], (f, lines[0])


@pytest.mark.parametrize("cmd", FLAGS, ids=lambda c: c or "mps-flume")
@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_help_exits_0_and_names_the_flags(capsys, cmd, flag):
    rc, out, err = in_process(capsys, *([cmd] if cmd else []), flag)
    assert rc == 0 and err == "", err
    assert out.startswith(f"usage: mps-flume{' ' + cmd if cmd else ''} ")
    for name in FLAGS[cmd]:
        assert name in out, (cmd, name)


def test_help_and_version_as_a_user_types_them():
    r = mps_flume("run", "--help")
    assert r.returncode == 0 and "--end-time T" in r.stdout and r.stderr == "", r.stderr
    r = mps_flume("--version")
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        pyproject = tomllib.load(f)["project"]["version"]
    assert r.returncode == 0 and r.stdout == f"mps-flume {pyproject}\n", (r.stdout, r.stderr)
    assert importlib.metadata.version("mps_petsc") == pyproject


def test_version_without_installed_metadata_reads_pyproject(monkeypatch):
    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)
    monkeypatch.setattr(importlib.metadata, "version", missing)
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        assert cli.version() == tomllib.load(f)["project"]["version"]


@pytest.mark.parametrize("args, fragments", [
    (["--bogus"], ["--bogus: unknown flag"]),
    (["run", DAM, "--out", "o", "--bogus=3"], ["--bogus: unknown flag"]),
    (["run", DAM, "--out", "o", "--end"], ["--end: unknown flag"]),        # no abbreviations
    (["check", DAM, "--out", "o"], ["--out: unknown flag"]),
    (["report", ".", "--threshold", "3"], ["--threshold: unknown flag"]),
    (["stabilize", "r.csv", "--out", "o.csv", "--set", "a.b=1"], ["--set: unknown flag"]),
    (["run", DAM, DAM, "--out", "o"], ["unexpected argument"]),
    (["flume"], ["unknown command 'flume'", "run, check"]),
    (["run", DAM], ["--out is needed for run"]),
    (["run", "--out", "o"], ["a case file is needed"]),
    (["run", DAM, "--out"], ["--out: needs a value"]),
    (["run", DAM, "--out", "o", "--end-time", "-1"], ["--end-time: must be > 0 and finite, got -1.0"]),
    (["run", DAM, "--out", "o", "--end-time", "-1e-3"], ["--end-time: must be > 0"]),
    (["run", DAM, "--out", "o", "--checkpoint-wall", "inf"], ["--checkpoint-wall: must be > 0 and finite"]),
    (["run", DAM, "--out", "o", "--progress-every", "-5"], ["--progress-every: must be >= 0"]),
    (["run", DAM, "--out", "o", "--progress-every", "often"], ["--progress-every: expected a number"]),
    (["stabilize", "r.csv", "--out", "o.csv", "--threshold", "-5"], ["--threshold: must be > 0"]),
    (["check", DAM, "--preset", "quick"], ["--preset: must be one of none, fast"]),
    (["estimate", DAM, "--cells", "many"], ["--cells: expected a whole number"]),
    (["estimate", DAM, "--dx", "-0.1"], ["--dx: must be > 0"]),
])
def test_bad_flags_are_one_line_exit_2(capsys, tmp_path, monkeypatch, args, fragments):
    monkeypatch.chdir(tmp_path)
    rc, out, err = in_process(capsys, *args)
    one_line(rc, err, *fragments)
    assert out == "" and os.listdir(tmp_path) == []


def test_petsc_words_pass_through_and_ours_keep_negative_values():
    o = parser.parse(["run", "-ksp_type", "cg", "c.toml", "-pc_type", "gamg", "--out", "d", "-ksp_rtol", "1e-6",
                      "--set", "physics.g=-9.81", "--progress-every", "0", "-log_view", "-mg_levels_ksp_max_it", "-2"])
    assert o["petsc"] == ["-ksp_type", "cg", "-pc_type", "gamg", "-ksp_rtol", "1e-6", "-log_view",
                          "-mg_levels_ksp_max_it", "-2"]
    assert (o["case"], o["out"], o["set"], o["progress_every"]) == ("c.toml", "d", ["physics.g=-9.81"], 0.0)
    assert parser.parse(["run", "c.toml", "--out", "d"])["progress_every"] == 30.0
    with pytest.raises(UsageError, match="--end-time: must be > 0"):        # a value, not a flag
        parser.parse(["run", "c.toml", "--out", "d", "--end-time", "-0.5"])
    # -h is ours (help), -help PETSc's
    assert parser.parse(["check", "c.toml", "-help"])["petsc"] == ["-help"]


def test_importing_the_package_and_cli_starts_neither_petsc_nor_mpi():
    code = ("import sys, mps_petsc, mps_petsc.app.cli; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('petsc4py', 'mpi4py')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=PLAIN, cwd=ROOT)
    assert r.returncode == 0 and r.stdout == "[]\n", (r.stdout, r.stderr)


@pytest.mark.parametrize("ranks", [None, 2])
def test_plain_shell_run(tmp_path, ranks):
    """Nothing sourced (no PETSC_DIR, no numba cache dir): only PATH and HOME, plus what mpirun needs as root."""
    cmd = MPS + ["run", TANK, "--out", str(tmp_path / "r"), "--end-time", "0.05"]
    env = dict(PLAIN)
    if ranks:
        cmd = ["mpirun", "--oversubscribe", "-n", str(ranks)] + cmd
        env.update(MPI_ROOT)
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["status"] == "ok" and s["ranks"] == (ranks or 1) and s["end_time"] == pytest.approx(0.05)


def test_batch_log_gets_progress_lines(tmp_path):
    r = mps_flume("run", DAM, "--out", tmp_path / "a", *COARSE, "--end-time", "0.01", "--progress-every", "1e-6")
    assert r.returncode == 0, r.stderr
    lines = [s for s in r.stderr.splitlines() if s.startswith("progress: ")]
    assert len(lines) == 20, r.stderr                       # one a step: every step takes > 1 us
    assert lines[0].startswith("progress: t = 0.0005 of 0.01 s (5%), step 1, dt = 0.0005 s, KSP ")
    assert "ETA" in lines[0] and "\r" not in r.stderr                 # no bar off a terminal
    assert lines[-1].startswith("progress: t = 0.0100 of 0.01 s (100%), step 20,")
    r = mps_flume("run", DAM, "--out", tmp_path / "b", *COARSE, "--end-time", "0.01", "--progress-every", "0")
    assert r.returncode == 0 and "progress" not in r.stderr, r.stderr
    r = mps_flume("run", DAM, "--out", tmp_path / "c", *COARSE, "--end-time", "0.01")   # 30 s: none here
    assert r.returncode == 0 and "progress" not in r.stderr, r.stderr


class Sim:
    t, step_no, dt = 0.25, 50, 0.005


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_on_a_terminal_and_lines_off_it():
    tty = Tty()
    p = Progress(1.0, True, every=30.0, stream=tty)
    p.update(Sim, 7)
    p.update(Sim, 7)                                        # within 0.5 s: not redrawn
    p.update(Sim, 7, final=True)
    assert tty.getvalue().count("\r[") == 2 and tty.getvalue().endswith("\n")
    assert f"[{'#' * 7}{'-' * 23}] t=0.2500/1 s step 50 dt=0.005 ksp   7" in tty.getvalue()
    log = io.StringIO()
    p = Progress(1.0, True, every=10.0, stream=log)
    p.update(Sim, 7)                                        # the first line after 10 s, not at once
    assert log.getvalue() == ""
    p.last, p.t0 = p.last - 10, p.t0 - 10                  # 10 s for a quarter: 30 s to go
    p.update(Sim, 7)
    p.last -= 10
    p.update(Sim, 7, final=True)                            # no closing line: stdout's summary is one
    assert log.getvalue() == "progress: t = 0.2500 of 1 s (25%), step 50, dt = 0.005 s, KSP 7 it, ETA 30 s\n"
    for off in (Progress(1.0, False, every=1e-9, stream=io.StringIO()), Progress(1.0, True, every=0, stream=Tty())):
        off.last -= 1
        off.update(Sim, 7)
        off.update(Sim, 7, final=True)
        assert off.stream.getvalue() == ""
    assert [clock(s) for s in (float("nan"), 3.4, 245, 7620)] == ["?", "3 s", "4m05s", "2h07m"]

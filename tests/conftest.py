"""PETSc must be initialised before the first `from petsc4py import PETSc`; the tests run in-process
(one rank) and, for the MPI tests, through mpirun in subprocesses. `flume`: the coarse flume run the
flume and report tests share (one run per session)."""
import os
import sys

import petsc4py
import pytest

petsc4py.init([sys.argv[0]])

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "tests", "data")
import subprocess

from mps_petsc import data

CASES = data.path("cases")              # the package data the tools use too
REFERENCE = data.path()                  # experiment records (mps_petsc/data)

VENV_BIN = os.path.join(ROOT, ".venv", "bin")
MPS = [os.path.join(VENV_BIN, "mps-flume")] if os.path.exists(os.path.join(VENV_BIN, "mps-flume")) \
    else [sys.executable, "-m", "mps_petsc.app.cli"]


def mps_flume(*args, ranks=None, timeout=900, env=None):
    """Run the command line as a user would (optionally under mpirun); returns CompletedProcess."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1", **(env or {}))
    cmd = MPS + [str(a) for a in args]
    if ranks is not None:
        cmd = ["mpirun", "--oversubscribe", "-n", str(ranks)] + cmd
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, cwd=ROOT)


# the coarse flume run: the 1/30 beach, T = 10 s at l0 = 0.1 m past its impact (about 11.7 s), 2 ranks
FLUME_CASE = os.path.join(CASES, "flume_s30_T10.toml")
FLUME_SET = ["--set", "particles.l0=0.1", "--set", "time.dt=0.005", "--set", "output.interval=1.0"]


@pytest.fixture(scope="session")
def flume(tmp_path_factory):
    """The run's folder (about 2 min on the 2 shared cores), shared by test_flume.py and
    test_report_estimate.py."""
    out = tmp_path_factory.mktemp("flume")
    r = mps_flume("run", FLUME_CASE, "--out", out, *FLUME_SET, "--end-time", "14.0", ranks=2)
    assert r.returncode == 0, r.stderr
    return out

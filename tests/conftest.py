"""PETSc must be initialised before the first `from petsc4py import PETSc`; the tests run in-process
(one rank) and, for the MPI tests, through mpirun in subprocesses."""
import os
import sys

import petsc4py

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

"""PETSc's start-up: petsc4py.init with the run's PETSc flags, before the first `from petsc4py import
PETSc` (solver/options.py, solver/ppe.py and the simulation do that at their top, so app/run.py imports
them only after start()).

Debian's petsc4py lives under PETSC_DIR (/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real/lib/python3/
dist-packages); Debian's own petsc4py.pth adds that folder to sys.path only while PETSC_DIR is set.
run/setup writes debian-petsc4py.pth into the venv, which always adds it: `.venv/bin/mps-flume` works
in a plain shell and under mpirun with nothing sourced. PETSc needs no PETSC_DIR at run time.
"""
import sys

import petsc4py


def start(flags, comm):
    """PETSc on comm with our PETSc flags (after a program name, as PETSc's argv expects)."""
    petsc4py.init([sys.argv[0]] + list(flags), comm=comm)

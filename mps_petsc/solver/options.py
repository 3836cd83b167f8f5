"""PETSc flags, checked before a run writes anything.

A dry solve builds the run's own PressureSolver (its defaults, then setFromOptions) and solves a
small SPD system with it, so PETSc reads every option the run's solver will read. A bad value
(`-ksp_rtol abc`, `-pc_type nosuch`) raises there; the flag at fault is found by putting the
options back one at a time. An option nothing read is unknown (misspelt, or not one of this
KSP/PC): petsc4py 3.18 has no call for that, so PETSc's PetscOptionsUsed is called through ctypes.
The dry solve's output (-ksp_view, -ksp_monitor, ...) is swallowed at the file-descriptor level.
"""
import contextlib
import ctypes
import difflib
import os
import re
import shlex
import sys
import tempfile

import numpy as np
from petsc4py import PETSc

from ..case.presets import flag_values
from .ppe import PressureSolver, SolveFailed

# legitimate, but read after the solve (PetscFinalize), by viewers or by X windows: never by a KSP
READ_LATER = {"options_left", "options_view", "nox", "nox_warning", "checkstack",
              "viewer_binary_skip_info", "viewer_binary_skip_options", "display"}
ERR_NOT_CONVERGED = 91   # PETSC_ERR_NOT_CONVERGED (-ksp_error_if_not_converged on the dry system)
DRY_ROWS = 64            # per rank: a 1D Laplacian with enough rows for a multilevel PC to coarsen


def _used_function():
    f = ctypes.CDLL(PETSc.__file__).PetscOptionsUsed   # resolved in libpetsc, which the module links
    f.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.POINTER(ctypes.c_int)]
    f.restype = ctypes.c_int
    return f


def _unused(names):
    used, flag = _used_function(), ctypes.c_int(0)
    out = []
    for name in names:
        if used(None, name.encode(), ctypes.byref(flag)) == 0 and not flag.value:
            out.append(name)
    return out


@contextlib.contextmanager
def _stdout_to(f):
    """C-level stdout (PETSc's viewers and monitors) into the file f, for the block's duration."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(f.fileno(), 1)
        yield
    finally:
        sys.stdout.flush()
        ctypes.CDLL(None).fflush(None)
        os.dup2(saved, 1)
        os.close(saved)


def _dry_solve(comm):
    """The run's solver on a small SPD system; raises PETSc.Error on a bad option."""
    rank, size, m = comm.Get_rank(), comm.Get_size(), DRY_ROWS
    n, first = m * size, m * rank
    rows = np.arange(first, first + m)
    cols = [[c for c in (i - 1, i, i + 1) if 0 <= c < n] for i in rows]
    indptr = np.concatenate([[0], np.cumsum([len(c) for c in cols])])
    idx = np.concatenate([np.array(c) for c in cols])
    vals = np.where(idx == np.repeat(rows, np.diff(indptr)), 2.0 + 1e-3, -1.0)
    solver = PressureSolver(comm)
    A = solver.matrix((indptr, idx, vals), n)
    try:
        solver.solve(A, np.ones(m), np.zeros(m))
    except SolveFailed:
        pass                     # the dry system's convergence says nothing about the flags
    except PETSc.Error as e:
        if e.ierr != ERR_NOT_CONVERGED:
            raise
    finally:
        A.destroy()
        solver.ksp.destroy()


def _quiet_dry(comm):
    """(None, output) or (PETSc's last message line, output)."""
    with tempfile.TemporaryFile("w+") as f:
        try:
            with _stdout_to(f):
                _dry_solve(comm)
            why = None
        except PETSc.Error as e:
            lines = [re.sub(r"^\[\d+\]\s*", "", s).strip() for s in str(e).splitlines()]
            why = next((s for s in reversed(lines) if s), f"PETSc error {e.ierr}")
        f.seek(0)
        return why, f.read()


def _show(name, value):
    return f"-{name}" + (f" {value}" if value not in (None, "") else "")


def _culprit(comm, options):
    """The first option whose return makes the dry solve fail, and PETSc's reason."""
    db = PETSc.Options()
    for name in options:
        db.delValue(name)
    try:
        for name, value in options.items():
            db.setValue(name, value)
            why, _ = _quiet_dry(comm)
            if why:
                return name, why
        return None, None
    finally:
        for name, value in options.items():
            db.setValue(name, value)


def _dry_with_help(comm, options):
    """The first dry solve, with -help on: PETSc then lists every option the solver reads (once per
    process, so only this first solve can). A user's own -help gets the listing printed."""
    db = PETSc.Options()
    if "help" not in options:
        db.setValue("help", None)
    try:
        why, text = _quiet_dry(comm)
    finally:
        if "help" not in options:
            db.delValue("help")
    if "help" in options:
        sys.stdout.write(text)
    return why, sorted(set(re.findall(r"^\s+-([A-Za-z]\w*)", text, re.M)))


def _case_names(case_options):
    """The option names the case's solver.options sets (a negative number is a value, not a name)."""
    try:
        return {flag[1:] for flag, _ in flag_values(shlex.split(case_options))}
    except ValueError:
        return set()


def check(comm, case_options=""):
    """None if every PETSc option is valid and read by the solver, else one line 'flag: why'.
    Collective (the dry solve); every rank returns the same answer."""
    from_case = _case_names(case_options)

    def where(name, value):
        shown = _show(name, value)
        return f"solver.options {shown}" if name in from_case else shown

    options = PETSc.Options().getAll()
    why, known = _dry_with_help(comm, options)
    msg = None
    if why:
        name, reason = _culprit(comm, options)
        msg = f"{where(name, options[name])}: {reason}" if name else f"PETSc options: {why}"
    else:
        unknown = [k for k in _unused(options) if k not in READ_LATER]
        if unknown:
            hints = {k: close[0] for k in unknown
                     if (close := difflib.get_close_matches(k, known, n=1, cutoff=0.7))}
            if len(unknown) == 1 and hints:
                hint = f"; did you mean -{hints[unknown[0]]}?"
            else:
                hint = ("; did you mean " + ", ".join(f"-{v} for -{k}" for k, v in hints.items()) + "?"
                        if hints else "")
            msg = (", ".join(where(k, options[k]) for k in unknown)
                   + f": unknown PETSc option{'s' if len(unknown) > 1 else ''} (no part of the solver reads "
                   + ("it" if len(unknown) == 1 else "them") + ")" + hint)
    msgs = comm.allgather(msg)
    return next((m for m in msgs if m), None)

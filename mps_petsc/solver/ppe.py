"""The pressure Poisson equation on PETSc: distributed AIJ assembly from CSR and one KSP per run.

Unknowns are the fluid and wall particles that are not on the free surface; each rank owns the
rows of its owned unknowns, numbered globally by an exclusive scan of the owned counts. Solver
defaults (CG + hypre BoomerAMG, rtol 1e-8) sit under the options database, so any -ksp_*/-pc_*
flag on the command line, or in the case's solver.options, takes over.
"""
import shlex

import numba
import numpy as np
from petsc4py import PETSc

from ..mps.ppe_rows import chunk_room, ppe_rows
from ..parallel.comm import any_true
from ..case.presets import flag_values
from ..mps.scratch import chunks, close_gaps

INT_TYPE = PETSc.IntType
# BoomerAMG for the MPS pressure matrix, measured on the seed flume (74,175 particles; docs/performance.md):
# HMIS coarsening with ext+i interpolation (P_max 4), strong threshold 0.5 and one level of aggressive
# coarsening take 0.61 of the solve time of hypre's defaults (1 rank, from rest), at 8.3 CG iterations a
# step against 5.4. One hybrid Gauss-Seidel sweep forward on the way down and backward on the way up
# (a symmetric V-cycle still, as CG needs) instead of PETSc's symmetric sweep both ways takes 0.79 of
# the solve and 0.86 of the step in the developed wave (2 ranks, after a run to 3 s), at the same
# iterations. Any -pc_hypre_boomeramg_* flag overrides its key (-pc_hypre_boomeramg_relax_type_all
# both relax keys).
BOOMERAMG = {"pc_hypre_boomeramg_coarsen_type": "HMIS", "pc_hypre_boomeramg_interp_type": "ext+i",
             "pc_hypre_boomeramg_P_max": "4", "pc_hypre_boomeramg_strong_threshold": "0.5",
             "pc_hypre_boomeramg_agg_nl": "1",
             "pc_hypre_boomeramg_relax_type_down": "SOR/Jacobi",
             "pc_hypre_boomeramg_relax_type_up": "backward-SOR/Jacobi"}
RELAX_ALL = "pc_hypre_boomeramg_relax_type_all"   # a user's relax type for every sweep
DIAGONAL_SHIFT = 1e-8  # relative; keeps a fluid cluster with no p = 0 neighbour non-singular


class SolveFailed(RuntimeError):
    pass


def apply_case_options(text, source):
    """Put the case's PETSc options into the database unless the command line already set them
    (solver.options.check then tries them all on a dry solve)."""
    opts = PETSc.Options()
    try:
        pairs = flag_values(shlex.split(text))
    except ValueError as e:
        raise ValueError(f"{source}: solver.options: {e}") from None
    for flag, value in pairs:
        if not opts.hasName(flag[1:]):
            opts.setValue(flag[1:], value if value is not None else "")


def assemble(x, y, kind, rows, ptr, idx, re, coef, col, solved, dirichlet_diag, lo=0, hi=None, scratch=None,
             w_pair=None, parts=None, stop=None, air=None):
    """The rows of particles `rows` (owned) as PETSc's two MPIAIJ blocks, each a CSR (indptr, cols,
    vals) sorted per row: columns in [lo, hi) (this rank's, local numbering) and the others (global
    numbering). col: every particle's global row (-1 for none). Rows are written in one pass, in
    chunks per numba thread (scratch.close_gaps). With `scratch`, the arrays are reused at the next
    call: destroy the matrix first. `w_pair`: the weights at `re` of the pairs in idx order, when
    the density pass computed them. `parts`: chunks of rows, one per numba thread unless given.
    `stop`: row i's neighbours end at stop[i] instead of ptr[i + 1] (the pairs within re that
    kernels.number_density keeps). `air`: per row, the weight of its neighbourhood that is air at
    p = 0 (added to the diagonal), or None."""
    get = scratch.get if scratch is not None else lambda name, size, dtype: np.empty(size, dtype)
    it = INT_TYPE
    col = col.astype(it, copy=False)
    hi = np.iinfo(it).max if hi is None else hi
    bounds = chunks(rows.size, parts or numba.get_num_threads())
    base = chunk_room(ptr, rows, bounds)
    blocks = [(get(f"c{b}", base[-1], it), get(f"v{b}", base[-1], np.float64), get(f"n{b}", rows.size, np.int64))
              for b in range(2)]
    (dc, dv, dn), (oc, ov, on) = blocks
    ppe_rows(x, y, kind, rows, ptr, ptr[1:] if stop is None else stop, idx, re, coef, col, solved, DIAGONAL_SHIFT,
             dirichlet_diag, lo, hi, bounds, base, dc, dv, dn, oc, ov, on, np.zeros(0) if w_pair is None else w_pair,
             np.zeros(0) if air is None else air)
    out = []
    for cols, vals, count in blocks:
        indptr = np.zeros(rows.size + 1, it)
        np.cumsum(count, out=indptr[1:])
        close_gaps((cols, vals), bounds, base, indptr[bounds])
        out.append((indptr, cols[:indptr[-1]], vals[:indptr[-1]]))
    return tuple(out)


class PressureSolver:
    def __init__(self, comm, pc_reuse=1, rebuild_growth=1.5):
        self.comm = comm
        self._sizes = None
        self.pc_reuse = pc_reuse     # one preconditioner serves at most pc_reuse solves
        self.rebuild_growth = rebuild_growth  # ... while a solve takes at most this times the first's iterations
        self._age = 0                # solves since the preconditioner was built
        self._first_its = self._last_its = 0
        self.setups = 0
        self.ksp = self._new_ksp()
        self.reasons = {v: k for k, v in vars(PETSc.KSP.ConvergedReason).items() if isinstance(v, int)}

    @staticmethod
    def _new_ksp():
        ksp = PETSc.KSP().create(comm=PETSc.COMM_WORLD)
        ksp.setType(PETSc.KSP.Type.CG)
        ksp.getPC().setType(PETSc.PC.Type.HYPRE)
        ksp.setTolerances(rtol=1e-8)
        ksp.setInitialGuessNonzero(True)  # warm start from the previous pressure
        ksp.setFromOptions()
        pc = ksp.getPC()
        if pc.getType() == PETSc.PC.Type.HYPRE and pc.getHYPREType() == "boomeramg":
            opts = PETSc.Options()
            fresh = {k: v for k, v in BOOMERAMG.items()
                     if not opts.hasName(k) and not (k.startswith("pc_hypre_boomeramg_relax_type_")
                                                     and opts.hasName(RELAX_ALL))}
            for k, v in fresh.items():
                opts.setValue(k, v)
            if fresh:
                pc.setFromOptions()   # hypre reads its options here; a flag the user gave stays theirs
        return ksp

    @property
    def boomeramg(self):
        """The preconditioner is BoomerAMG, which works on the matrix it is given alone and so takes
        one of the short couplings (solver.pc_radius). Any other is built on A: GAMG's smoothers
        apply A with eigenvalue bounds of the matrix the hierarchy was built on (CG stopped on an
        indefinite preconditioner with P), and Jacobi, ICC or LU are meant for A itself."""
        pc = self.ksp.getPC()
        return pc.getType() == "hypre" and pc.getHYPREType() == "boomeramg"

    def build_afresh(self):
        """The next solve builds a new preconditioner: the rows were renumbered (a halo build puts
        the particles in cell order; an old one would act on other particles' rows), or a checkpoint
        was written (a run restarted from it builds a new one, and the run goes on as it will)."""
        self._age = 0

    def describe(self):
        return f"{self.ksp.getType()}+{self.ksp.getPC().getType()} rtol={self.ksp.getTolerances()[0]:g}"

    def matrix(self, blocks, n_global):
        """The distributed matrix from assemble()'s two blocks, taken without a copy
        (MatCreate*AIJWithArrays: the arrays must outlive it, and PETSc renumbers the off-rank
        block's columns in place); a single CSR in global columns (small test matrices) is copied."""
        if len(blocks) == 3:
            indptr, cols, vals = blocks
            m = indptr.size - 1
            it = INT_TYPE
            A = PETSc.Mat().createAIJ(size=((m, n_global), (m, n_global)),
                                      csr=(indptr.astype(it), cols.astype(it), vals), comm=PETSc.COMM_WORLD)
        else:
            m = blocks[0][0].size - 1
            A = PETSc.Mat().createAIJWithArrays(size=((m, n_global), (m, n_global)),
                                                csr=blocks[0] if self.comm.Get_size() == 1 else blocks,
                                                comm=PETSc.COMM_WORLD)
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        return A

    def solve(self, A, rhs, guess, A_pc=None):
        """Solve A p = rhs from the guess, preconditioned with A_pc (A if None); returns (p, iterations);
        SolveFailed if KSP diverged."""
        b, p = A.createVecRight(), A.createVecLeft()
        try:
            b.setArray(rhs)
            p.setArray(guess)
            if any_true(self.comm, A.getSizes() != self._sizes):
                # particles migrated: the row layout changed, which no PETSc PC can take in place;
                # KSP create/destroy are collective, so all ranks decide together
                if self._sizes is not None:
                    self.ksp.destroy()
                    self.ksp = self._new_ksp()
                self._sizes = A.getSizes()
                self._age = 0
            # an old preconditioner for the new matrix, unless the last solve showed it has gone stale
            reuse = 0 < self._age < self.pc_reuse and self._last_its <= self.rebuild_growth * max(self._first_its, 1)
            if self.pc_reuse > 1:
                self.ksp.getPC().setReusePreconditioner(reuse)  # (petsc4py 3.18 has it on PC only)
            self._age = self._age + 1 if reuse else 1
            self.setups += int(not reuse)
            self.ksp.setOperators(A, A if A_pc is None else A_pc)
            try:
                self.ksp.solve(b, p)
            except PETSc.Error as e:
                # e.g. -pc_type icc on more than one rank: PETSc printed why, the run stops cleanly
                raise SolveFailed(f"KSP {self.describe()} failed: PETSc error {e.ierr} (see PETSc's message "
                                  f"above)") from None
            reason = self.ksp.getConvergedReason()
            its = self.ksp.getIterationNumber()
            self._last_its = its
            if not reuse:
                self._first_its = its
            if reason < 0:
                raise SolveFailed(f"KSP {self.describe()} diverged: {self.reasons.get(reason, reason)} "
                                  f"after {its} iterations, residual {self.ksp.getResidualNorm():.3e}")
            return p.getArray().copy(), its
        finally:
            b.destroy()
            p.destroy()

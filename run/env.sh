# Sourced by every run/ script: where PETSc is, OpenMPI as root, the numba cache and the venv.
# The venv itself needs none of it: run/setup writes a .pth that finds Debian's petsc4py without
# PETSC_DIR, so .venv/bin/mps-flume also works in a plain shell (PETSC_DIR is for run/setup).
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PETSC_DIR="${PETSC_DIR:-/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# numba's on-disk cache lives in the project (shared by ranks; git-ignored), one folder per state of
# the sources: numba checks only the cached function's own file, so a kernel that inlines a function
# from another file (weights.weight) would keep the old one after that file changed
SOURCES="$(find "$ROOT/mps_petsc" -name '*.py' -print0 | sort -z | xargs -0 cat | sha1sum | cut -c1-12)"
if [ -z "${NUMBA_CACHE_DIR:-}" ]; then
  export NUMBA_CACHE_DIR="$ROOT/.cache/numba/$SOURCES"
  # the caches of earlier states of the sources go (a few MB each) once an hour old: a run loads its
  # kernels at its start, so one still going on an older state has no use for its folder by then
  find "$ROOT/.cache/numba" -mindepth 1 -maxdepth 1 ! -name "$SOURCES" -mmin +60 -exec rm -rf {} + 2>/dev/null || true
fi
# one thread per MPI rank: BLAS/OpenMP threads would fight over the same cores
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
VENV="$ROOT/.venv"
PY="$VENV/bin/python"

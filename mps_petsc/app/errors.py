"""Bad input: one line `error: ...` on rank 0 and exit 2 (shared by the CLI, the run and tools/tradeoff)."""
import os
import sys


class UsageError(Exception):
    pass


def is_rank0():
    """Without starting MPI: mpirun tells each process its rank in the environment."""
    for var in ("OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "SLURM_PROCID"):
        if var in os.environ:
            return os.environ[var] == "0"
    return True


def error(msg, code=2):
    """Print `error: msg` on rank 0 (a usage text as it is) and return the exit code."""
    if is_rank0():
        print(msg if msg.startswith("usage") or "\n" in msg else f"error: {msg}", file=sys.stderr)
    return code

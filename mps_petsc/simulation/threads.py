"""numba threads per MPI rank."""
import os

import numba

from ..parallel.comm import node_size


def share_cores(comm):
    """numba threads per rank: one unless NUMBA_NUM_THREADS asks for more, and never more than the
    node's cores split among its ranks, nor than the cores the rank is bound to (mpirun binds a rank
    to one core unless --bind-to none: two threads there took 1.4x longer). Ranks are the default way
    to use cores: on a loaded machine numba's threads wait for each other at every kernel (seen here:
    6x slower steps)."""
    per_rank = max(1, (os.cpu_count() or 1) // node_size(comm))
    bound = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else per_rank
    asked = numba.config.NUMBA_NUM_THREADS if "NUMBA_NUM_THREADS" in os.environ else 1
    numba.set_num_threads(max(1, min(per_rank, asked, bound)))
    return numba.get_num_threads()

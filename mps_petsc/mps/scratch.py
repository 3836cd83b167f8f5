"""Work arrays kept from step to step: the neighbour list and the PPE's CSR are tens of MB, and a
fresh numpy array that large is fresh memory from the OS, paid for again in page faults each step.

A kernel that writes rows of unknown length (a neighbour list, the PPE's CSR) gives each numba
thread a contiguous chunk of rows, written one after the other from the chunk's worst-case offset;
the chunks then close up. With one thread (the default: a core per rank) nothing moves.
"""
import numpy as np


class Scratch:
    def __init__(self):
        self._arrays = {}

    def get(self, name, size, dtype):
        """An uninitialised array of `size` elements, reused by the next call with the same name
        (so the caller must be done with the previous one). Grows by an eighth when it must grow."""
        a = self._arrays.get(name)
        if a is None or a.size < size or a.dtype != dtype:
            a = self._arrays[name] = np.empty(size + size // 8, dtype)
        return a[:size]


def chunks(n, parts):
    """Bounds of `parts` contiguous chunks of range(n), one per numba thread."""
    return np.linspace(0, n, max(parts, 1) + 1).astype(np.int64)


def close_gaps(arrays, bounds, src_start, dst_start):
    """Move chunk c's data (written from src_start[c]) down to dst_start[c], in chunk order: the first
    chunk is in place, so with one thread nothing moves."""
    for c in range(1, len(bounds) - 1):
        length = dst_start[c + 1] - dst_start[c]
        for a in arrays:
            a[dst_start[c]:dst_start[c] + length] = a[src_start[c]:src_start[c] + length]

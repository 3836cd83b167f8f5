"""Work arrays kept from step to step: the neighbour list and the PPE's CSR are tens of MB, and a
fresh numpy array that large is fresh memory from the OS, paid for again in page faults each step."""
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

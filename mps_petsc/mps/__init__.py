"""MPS numerics: numba operators, neighbour search, reusable scratch arrays."""

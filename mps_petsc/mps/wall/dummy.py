"""Dummy walls that carry pressure: each dummy takes its nearest wall particle's, continued
hydrostatically."""
import numpy as np
from numba import njit, prange

from ...particles import DUMMY, WALL


@njit(cache=True, parallel=True)
def dummy_pressure(x, y, p, kind, n_rows, ptr, idx, rho, g):
    """A dummy particle takes the pressure of its nearest wall particle, continued hydrostatically
    to its own depth (p_w + rho g (y_w - y)), and 0 behind a dry wall. The outer layers then push
    back on water as the wall does: with only the wall layer carrying pressure, a wide gradient
    stencil sees no wall behind it, and squeezed water at a staircase bed slips between wall
    particles into the dummies."""
    for i in prange(n_rows):
        if kind[i] != DUMMY:
            continue
        best = np.inf
        val = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if kind[j] != WALL:
                continue
            r2 = (x[j] - x[i]) ** 2 + (y[j] - y[i]) ** 2
            if r2 < best:
                best = r2
                val = p[j] + rho * g * (y[j] - y[i]) if p[j] > 0.0 else 0.0
        p[i] = max(val, 0.0)

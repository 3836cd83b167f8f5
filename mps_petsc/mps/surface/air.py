"""The water next to the free surface: which PPE rows have a free-surface particle within reach, and
how much of their neighbourhood is air.

The MPS Laplacian sums over the neighbours a particle has, so the air above a row just under the
surface acts as if it carried that row's own pressure (a zero-gradient condition): with one
Dirichlet row the pressure under it comes out about one particle's head too high all the way
down (docs/validation.md, "One Dirichlet row"). Taking the missing weight n0 - n as air at p = 0,
as the space potential particles of Tsukamoto et al. (2016) do, puts the p = 0 level back at the
surface. The density source's deficit of such a row is its air side, not expansion: the sources
count only compression there (mps/source/)."""
import numpy as np
from numba import njit, prange

from ..weights import weight
from ...particles import FLUID


@njit(cache=True, parallel=True)
def near_surface(x, y, rows, kind, solved, ptr, idx, re_near, re_air, n0_air, nd_air, near, air):
    """near[r] = 1 when PPE row r (particle rows[r]) has a free-surface fluid particle within re_near;
    air[r] = max(n0_air - n, 0), n its number density at re_air over every kind of neighbour, when
    one lies within re_air, else 0. nd_air: that density when the density pass has it (its radius
    is re_air), else empty. The ghosts' solved must be current."""
    for r in prange(rows.size):
        i = rows[r]
        d2 = np.inf
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if kind[j] == FLUID and solved[j] == 0:
                dx = x[j] - x[i]
                dy = y[j] - y[i]
                d2 = min(d2, dx * dx + dy * dy)
        near[r] = d2 < re_near * re_near
        air[r] = 0.0
        if d2 < re_air * re_air and solved[i] and nd_air.size > 0:
            air[r] = max(n0_air - nd_air[i], 0.0)
        elif d2 < re_air * re_air and solved[i]:
            s = 0.0
            for k in range(ptr[i], ptr[i + 1]):
                j = idx[k]
                dx = x[j] - x[i]
                dy = y[j] - y[i]
                s += weight(np.sqrt(dx * dx + dy * dy), re_air)
            air[r] = max(n0_air - s, 0.0)

"""The free-surface particle's Dirichlet value: p = 0 at its centre, or at the surface it stands for.

A free-surface particle sits half a spacing under the water's surface. With a gradient that is exact
on linear fields (mps.gradient = "corrected") p = 0 at its centre puts the whole field under it
rho g l0 / 2 low: 2 % of a 25-row column's hydrostatic load. "gradient" (mps.surface_pressure) gives
it the pressure half a spacing of its last pressure gradient makes instead, (l0 / 2) |grad p|: the
surface is at p = 0, where grad p is normal to it, so its magnitude is the normal derivative. The
value enters the PPE's right-hand side (the matrix keeps its symmetric Dirichlet rows): rhs_i =
D p_s on the Dirichlet row, and + coef w_ij p_s on each solved neighbour, whose row left p_s out."""
import numpy as np
from numba import njit, prange

from ..weights import dist, weight
from ...particles import FLUID


@njit(cache=True, parallel=True)
def surface_values(kind, solved, gx, gy, half, out):
    """out[i] = half |grad p_i| for a fluid particle on a Dirichlet row, 0 elsewhere (every particle,
    ghosts too: their gx, gy and solved must be current)."""
    for i in prange(out.size):
        out[i] = half * np.sqrt(gx[i] * gx[i] + gy[i] * gy[i]) if kind[i] == FLUID and not solved[i] else 0.0


@njit(cache=True, parallel=True)
def add_to_rhs(x, y, rows, solved, ptr, stop, idx, re, coef, w_pair, dirichlet_diag, ps, rhs, guess):
    """The Dirichlet values ps in the PPE's rhs (pressure_system's rows, neighbours and weights): a
    Dirichlet row reads D ps_i, a solved row gains coef w_ij ps_j from each Dirichlet neighbour."""
    reuse = w_pair.size > 0
    for r in prange(rows.size):
        i = rows[r]
        if not solved[i]:
            rhs[r] = dirichlet_diag * ps[i]
            guess[r] = ps[i]
            continue
        s = 0.0
        for k in range(ptr[i], stop[i]):
            j = idx[k]
            if solved[j] or ps[j] == 0.0:
                continue
            w = w_pair[k] if reuse else weight(dist(x, y, i, j), re)
            s += w * ps[j]
        rhs[r] += coef * s

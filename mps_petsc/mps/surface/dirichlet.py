"""The free-surface particle's Dirichlet value: p = 0 at its centre, or at the surface it stands for.

A free-surface particle sits half a spacing under the water's surface. With a gradient that is exact
on linear fields (mps.gradient = "corrected") p = 0 at its centre puts the whole field under it
rho g l0 / 2 low: 2 % of a 25-row column's hydrostatic load. "gradient" (mps.surface_pressure) gives
it the pressure half a spacing of its last pressure gradient makes along its outward normal instead,
(l0 / 2) max(0, -n . grad p), n against the neighbours' asymmetry sum_j w_ij e_ij (Khayyer, Gotoh &
Shao 2009): where the surface meets a wall the gradient has a part along the surface, which must not
count. The value enters the PPE's right-hand side (the matrix keeps its symmetric Dirichlet rows):
rhs_i = D p_s on the Dirichlet row, and + coef w_ij p_s on each solved neighbour, whose row left p_s out."""
import numpy as np
from numba import njit, prange

from ..weights import pair_weight
from ...particles import FLUID
from .asymmetry import neighbour_sums


@njit(cache=True, parallel=True)
def surface_values(x, y, kind, solved, n_rows, ptr, idx, re, w_pair, gx, gy, half, out):
    """out[i] = half max(0, -n_i . grad p_i) for an owned fluid particle on a Dirichlet row, 0 for the
    other owned rows (the ghosts' values come from their owners). w_pair: the density pass's weights
    at re of the pairs in idx order, or empty."""
    for i in prange(n_rows):
        out[i] = 0.0
        if kind[i] != FLUID or solved[i]:
            continue
        _, ax, ay = neighbour_sums(x, y, i, ptr, idx, re, w_pair)
        a = np.sqrt(ax * ax + ay * ay)
        if a > 0.0:
            out[i] = half * max(0.0, (ax * gx[i] + ay * gy[i]) / a)   # n = -a / |a|


@njit(cache=True, parallel=True)
def add_to_rhs(x, y, rows, solved, ptr, stop, idx, re, coef, w_pair, dirichlet_diag, ps, rhs, guess):
    """The Dirichlet values ps in the PPE's rhs (pressure_system's rows, neighbours and weights): a
    Dirichlet row reads D ps_i, a solved row gains coef w_ij ps_j from each Dirichlet neighbour."""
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
            s += pair_weight(x, y, i, j, k, re, w_pair)[0] * ps[j]
        rhs[r] += coef * s

"""Free surface by number density and the asymmetry of the neighbourhood.

A particle in disordered water (a run-up sheet, a breaking crest) reads n/n0 = 0.8-0.97 at 2.1 l0
though water surrounds it; the density test alone makes such a sheet all p = 0, a dust of particles
that push on nothing and never re-compact. Its neighbours are spread all round, though, where a
surface particle's sit on one side (the vector test of Khayyer, Gotoh & Shao 2009, as PolyMPS
keeps it). A fluid particle is on the surface when n < beta n0 and either its neighbour asymmetry
exceeds alpha times a flat surface's, or it is sparse (n < SPARSE n0: spray, whatever its symmetry).
"""
import numpy as np
from numba import njit, prange

from ..weights import pair_weight
from ...particles import FLUID, WALL

SPARSE = 0.8   # n/n0 under which a particle is spray, whatever its symmetry


def flat_asymmetry(re_over_l0):
    """|sum_j e_ij w_ij| / n0 of the top row of a square lattice (the flat surface), at re."""
    m = int(np.ceil(re_over_l0)) + 1
    i, j = [a.ravel() for a in np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1))]
    r = np.hypot(i, j)
    inside = (r > 0) & (r <= re_over_l0 * (1 + 1e-12))
    w = re_over_l0 / r[inside] - 1.0
    below = j[inside] <= 0
    return float(abs(np.sum(w[below] * j[inside][below] / r[inside][below])) / w.sum())


@njit(cache=True)
def neighbour_sums(x, y, i, ptr, idx, re, w_pair):
    """(sum_j w_ij, sum_j w_ij e_ij) of particle i over all its neighbours at radius re: its number
    density and asymmetry vector (which points into the water). w_pair: the density pass's weights
    when its radius is re, else empty (weights.pair_weight)."""
    s = 0.0
    ax = 0.0
    ay = 0.0
    for k in range(ptr[i], ptr[i + 1]):
        j = idx[k]
        w, r = pair_weight(x, y, i, j, k, re, w_pair)
        if w > 0.0:
            s += w
            ax += w * (x[j] - x[i]) / r
            ay += w * (y[j] - y[i]) / r
    return s, ax, ay


@njit(cache=True, parallel=True)
def density_asymmetry(x, y, n_rows, ptr, idx, re, n0, nd, asym, w_pair):
    """Number density (all kinds) at radius re and |sum_j e_ij w_ij| / n0 of each row."""
    for i in prange(n_rows):
        s, ax, ay = neighbour_sums(x, y, i, ptr, idx, re, w_pair)
        nd[i] = s
        asym[i] = np.sqrt(ax * ax + ay * ay) / n0


@njit(cache=True)
def unknowns(kind, nd, asym, wet, n0, beta, asym_min, n_rows, solved):
    """Solved rows: fluid unless n < beta n0 and (asym > asym_min or n < SPARSE n0); wetted walls."""
    for i in range(n_rows):
        if kind[i] == FLUID:
            low = nd[i] < beta * n0
            solved[i] = not (low and (asym[i] > asym_min or nd[i] < SPARSE * n0))
        else:
            solved[i] = kind[i] == WALL and wet[i] == 1

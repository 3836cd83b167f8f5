"""Free surface by number density and neighbour count at a radius of its own.

A fluid particle is on the surface only when its number density at the surface radius is under
beta n0 and it also has fewer neighbours than count_min there (the pair of tests of Lee et al.
2011, kept by PolyMPS). At 2.1 l0 a settled lattice's second row already reads n/n0 = 0.99, so only
the top row is Dirichlet, where the density at 4 l0 makes three rows p = 0. The density and count at
re_s come from the density pass (mps/kernels.py number_density, its nd_s and count_s).
"""
from numba import njit

from ...particles import FLUID, WALL


@njit(cache=True)
def unknowns_two_criteria(kind, nd, count, wet, beta_n0, count_min, n_rows, solved):
    """Solved rows: fluid unless both nd < beta n0 and count < count_min; wetted walls."""
    for i in range(n_rows):
        if kind[i] == FLUID:
            solved[i] = not (nd[i] < beta_n0 and count[i] < count_min)
        else:
            solved[i] = kind[i] == WALL and wet[i] == 1

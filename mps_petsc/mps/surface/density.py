"""The seed's free-surface rule: a fluid particle with n < beta n0 at the density radius is on the
surface (the Dirichlet row p = 0); wetted walls are solved."""
from numba import njit

from ...particles import FLUID, WALL


@njit(cache=True)
def unknowns(kind, nd, wet, beta_n0, n_rows, solved):
    """Which rows the PPE solves: fluid not on the free surface (n >= beta n0) and wetted walls."""
    for i in range(n_rows):
        solved[i] = (kind[i] == FLUID and nd[i] >= beta_n0) or (kind[i] == WALL and wet[i] == 1)

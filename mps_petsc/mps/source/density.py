"""Koshizuka & Oka's density source: -lap p = coef (n* - n0)/n0 (coef = relaxation rho/dt^2)."""
from numba import njit

from ...particles import WALL


@njit(cache=True)
def ppe_source(rows, kind, solved, nd, n0, coef, p, rhs, guess, near):
    """The PPE's rhs, coef (n* - n0)/n0 on solved rows and 0 on Dirichlet rows (on walls, and on rows
    flagged in `near` when it is not empty, only compression counts: a wetted wall's deficit is its
    dry side, a row by the free surface's its air side), and the guess: the last pressure on solved
    rows."""
    for r in range(rows.size):
        i = rows[r]
        if solved[i]:
            excess = (nd[i] - n0) / n0
            one_sided = kind[i] == WALL or (near.size > 0 and near[r] == 1)
            rhs[r] = coef * (max(excess, 0.0) if one_sided else excess)
            guess[r] = p[i]
        else:
            rhs[r] = 0.0
            guess[r] = 0.0

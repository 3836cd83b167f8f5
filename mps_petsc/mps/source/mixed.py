"""Mixed source of Tanaka & Masunaga (2010, J. Comput. Phys. 229):
-lap p = -(rho/dt) div u* + gamma (rho/dt^2) (n* - n0)/n0, gamma << 1 (0.01-0.1)."""
import numpy as np
from numba import njit, prange

from ..weights import DIM, weight
from ...particles import WALL


@njit(cache=True, parallel=True)
def divergence(x, y, u, v, n_rows, ptr, idx, re, n0, rows, out):
    """<div u>_r = (d/n0) sum_j (u_j - u_i).r_ij w_ij / r_ij^2 of PPE row r (particle rows[r]), over
    every neighbour within re (walls and dummies carry the wall's velocity)."""
    for r in prange(rows.size):
        i = rows[r]
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            rx = x[j] - x[i]
            ry = y[j] - y[i]
            r2 = rx * rx + ry * ry
            w = weight(np.sqrt(r2), re)
            if w > 0.0:
                s += ((u[j] - u[i]) * rx + (v[j] - v[i]) * ry) * w / r2
        out[r] = DIM / n0 * s


@njit(cache=True)
def mixed_source(rows, kind, solved, nd, n0, div, rho, dt, gamma, p, rhs, guess):
    """rhs on solved rows (on walls only compression counts in the density part), 0 on Dirichlet
    rows; the guess is the last pressure."""
    for r in range(rows.size):
        i = rows[r]
        if solved[i]:
            excess = (nd[i] - n0) / n0
            if kind[i] == WALL:
                excess = max(excess, 0.0)
            rhs[r] = -rho / dt * div[r] + gamma * rho / (dt * dt) * excess
            guess[r] = p[i]
        else:
            rhs[r] = 0.0
            guess[r] = 0.0

"""Mixed source of Tanaka & Masunaga (2010, J. Comput. Phys. 229):
-lap p = -(rho/dt) div u* + gamma (rho/dt^2) (n* - n0)/n0, gamma << 1 (0.01-0.1)."""
import numpy as np
from numba import njit, prange

from ..weights import DIM, weight
from ...particles import WALL


@njit(cache=True, parallel=True)
def divergence(x, y, u, v, n_rows, ptr, idx, re, n0, rows, out, corrected=False):
    """<div u>_r of PPE row r (particle rows[r]) over every neighbour within re (walls and dummies
    carry the wall's velocity): the plain form (d/n0) sum_j (u_j - u_i).r_ij w_ij / r_ij^2, or
    (corrected) tr(S M^-1) with S = sum_j w (u_j - u_i) r_ij^T / r^2 and M = sum_j w r_ij r_ij^T / r^2,
    exact for any linear field also where the free surface cuts the neighbourhood (the plain form
    where M is nearly singular: neighbours on a line)."""
    for r in prange(rows.size):
        i = rows[r]
        s = 0.0
        sxy = syx = 0.0
        mxx = mxy = myy = 0.0
        sxx = syy = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            rx = x[j] - x[i]
            ry = y[j] - y[i]
            r2 = rx * rx + ry * ry
            w = weight(np.sqrt(r2), re)
            if w > 0.0:
                du = u[j] - u[i]
                dv = v[j] - v[i]
                s += (du * rx + dv * ry) * w / r2
                if corrected:
                    a = w / r2
                    sxx += a * du * rx
                    sxy += a * du * ry
                    syx += a * dv * rx
                    syy += a * dv * ry
                    mxx += a * rx * rx
                    mxy += a * rx * ry
                    myy += a * ry * ry
        det = mxx * myy - mxy * mxy
        tr = mxx + myy
        if corrected and det > 0.1 * 0.25 * tr * tr:
            # tr(S M^-1), M^-1 = [[myy, -mxy], [-mxy, mxx]] / det
            out[r] = (sxx * myy - sxy * mxy - syx * mxy + syy * mxx) / det
        else:
            out[r] = DIM / n0 * s


@njit(cache=True)
def mixed_source(rows, kind, solved, nd, n0, div, rho, dt, gamma, p, rhs, guess, near):
    """rhs on solved rows (on walls, and on rows flagged in `near` when it is not empty, only
    compression counts in the density part), 0 on Dirichlet rows; the guess is the last pressure."""
    for r in range(rows.size):
        i = rows[r]
        if solved[i]:
            excess = (nd[i] - n0) / n0
            if kind[i] == WALL or (near.size > 0 and near[r] == 1):
                excess = max(excess, 0.0)
            rhs[r] = -rho / dt * div[r] + gamma * rho / (dt * dt) * excess
            guess[r] = p[i]
        else:
            rhs[r] = 0.0
            guess[r] = 0.0

"""Higher-order source of Khayyer & Gotoh (2009, Coastal Eng. 56), with their error compensation
(ECS, 2011, J. Comput. Phys. 230): -lap p = (rho/(n0 dt)) Dn/Dt [+ ECS], where for w = re/r - 1
Dn/Dt = -re sum_j r_ij.u_ij / r_ij^3, and ECS = |e| (rho/(n0 dt)) Dn/Dt + |dt Dn/Dt / n0| (rho/dt^2) e,
e = (n - n0)/n0 (compression only on walls)."""
import numpy as np
from numba import njit, prange

from ...particles import WALL


@njit(cache=True, parallel=True)
def hs_source(x, y, u, v, kind, rows, solved, ptr, idx, re, nd, n0, rho, dt, ecs, p, rhs, guess):
    for r in prange(rows.size):
        i = rows[r]
        if not solved[i]:
            rhs[r] = 0.0
            guess[r] = 0.0
            continue
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            rx = x[j] - x[i]
            ry = y[j] - y[i]
            d = np.sqrt(rx * rx + ry * ry)
            if 0.0 < d <= re:
                s += (rx * (u[j] - u[i]) + ry * (v[j] - v[i])) / (d * d * d)
        dndt = -re * s
        val = rho / (n0 * dt) * dndt
        if ecs:
            e = (nd[i] - n0) / n0
            if kind[i] == WALL:
                e = max(e, 0.0)
            val += abs(e) * rho / (n0 * dt) * dndt + abs(dt * dndt / n0) * rho / (dt * dt) * e
        rhs[r] = val
        guess[r] = p[i]

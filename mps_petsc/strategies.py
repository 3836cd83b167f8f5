"""Prototype strategy kernels: surface rule, source terms (to be split into strategy folders)."""
import numpy as np
from numba import njit, prange

from .kernels import DIM, weight, _dist
from .particles import FLUID, WALL, DUMMY


@njit(cache=True, parallel=True)
def surface_density(x, y, kind, n_rows, ptr, idx, re, nd, count):
    """Number density and neighbour count (all kinds) of each row at the surface radius re."""
    for i in prange(n_rows):
        s = 0.0
        c = 0
        for k in range(ptr[i], ptr[i + 1]):
            r = _dist(x, y, i, idx[k])
            if r <= re:
                s += weight(r, re)
                c += 1
        nd[i] = s
        count[i] = c


@njit(cache=True)
def unknowns_two_criteria(kind, nd, count, wet, beta_n0, count_min, n_rows, solved):
    """Fluid rows are on the free surface (Dirichlet) only when both their number density is under
    beta n0 and their neighbour count under count_min (Lee et al. 2011's pair of tests); wetted
    walls are solved."""
    for i in range(n_rows):
        if kind[i] == FLUID:
            solved[i] = not (nd[i] < beta_n0 and count[i] < count_min)
        else:
            solved[i] = kind[i] == WALL and wet[i] == 1


@njit(cache=True, parallel=True)
def divergence(x, y, u, v, kind, n_rows, ptr, idx, re, n0, rows, out):
    """<div u>_r = (d/n0) sum_j (u_j - u_i).r_ij w_ij / r_ij^2 for PPE row r (particle rows[r]),
    over every neighbour (walls and dummies carry the wall's velocity)."""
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
    """Tanaka & Masunaga (2010): -lap p = -(rho/dt) div u* + gamma (rho/dt^2) (n* - n0)/n0 on solved
    rows (on walls only compression counts in the density part), 0 on Dirichlet rows."""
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


@njit(cache=True, parallel=True)
def hs_source(x, y, u, v, kind, rows, solved, ptr, idx, re, nd, n0, rho, dt, ecs, p, rhs, guess):
    """Khayyer & Gotoh (2009) HS source -lap p = (rho/(n0 dt)) Dn/Dt with
    Dn/Dt = -re sum_j r_ij.u_ij / r_ij^3, plus (ecs) their 2011 error compensation
    (rho/(n0 dt)) (|e| Dn/Dt + |Dn/Dt| e)... scaled as in OpenMPS: e = (n - n0)/n0."""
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
            val += rho / (n0 * dt) * (abs(e) * dndt) + rho / (dt * dt) * abs(dndt * dt / n0) * e
        rhs[r] = val
        guess[r] = p[i]


@njit(cache=True, parallel=True)
def local_min_pressure(p, kind, n_rows, ptr, idx, w_pair, with_dummies, out):
    """p^_i: the minimum pressure over i and its pressure-carrying neighbours within the density
    radius (w_pair > 0), for fluid rows; p_i elsewhere."""
    for i in prange(n_rows):
        m = p[i]
        if kind[i] == FLUID:
            for k in range(ptr[i], ptr[i + 1]):
                j = idx[k]
                if w_pair[k] > 0.0 and (with_dummies or kind[j] != DUMMY) and p[j] < m:
                    m = p[j]
        out[i] = m


@njit(cache=True, parallel=True)
def cmps_gradient(x, y, p, phat, kind, n_rows, ptr, idx, n0, with_dummies, gx, gy, w_pair):
    """Khayyer & Gotoh (2008) CMPS gradient, antisymmetric in i and j (momentum conserving):
    (d/n0) sum_j [(p_i + p_j) - (p^_i + p^_j)] r_ij w_ij / r_ij^2."""
    for i in prange(n_rows):
        gx[i] = 0.0
        gy[i] = 0.0
        if kind[i] != FLUID:
            continue
        sx = 0.0
        sy = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            w = w_pair[k]
            if w == 0.0 or (not with_dummies and kind[j] == DUMMY):
                continue
            rx = x[j] - x[i]
            ry = y[j] - y[i]
            f = ((p[i] + p[j]) - (phat[i] + phat[j])) * w / (rx * rx + ry * ry)
            sx += f * rx
            sy += f * ry
        gx[i] = DIM / n0 * sx
        gy[i] = DIM / n0 * sy

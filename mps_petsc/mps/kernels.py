"""The fractional step's MPS operators (Koshizuka & Oka 1996) as numba kernels over flat arrays: number
density, viscosity, the explicit step and the pressure correction.

Every kernel computes rows i < n_rows (owned particles) from a CSR neighbour list whose columns
may be ghosts; it filters neighbours by its own radius. No MPI here.
"""
import numpy as np
from numba import njit, prange

from ..particles import FLUID
from .weights import dist, weight


@njit(cache=True, parallel=True)
def number_density(x, y, kind, n_rows, ptr, idx, re, out, wet, w_pair, re_in=0.0, idx_in=None, w_in=None, stop=None,
                   touch=np.inf, re_s=0.0, nd_s=None, count_s=None):
    """n_i = sum_j w_ij over all kinds; wet[i] = 1 where a fluid particle is within re and either at or
    above particle i or within `touch` of it (a wetted wall: the water it holds, or touching it; the
    default touch = inf: any fluid particle within re).
    w_pair[k] keeps w of pair k (idx order): the PPE and the gradient at these positions reuse it.
    With idx_in: the pairs within re_in (the Laplacian's radius, when not re) and their weights there, in
    each row's own room of the list, row i's in idx_in[ptr[i]:stop[i]] (same order), so that the
    PPE loops over its own neighbours only. That write is unconditional and its count steps by the
    test: no branch on the distance. With nd_s: the number density and neighbour count (all kinds)
    at the free-surface rule's radius re_s (mps/surface/count.py) in the same pass, branch-free too
    (a branch on 2.1 l0 in a 4 l0 list took 1.6-1.9 times as long; a pass of its own, branch-free,
    two thirds of this pass's time: docs/performance.md)."""
    for i in prange(n_rows):
        s = 0.0
        touched = False
        c = ptr[i]
        s_s = 0.0
        c_s = 0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            r = dist(x, y, i, j)
            w = weight(r, re)
            w_pair[k] = w
            s += w
            if nd_s is not None:
                s_s += weight(r, re_s)
                c_s += r <= re_s
            # bitwise, not `and`/`or`: a short-circuit is a branch on the distance (1.25 times the pass's time)
            touched |= (kind[j] == FLUID) & (r <= re) & ((r <= touch) | (y[j] >= y[i]))
            if idx_in is not None:
                w2 = weight(r, re_in)
                idx_in[c] = j
                w_in[c] = w2
                c += w2 > 0.0
        out[i] = s
        wet[i] = touched
        if stop is not None:
            stop[i] = c
        if nd_s is not None:
            nd_s[i] = s_s
            count_s[i] = c_s


@njit(cache=True, parallel=True)
def viscous_acceleration(x, y, u, v, kind, n_rows, ptr, idx, re, coef, nu, ax, ay):
    """nu <lap u>_i for fluid rows (both components in one pass), 0 elsewhere, with
    <lap f>_i = coef * sum_j (f_j - f_i) w_ij, coef = 2d/(lambda n0), over all kinds."""
    for i in prange(n_rows):
        su = 0.0
        sv = 0.0
        if kind[i] == FLUID:
            for k in range(ptr[i], ptr[i + 1]):
                j = idx[k]
                w = weight(dist(x, y, i, j), re)
                su += (u[j] - u[i]) * w
                sv += (v[j] - v[i]) * w
        ax[i] = nu * coef * su
        ay[i] = nu * coef * sv


@njit(cache=True, parallel=True)
def explicit_step(x, y, u, v, kind, n_rows, ax, ay, gx, gy, dt):
    """u* = u + dt (a_visc + g); r* = r + dt u*, for fluid rows."""
    for i in prange(n_rows):
        if kind[i] != FLUID:
            continue
        u[i] += dt * (ax[i] + gx)
        v[i] += dt * (ay[i] + gy)
        x[i] += dt * u[i]
        y[i] += dt * v[i]


@njit(cache=True, parallel=True)
def correct(x, y, u, v, kind, gx, gy, n_rows, dt, rho):
    """u' = -(dt/rho) grad p; u += u'; r += dt u' for fluid rows."""
    for i in prange(n_rows):
        if kind[i] != FLUID:
            continue
        du = -dt / rho * gx[i]
        dv = -dt / rho * gy[i]
        u[i] += du
        v[i] += dv
        x[i] += dt * du
        y[i] += dt * dv

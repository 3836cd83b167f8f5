"""Free surface by the scan region of Marrone et al. (2010, J. Comput. Phys. 229): a fluid particle
is on the surface when no neighbour (of any kind) lies in the umbrella-shaped region on its outer
side, the cone of half-angle 45 degrees from the particle along its outward normal, capped by the
circle of radius h around x_i + h n. The normal points away from the neighbours (minus the weighted
sum of their directions). Every fluid particle is tested: in full water the region always holds a
neighbour, whatever the normal.

The density test alone flags the top three rows of settled water at re = 4 l0 (0.622, 0.868, 0.970
n0) and a disordered run-up sheet all through; the scan region keeps only the particles with air
above them Dirichlet, also when a top row has fallen onto the one below and reads as dense as the
inside (0.975 n0 at 0.6 l0 down), where a density test, with any second criterion, solves it and the
water loses its Dirichlet rows.
"""
import numpy as np
from numba import njit, prange

from ..weights import weight
from ...particles import FLUID, WALL

SQRT2 = np.sqrt(2.0)


@njit(cache=True, parallel=True)
def unknowns(x, y, kind, nd, wet, beta_n0, n_rows, ptr, idx, re, h, solved):
    """Solved rows: fluid unless its scan region of size h is empty (or, with no direction to its
    neighbours, n < beta n0); wetted walls."""
    for i in prange(n_rows):
        if kind[i] != FLUID:
            solved[i] = kind[i] == WALL and wet[i] == 1
            continue
        ax = 0.0
        ay = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            rx = x[j] - x[i]
            ry = y[j] - y[i]
            r = np.sqrt(rx * rx + ry * ry)
            w = weight(r, re)
            if w > 0.0:
                ax += w * rx / r
                ay += w * ry / r
        norm = np.sqrt(ax * ax + ay * ay)
        if norm <= 1e-12 * nd[i]:   # neighbours spread evenly, or none: the density test decides
            solved[i] = nd[i] >= beta_n0
            continue
        nx = -ax / norm
        ny = -ay / norm
        covered = False
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            rx = x[j] - x[i]
            ry = y[j] - y[i]
            r = np.sqrt(rx * rx + ry * ry)
            if r >= 2.0 * h or r == 0.0:
                continue
            qx = rx - h * nx      # from the region's centre T = x_i + h n
            qy = ry - h * ny
            if r >= SQRT2 * h:
                covered = qx * qx + qy * qy < h * h
            else:
                covered = abs(qx * nx + qy * ny) + abs(qx * ny - qy * nx) < h
            if covered:
                break
        solved[i] = 1 if covered else 0

"""The MPS pressure gradient (Koshizuka & Oka 1996) with p^_i = p_i (the seed's form) or the local
minimum (Koshizuka's stable form)."""
from numba import njit, prange

from ..kernels import DIM
from ...particles import DUMMY, FLUID


@njit(cache=True, parallel=True)
def pressure_gradient(x, y, p, kind, n_rows, ptr, idx, re, n0, use_pmin, with_dummies, gx, gy, w_pair,
                      pmin_scale=1.0):
    """<grad p>_i = (d/n0) sum_j (p_j - p^_i) r_ij w_ij / |r_ij|^2 over the fluid and wall neighbours,
    and the dummies too when they carry pressure; p^_i = p_i (seed) or the minimum over i and those
    neighbours (Koshizuka's stable form). One pass: sum p_j r w/r^2 and r w/r^2 apart, then
    subtract p^_i times the second. w_pair: the density pass's weights (radius re) of these pairs.
    pmin_scale k (p_min form): p^_i = p_i - k (p_i - min), the strength of the repulsion p_min adds
    (1: Koshizuka's; 0: the seed's p_i form)."""
    for i in prange(n_rows):
        gx[i] = 0.0
        gy[i] = 0.0
        if kind[i] != FLUID:
            continue
        ph = p[i]
        sx = 0.0
        sy = 0.0
        cx = 0.0
        cy = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not with_dummies and kind[j] == DUMMY:
                continue
            rx = x[j] - x[i]
            ry = y[j] - y[i]
            w = w_pair[k]
            if w == 0.0:
                continue
            if use_pmin and p[j] < ph:  # w > 0: within re
                ph = p[j]
            r2 = rx * rx + ry * ry
            f = w / r2
            sx += p[j] * f * rx
            sy += p[j] * f * ry
            cx += f * rx
            cy += f * ry
        if use_pmin and pmin_scale != 1.0:
            ph = p[i] - pmin_scale * (p[i] - ph)
        gx[i] = DIM / n0 * (sx - ph * cx)
        gy[i] = DIM / n0 * (sy - ph * cy)

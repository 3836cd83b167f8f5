"""The wall rows' source scaled to the part of their neighbourhood the PPE sees.

A wall particle's number density counts the dummies behind it, but its Laplacian runs over fluid and
wall neighbours only (the dummies are outside the PPE: a Neumann side). The same density excess then
asks a wall row for about twice the pressure an interior row would give it, and dummies that carry
the wall's pressure push that surplus back into the water (seen on the Zhou dam break at H/20: a
plateau 3.4 times the experiment's). Scaling the wall row's source by the share of its Laplacian
weight that falls on fluid and wall neighbours is the half-cell of a finite-volume Neumann boundary.
"""
from numba import njit, prange

from ..weights import pair_weight
from ...particles import DUMMY, WALL


@njit(cache=True, parallel=True)
def scale_wall_source(x, y, kind, rows, solved, ptr, idx, re, rhs, w_pair):
    """rhs[r] *= sum_{fluid, wall} w / sum_all w at radius re, for solved wall rows. w_pair: the
    density pass's pair weights when its radius is re (the default), else empty."""
    for r in prange(rows.size):
        i = rows[r]
        if kind[i] != WALL or not solved[i]:
            continue
        seen = 0.0
        total = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            w, _ = pair_weight(x, y, i, j, k, re, w_pair)
            total += w
            if kind[j] != DUMMY:
                seen += w
        if total > 0.0:
            rhs[r] *= seen / total

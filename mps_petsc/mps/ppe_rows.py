"""The PPE's rows as numba kernels: -lap p = rhs in the CSR parts PETSc's MPIAIJ takes (solver/ppe.py
hands them over)."""
import numpy as np
from numba import njit, prange

from ..particles import DUMMY
from .weights import dist, weight


@njit(cache=True, parallel=True)
def ppe_rows(x, y, kind, rows, ptr, stop, idx, re, coef, col, solved, shift, dirichlet_diag, lo, hi, bounds, base,
             dcols, dvals, dcount, ocols, ovals, ocount, w_pair, air):
    """Rows of -lap p = rhs, split as PETSc's MPIAIJ wants them: columns this rank owns, [lo, hi),
    in local numbering (dcols), the others in global numbering (ocols), each part sorted. Row r is
    particle rows[r], with dcount[r] and ocount[r] entries; the rows of chunk c (bounds[c] to
    bounds[c+1]) are written one after the other from base[c] in both parts.

    A solved row: -<lap p>_i = coef * sum_j w_ij (p_i - p_j) over pressure-carrying neighbours
    (fluid and wall); a neighbour on the free surface (p = 0) adds to the diagonal only. A
    free-surface row is the Dirichlet row p_i = 0 (diagonal only), so the matrix stays symmetric
    and the same size from step to step; `shift` (relative) keeps a cluster without any p = 0
    neighbour non-singular. Row i's neighbours are idx[ptr[i]:stop[i]]; w_pair: their weights at
    radius re if the density pass computed them (kernels.number_density), else empty. air: per row,
    the weight of its neighbourhood that is air (p = 0 there: it adds to the diagonal), or empty.
    """
    reuse = w_pair.size > 0
    for c in prange(bounds.size - 1):
        ad = base[c]
        ao = base[c]
        for r in range(bounds[c], bounds[c + 1]):
            i = rows[r]
            ci = col[i] - lo
            md = 1      # the diagonal is written last, into the room kept at ad
            mo = 0
            diag = 0.0
            below = 0   # columns under the diagonal's
            # with particles in cell order, neighbours come in column order: a sort only when not
            d_sorted = True
            o_sorted = True
            d_last = -1
            o_last = -1
            if solved[i]:
                for k in range(ptr[i], stop[i]):
                    j = idx[k]
                    if kind[j] == DUMMY:
                        continue
                    w = w_pair[k] if reuse else weight(dist(x, y, i, j), re)
                    if w == 0.0:
                        continue
                    diag += coef * w
                    if solved[j]:
                        cj = col[j]
                        if lo <= cj < hi:
                            cj -= lo
                            below += cj < ci
                            d_sorted &= cj > d_last
                            d_last = cj
                            dcols[ad + md] = cj
                            dvals[ad + md] = -coef * w
                            md += 1
                        else:
                            o_sorted &= cj > o_last
                            o_last = cj
                            ocols[ao + mo] = cj
                            ovals[ao + mo] = -coef * w
                            mo += 1
            if air.size > 0 and solved[i]:
                diag += coef * air[r]
            if not d_sorted:
                below = 0
                _sort_row(dcols, dvals, ad + 1, ad + md)
                while below < md - 1 and dcols[ad + 1 + below] < ci:
                    below += 1
            for s in range(ad, ad + below):  # the smaller columns move down one, the diagonal goes after them
                dcols[s] = dcols[s + 1]
                dvals[s] = dvals[s + 1]
            dcols[ad + below] = ci
            dvals[ad + below] = diag * (1.0 + shift) if diag > 0.0 else dirichlet_diag
            if not o_sorted:
                _sort_row(ocols, ovals, ao, ao + mo)
            dcount[r] = md
            ocount[r] = mo
            ad += md
            ao += mo


@njit(cache=True)
def chunk_room(ptr, rows, bounds):
    """Worst-case offset of every chunk of PPE rows: room for each row's neighbours and diagonal."""
    base = np.zeros(bounds.size, np.int64)
    for c in range(bounds.size - 1):
        room = 0
        for r in range(bounds[c], bounds[c + 1]):
            room += ptr[rows[r] + 1] - ptr[rows[r]] + 1
        base[c + 1] = base[c] + room
    return base


@njit(cache=True, inline="always")
def _sort_row(cols, vals, a, b):
    """Insertion sort of cols[a:b] (carrying vals): O(entries + inversions); between halo builds
    particles drift from cell order and a row comes nearly sorted."""
    for s in range(a + 1, b):
        cj = cols[s]
        vj = vals[s]
        t = s - 1
        while t >= a and cols[t] > cj:
            cols[t + 1] = cols[t]
            vals[t + 1] = vals[t]
            t -= 1
        cols[t + 1] = cj
        vals[t + 1] = vj

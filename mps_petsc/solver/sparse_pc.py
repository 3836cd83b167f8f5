"""A sparser matrix for the preconditioner: the PPE's couplings between particles farther apart than
a radius dropped and lumped onto the diagonal.

The MPS Laplacian at re = 4 l0 couples each particle to about 50 others; BoomerAMG's setup and its
smoothing sweeps cost in proportion to those entries. CG still solves the full matrix to its
tolerance (KSPSetOperators(A, P)): only the preconditioner sees the short-range couplings. Lumping
(the dropped weight taken off the diagonal, so a row keeps its sum) keeps P close to A on smooth
pressure fields, which is what the AMG's coarse levels must get right. A neighbour at p = 0 stays
on the diagonal at any distance, and ppe.DIAGONAL_SHIFT keeps a group of rows that P leaves with no
such neighbour non-singular, as it does for A.
"""
import numba
import numpy as np
from numba import njit, prange

from ..mps.scratch import chunks, close_gaps


@njit(cache=True, parallel=True)
def _sparsify(dptr, dcols, dvals, optr, ocols, ovals, cut, bounds, pdc, pdv, dn, poc, pov, on):
    """Rows of chunk c written one after the other from the chunk's offset in A; every entry is
    written and the write position moves on only for a kept one, so no branch depends on which
    entries a row keeps (they come in no order of distance). A write never passes the entry it
    copies, so a chunk stays within its own entries of A."""
    for c in prange(bounds.size - 1):
        a = dptr[bounds[c]]
        b = optr[bounds[c]]
        for r in range(bounds[c], bounds[c + 1]):
            start_d, start_o = a, b
            dropped = 0.0
            at = a
            for s in range(dptr[r], dptr[r + 1]):
                v, col = dvals[s], dcols[s]
                pdc[a] = col
                pdv[a] = v
                if col == r:
                    at = a
                k = 1 if (col == r) | (-v >= cut) else 0
                dropped -= v * (1 - k)
                a += k
            for s in range(optr[r], optr[r + 1]):
                v = ovals[s]
                poc[b] = ocols[s]
                pov[b] = v
                k = 1 if -v >= cut else 0
                dropped -= v * (1 - k)
                b += k
            pdv[at] -= dropped
            dn[r] = a - start_d
            on[r] = b - start_o


def sparsified(blocks, cut, scratch=None):
    """assemble()'s two CSR blocks (diagonal block in local columns, the other in global ones) with
    every off-diagonal entry weaker than `cut` (entries are -coef w <= 0) dropped, and the dropped
    weight taken off its row's diagonal. With `scratch`, the arrays are reused at the next call
    (PETSc holds them until the matrix made of them is destroyed)."""
    get = scratch.get if scratch is not None else lambda name, size, dtype: np.empty(size, dtype)
    (dptr, dcols, dvals), (optr, ocols, ovals) = blocks
    m = dptr.size - 1
    bounds = chunks(m, numba.get_num_threads())
    out = [(get(f"pc_c{k}", ptr[-1], cols.dtype), get(f"pc_v{k}", ptr[-1], np.float64),
            get(f"pc_n{k}", m, np.int64)) for k, (ptr, cols) in enumerate(((dptr, dcols), (optr, ocols)))]
    (pdc, pdv, dn), (poc, pov, on) = out
    _sparsify(dptr, dcols, dvals, optr, ocols, ovals, cut, bounds, pdc, pdv, dn, poc, pov, on)
    result = []
    for (cols, vals, count), ptr in zip(out, (dptr, optr)):
        indptr = np.zeros(m + 1, dptr.dtype)
        np.cumsum(count, out=indptr[1:])
        close_gaps((cols, vals), bounds, ptr[bounds], indptr[bounds])
        result.append((indptr, cols[:indptr[-1]], vals[:indptr[-1]]))
    return tuple(result)

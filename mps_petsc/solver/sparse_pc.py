"""A sparser matrix for the preconditioner: the PPE's couplings between particles farther apart than
a radius dropped and lumped onto the diagonal.

The MPS Laplacian at re = 4 l0 couples each particle to about 50 others; BoomerAMG's setup and its
smoothing sweeps cost in proportion to those entries. CG still solves the full matrix to its
tolerance (KSPSetOperators(A, P)): only the preconditioner sees the short-range couplings. Lumping
(the dropped weight taken off the diagonal, so a row keeps its sum) keeps P close to A on smooth
pressure fields, which is what the AMG's coarse levels must get right; a fraction `keep` of the
dropped weight stays on the diagonal so that a group of rows tied to the rest only by long couplings
stays non-singular.
"""
import numpy as np
from numba import njit, prange

PC_KEEP = 0.0   # of the dropped weight, the share left on the diagonal


@njit(cache=True, parallel=True)
def _count(dptr, dcols, dvals, optr, ovals, cut, dn, on):
    for r in prange(dptr.size - 1):
        k = 0
        for s in range(dptr[r], dptr[r + 1]):
            if dcols[s] == r or -dvals[s] >= cut:
                k += 1
        dn[r] = k
        k = 0
        for s in range(optr[r], optr[r + 1]):
            if -ovals[s] >= cut:
                k += 1
        on[r] = k


@njit(cache=True, parallel=True)
def _write(dptr, dcols, dvals, optr, ocols, ovals, cut, keep, pd, pdc, pdv, po, poc, pov):
    for r in prange(dptr.size - 1):
        dropped = 0.0
        a = pd[r]
        at = -1
        for s in range(dptr[r], dptr[r + 1]):
            v = dvals[s]
            if dcols[s] == r:
                at = a
            elif -v < cut:
                dropped -= v
                continue
            pdc[a] = dcols[s]
            pdv[a] = v
            a += 1
        a = po[r]
        for s in range(optr[r], optr[r + 1]):
            v = ovals[s]
            if -v < cut:
                dropped -= v
                continue
            poc[a] = ocols[s]
            pov[a] = v
            a += 1
        pdv[at] -= (1.0 - keep) * dropped


def sparsified(blocks, cut, keep):
    """assemble()'s two CSR blocks (diagonal block in local columns, the other in global ones) with
    every off-diagonal entry weaker than `cut` (entries are -coef w <= 0) dropped, and all but
    `keep` of the dropped weight taken off its row's diagonal."""
    (dptr, dcols, dvals), (optr, ocols, ovals) = blocks
    m = dptr.size - 1
    it = dptr.dtype
    dn, on = np.empty(m, np.int64), np.empty(m, np.int64)
    _count(dptr, dcols, dvals, optr, ovals, cut, dn, on)
    pd, po = np.zeros(m + 1, it), np.zeros(m + 1, it)
    np.cumsum(dn, out=pd[1:])
    np.cumsum(on, out=po[1:])
    pdc, pdv = np.empty(pd[-1], dcols.dtype), np.empty(pd[-1])
    poc, pov = np.empty(po[-1], ocols.dtype), np.empty(po[-1])
    _write(dptr, dcols, dvals, optr, ocols, ovals, cut, keep, pd, pdc, pdv, po, poc, pov)
    return (pd, pdc, pdv), (po, poc, pov)

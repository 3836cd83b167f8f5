"""The MPS pressure gradient (Koshizuka & Oka 1996), (d/n0) sum_j (p_j - p^_i) r w / r^2, in four forms:
p^_i = p_i (the seed's), the local minimum (Koshizuka's stable form, its repulsion scaled by
mps.pmin_scale), or p^_i = -p_i, the symmetric (p_i + p_j) pair form of SPH's momentum-conserving
gradient (Monaghan 1992): equal and opposite pair forces, consistent on a full lattice, a repulsion
of 2 p_i where neighbours crowd. (The literal CMPS form of Khayyer & Gotoh 2008,
(p_i + p_j) - (p^_i + p^_j), vanishes on linear fields, where p^ is p shifted by a constant.)
The fourth, "corrected", renormalises: M_i^-1 sum_j w (p_j - p_i) r / r^2 with M_i = sum_j w r r^T / r^2
(Randles & Libersky 1996; in MPS, Khayyer & Gotoh 2011), exact for a linear field however the
particles lie. The plain forms read the gradient times (d/n0) M_i, which moved particles make differ
from the identity by a few per cent inside the water and by tens where the surface or a wall cuts the
neighbourhood: a kick of that share of rho g on every particle, whatever the spacing, is what
scattered a wave's momentum (docs/validation.md). To it is
added k (p_i - p_min) times the p_min form's repulsion (k = mps.pmin_scale), which keeps the
arrangement regular."""
from numba import njit, prange

from ..weights import DIM
from ...particles import DUMMY, FLUID

FORMS = {"seed": 0, "pmin": 1, "symmetric": 2, "corrected": 3}   # mps.gradient -> the kernel's form


@njit(cache=True, parallel=True)
def pressure_gradient(x, y, p, kind, n_rows, ptr, idx, re, n0, form, with_dummies, gx, gy, w_pair,
                      pmin_scale=1.0):
    """<grad p>_i = (d/n0) sum_j (p_j - p^_i) r_ij w_ij / |r_ij|^2 over the fluid and wall neighbours,
    and the dummies too when they carry pressure; p^_i = p_i (seed) or the minimum over i and those
    neighbours (Koshizuka's stable form), or -p_i (symmetric): form is FORMS[mps.gradient]. One pass: sum p_j r w/r^2 and r w/r^2 apart, then
    subtract p^_i times the second. w_pair: the density pass's weights (radius re) of these pairs.
    pmin_scale k (p_min form): p^_i = p_i - k (p_i - min), the strength of the repulsion p_min adds
    (1: Koshizuka's; 0: the seed's p_i form). form 3 (corrected): the renormalised gradient plus that
    repulsion; a spray particle whose M_i is nearly singular takes the p_min form."""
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
        mxx = 0.0
        mxy = 0.0
        myy = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not with_dummies and kind[j] == DUMMY:
                continue
            rx = x[j] - x[i]
            ry = y[j] - y[i]
            w = w_pair[k]
            if w == 0.0:
                continue
            if (form == 1 or form == 3) and p[j] < ph:  # w > 0: within re
                ph = p[j]
            r2 = rx * rx + ry * ry
            f = w / r2
            sx += p[j] * f * rx
            sy += p[j] * f * ry
            cx += f * rx
            cy += f * ry
            if form == 3:
                mxx += f * rx * rx
                mxy += f * rx * ry
                myy += f * ry * ry
        if form == 3:
            det = mxx * myy - mxy * mxy
            full = n0 / DIM
            if det > 0.05 * full * full:
                # (sum_j f r r^T)^-1 sum_j f (p_j - p_i) r: exact on linear fields for any arrangement,
                # plus k (p_i - min) times the p_min form's repulsion
                bx = sx - p[i] * cx
                by = sy - p[i] * cy
                rep = pmin_scale * (p[i] - ph) * DIM / n0
                gx[i] = (myy * bx - mxy * by) / det + rep * cx
                gy[i] = (mxx * by - mxy * bx) / det + rep * cy
                continue
            ph = p[i] - pmin_scale * (p[i] - ph)
        elif form == 1 and pmin_scale != 1.0:
            ph = p[i] - pmin_scale * (p[i] - ph)
        elif form == 2:
            ph = -p[i]
        gx[i] = DIM / n0 * (sx - ph * cx)
        gy[i] = DIM / n0 * (sy - ph * cy)

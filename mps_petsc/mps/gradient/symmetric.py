"""The symmetric pressure gradient: the pair force of SPH's momentum-conserving form (Monaghan 1992)
in MPS operators.

Koshizuka's p_min form pushes particle i by (p_j - p^_i) and j by (p_i - p^_j): the pair forces
differ, and the imbalance acts on the flow as a spurious force. Here both particles of a pair take
the same scalar p_i + p_j, so the pair forces are equal and opposite (linear momentum conserved
to rounding). On a full lattice it is the consistent gradient, (d/n0) sum_j (p_j - p_i) r w / r^2,
plus 2 p_i (d/n0) sum_j r w / r^2, which is zero there and, where neighbours crowd on one side,
pushes a particle of positive pressure away from them (the negative pressure is clamped). The
literal CMPS form of Khayyer & Gotoh (2008), (p_i + p_j) - (p^_i + p^_j), was tried first: on a
linear field p^ is p shifted by a constant and the gradient vanishes (a still tank's bottom read
0.6-2.7 rho g h).
"""
from numba import njit, prange

from ..kernels import DIM
from ...particles import DUMMY, FLUID


@njit(cache=True, parallel=True)
def pressure_gradient(x, y, p, kind, n_rows, ptr, idx, n0, with_dummies, gx, gy, w_pair):
    """<grad p>_i = (d/n0) sum_j (p_i + p_j) r_ij w_ij / |r_ij|^2 over the fluid and wall neighbours
    (and dummies when they carry pressure). w_pair: the density pass's weights of these pairs."""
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
            f = (p[i] + p[j]) * w / (rx * rx + ry * ry)
            sx += f * rx
            sy += f * ry
        gx[i] = DIM / n0 * sx
        gy[i] = DIM / n0 * sy

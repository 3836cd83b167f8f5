"""The MPS weight function (Koshizuka & Oka 1996), w(r) = re/r - 1, a pair's distance and weight, and
the constants n0, lambda and the neighbour count of the square lattice."""
import numpy as np
from numba import njit

DIM = 2


@njit(cache=True, inline="always")
def weight(r, re):
    """w(r) = re/r - 1 for 0 < r <= re, else 0. Past re, a = re/r - 1 <= 0, and (a + |a|)/2 is 0
    there and a (exactly) inside, with no branch: a neighbour list at a larger radius puts pairs on
    both sides of re in no order, and a branch on r > re (numba keeps `if` and `max` as branches)
    mispredicts on them (docs/performance.md, "The radii")."""
    if r <= 0.0:
        return 0.0
    a = re / r - 1.0
    return 0.5 * (a + abs(a))


def lattice_constants(re_over_l0, l0=1.0):
    """n0 and lambda of an interior particle of the square lattice of spacing l0."""
    m = int(np.ceil(re_over_l0)) + 1
    i, j = np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1))
    r = np.hypot(i, j).ravel() * l0
    r = r[(r > 0) & (r <= re_over_l0 * l0 * (1 + 1e-12))]
    w = re_over_l0 * l0 / r - 1.0
    return float(w.sum()), float((w * r * r).sum() / w.sum())


def lattice_count(re_over_l0):
    """Neighbours of an interior point of the square lattice within re (units of l0)."""
    m = int(np.ceil(re_over_l0)) + 1
    i, j = np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1))
    r = np.hypot(i, j)
    return int(np.sum((r > 0) & (r <= re_over_l0 * (1 + 1e-12))))


@njit(cache=True, inline="always")
def dist(x, y, i, j):
    dx = x[j] - x[i]
    dy = y[j] - y[i]
    return np.sqrt(dx * dx + dy * dy)


@njit(cache=True, inline="always")
def pair_weight(x, y, i, j, k, re, w_pair):
    """(w, r) of pair k = (i, j) at radius re: the density pass's weight when w_pair holds them (its
    radius is re; then r = re / (w + 1), no second distance pass), else computed here."""
    if w_pair.size > 0:
        w = w_pair[k]
        return w, (re / (w + 1.0) if w > 0.0 else np.inf)
    r = dist(x, y, i, j)
    return weight(r, re), r

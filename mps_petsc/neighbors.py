"""Cell-linked neighbour search into a CSR neighbour list.

Rows are the owned particles 0..n_rows-1, columns any particle (owned or ghost). The list is
built with the largest radius in use; each kernel filters pairs by its own radius, so one search
serves number density, the PPE, the gradient and the next step's viscous term.

Cells are half the radius wide (a 5 x 5 block is scanned: 6.25 re^2 of candidates against 9 re^2
with cells of re), and each row is written once into a slot of fixed capacity, then compacted:
one distance pass instead of a count pass and a fill pass. Rows are independent, so the scan runs
in numba threads (`prange`); the result does not depend on the thread count.
"""
import numpy as np
from numba import njit, prange

from .scratch import Scratch

SPLIT = 2  # cells per radius


@njit(cache=True)
def _bin(x, y, h, xmin, ymin, ncx, ncy):
    n = x.size
    cell = np.empty(n, np.int64)
    for k in range(n):
        ix = min(max(int((x[k] - xmin) / h), 0), ncx - 1)
        iy = min(max(int((y[k] - ymin) / h), 0), ncy - 1)
        cell[k] = iy + ix * ncy   # column by column: a long flume keeps neighbours close
    # counting sort: particles of cell c are order[start[c]:start[c+1]], in index order
    start = np.zeros(ncx * ncy + 1, np.int64)
    for k in range(n):
        start[cell[k] + 1] += 1
    for c in range(ncx * ncy):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int32)
    for k in range(n):
        order[fill[cell[k]]] = k
        fill[cell[k]] += 1
    return cell, start, order


@njit(cache=True, parallel=True)
def _scan(x, y, n_rows, radius, cell, start, order, ncx, ncy, active, cap, slots, count):
    """Neighbours of row i into slots[i, :cap]; count[i] is the true count (> cap: overflow)."""
    r2max = radius * radius
    for i in prange(n_rows):
        if not active[i]:
            count[i] = 0
            continue
        ci = cell[i]
        cy = ci % ncy
        cx = ci // ncy
        xi = x[i]
        yi = y[i]
        cnt = 0
        for xx in range(max(cx - SPLIT, 0), min(cx + SPLIT + 1, ncx)):
            column = xx * ncy
            for c in range(column + max(cy - SPLIT, 0), column + min(cy + SPLIT + 1, ncy)):
                for k in range(start[c], start[c + 1]):
                    j = order[k]
                    dx = x[j] - xi
                    dy = y[j] - yi
                    if dx * dx + dy * dy <= r2max and j != i:
                        if cnt < cap:
                            slots[i, cnt] = j
                        cnt += 1
        count[i] = cnt


@njit(cache=True, parallel=True)
def _compact(slots, count, ptr, idx):
    for i in prange(count.size):
        a = ptr[i]
        for k in range(count[i]):
            idx[a + k] = slots[i, k]


def cell_order(x, y, h, x0, y0, y1):
    """Stable order of particles by cell of a fixed grid (column by column, as a search scans them): with
    particles stored in this order, a row's neighbours come out nearly sorted, and neighbours sit
    close in memory."""
    ncy = int((y1 - y0) / h) + 1
    key = np.floor((x - x0) / h).astype(np.int64) * ncy + np.clip(((y - y0) / h).astype(np.int64), 0, ncy - 1)
    return np.argsort(key, kind="stable")


class NeighborSearch:
    """Builds neighbour lists of one radius, remembering the row capacity that sufficed."""

    def __init__(self, radius, origin=(0.0, 0.0)):
        self.radius, self.origin = radius, origin  # cells on a grid through origin, as cell_order
        self.cell = radius / SPLIT * (1.0 + 1e-9)
        self.cap = 16
        self.scratch = Scratch()  # the list returned is valid until the next search

    def __call__(self, x, y, n_rows, active=None):
        """CSR (ptr, idx) of all j != i with |r_j - r_i| <= radius, for rows i < n_rows; rows where
        `active` is false stay empty (particles that need no neighbours, such as dummies)."""
        n = x.size
        ptr = np.zeros(n_rows + 1, np.int64)
        if n == 0 or n_rows == 0:
            return ptr, np.zeros(0, np.int32)
        h = self.cell
        ox, oy = self.origin
        xmin = ox + np.floor((x.min() - ox) / h) * h
        ymin = oy + np.floor((y.min() - oy) / h) * h
        ncx = int((x.max() - xmin) / h) + 1
        ncy = int((y.max() - ymin) / h) + 1
        cell, start, order = _bin(x, y, h, xmin, ymin, ncx, ncy)
        active = np.ones(n_rows, np.bool_) if active is None else np.ascontiguousarray(active[:n_rows], np.bool_)
        count = np.zeros(n_rows, np.int64)
        while True:
            slots = self.scratch.get("slots", n_rows * self.cap, np.int32).reshape(n_rows, self.cap)
            _scan(x, y, n_rows, self.radius, cell, start, order, ncx, ncy, active, self.cap, slots, count)
            most = int(count.max())
            if most <= self.cap:
                break
            self.cap = most + most // 8  # compressed water: grow with some room, rescan once
        np.cumsum(count, out=ptr[1:])
        idx = self.scratch.get("idx", ptr[-1], np.int32)
        _compact(slots, count, ptr, idx)
        return ptr, idx


def neighbor_list(x, y, n_rows, radius, active=None):
    """One-off search (tests, tools); the time loop keeps a NeighborSearch."""
    return NeighborSearch(radius)(x, y, n_rows, active)

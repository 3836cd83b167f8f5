"""Cell-linked neighbour search into a CSR neighbour list.

Rows are the owned particles 0..n_rows-1, columns any particle (owned or ghost). The list is
built with the largest radius in use; each kernel filters pairs by its own radius, so one search
serves number density, the PPE, the gradient and the next step's viscous term.

Cells are half the radius wide (a 5 x 5 block is scanned: 6.25 re^2 of candidates against 9 re^2
with cells of re). A counting sort by cell copies the coordinates into cell order, so the scan
reads a column's five cells as one contiguous run. Rows are written one after the other with at
most a fixed capacity each: one distance pass, no count pass. Threads (`prange`) take contiguous
chunks of rows and write from the chunk's worst-case offset, then the chunks close up: with one
thread the list is written in place. The result does not depend on the thread count.
"""
import numpy as np
import numba
from numba import njit, prange

from .scratch import Scratch, chunks, close_gaps

SPLIT = 2  # cells per radius


@njit(cache=True)
def _bin(x, y, h, xmin, ymin, ncx, ncy, cell, start, order, xs, ys):
    """Counting sort by cell: particles of cell c are order[start[c]:start[c+1]], in index order;
    xs, ys get their coordinates in that order, so a scan reads them contiguously."""
    n = x.size
    cells = ncx * ncy
    start[:] = 0
    for k in range(n):
        ix = min(max(int((x[k] - xmin) / h), 0), ncx - 1)
        iy = min(max(int((y[k] - ymin) / h), 0), ncy - 1)
        c = iy + ix * ncy   # column by column: a long flume keeps neighbours close
        cell[k] = c
        start[c] += 1
    for c in range(1, cells):  # start[c]: where cell c ends
        start[c] += start[c - 1]
    for k in range(n - 1, -1, -1):  # filled from the ends down: start[c] ends where cell c begins
        c = cell[k]
        f = start[c] - 1
        order[f] = k
        xs[f] = x[k]
        ys[f] = y[k]
        start[c] = f
    start[cells] = n


@njit(cache=True, parallel=True)
def _scan(x, y, xs, ys, radius, cell, start, order, ncx, ncy, active, cap, bounds, out, count):
    """Neighbours of the rows of chunk c (rows bounds[c]..bounds[c+1]), written one row after the
    other from out[bounds[c] * cap]: with one chunk, out is the CSR itself. count[i] is the true
    count (>= cap: the row is cut short, and its writes reach into the next row's room, one slot
    past the last row's at most; such a scan is done again)."""
    r2max = radius * radius
    for c in prange(bounds.size - 1):
        pos = bounds[c] * cap
        for i in range(bounds[c], bounds[c + 1]):
            cnt = 0
            if active[i]:
                ci = cell[i]
                cy = ci % ncy
                cx = ci // ncy
                xi = x[i]
                yi = y[i]
                y_lo = max(cy - SPLIT, 0)
                y_hi = min(cy + SPLIT + 1, ncy)
                for xx in range(max(cx - SPLIT, 0), min(cx + SPLIT + 1, ncx)):
                    column = xx * ncy
                    for k in range(start[column + y_lo], start[column + y_hi]):  # cells in a column are contiguous
                        # every candidate is written and only a neighbour moves the row on: half the
                        # candidates are out of reach in no order, a branch on it mispredicts
                        dx = xs[k] - xi
                        dy = ys[k] - yi
                        j = order[k]
                        out[pos + min(cnt, cap)] = j
                        cnt += (dx * dx + dy * dy <= r2max) & (j != i)
            count[i] = cnt
            pos += min(cnt, cap)


class NeighborSearch:
    """Builds neighbour lists of one radius, remembering the row capacity that sufficed."""

    def __init__(self, radius, origin=(0.0, 0.0)):
        self.radius, self.origin = radius, origin  # cells on a grid through origin
        self.cell = radius / SPLIT * (1.0 + 1e-9)
        self.cap = 16
        self.chunks = None  # chunks of rows: one per numba thread unless set
        self.scratch = Scratch()  # the list returned is valid until the next search

    def _bin(self, x, y):
        """Every particle's cell on the grid through `origin`, and the counting sort by cell."""
        n, h = x.size, self.cell
        ox, oy = self.origin
        xmin = ox + np.floor((x.min() - ox) / h) * h
        ymin = oy + np.floor((y.min() - oy) / h) * h
        ncx = int((x.max() - xmin) / h) + 1
        ncy = int((y.max() - ymin) / h) + 1
        get = self.scratch.get
        cell, start, order = get("cell", n, np.int64), get("start", ncx * ncy + 1, np.int64), get("order", n, np.int32)
        xs, ys = get("xs", n, np.float64), get("ys", n, np.float64)
        _bin(x, y, h, xmin, ymin, ncx, ncy, cell, start, order, xs, ys)
        return cell, start, order, xs, ys, ncx, ncy

    def cell_order(self, x, y):
        """Stable order of the particles by cell, column by column, as the search scans them: with
        particles stored in this order a row's neighbours come out in index order (PPE rows need no
        sort), and neighbours sit close in memory."""
        return self._bin(x, y)[2].astype(np.int64) if x.size else np.zeros(0, np.int64)

    def __call__(self, x, y, n_rows, active=None):
        """CSR (ptr, idx) of all j != i with |r_j - r_i| <= radius, for rows i < n_rows; rows where
        `active` is false stay empty (particles that need no neighbours, such as dummies)."""
        ptr = np.zeros(n_rows + 1, np.int64)
        if x.size == 0 or n_rows == 0:
            return ptr, np.zeros(0, np.int32)
        cell, start, order, xs, ys, ncx, ncy = self._bin(x, y)
        if active is not None and active.size < n_rows:  # the scan reads it unchecked
            raise ValueError(f"active has {active.size} entries for {n_rows} rows")
        active = np.ones(n_rows, np.bool_) if active is None else np.ascontiguousarray(active[:n_rows], np.bool_)
        count = np.zeros(n_rows, np.int64)
        bounds = chunks(n_rows, self.chunks or numba.get_num_threads())
        while True:
            out = self.scratch.get("idx", n_rows * self.cap + 1, np.int32)
            _scan(x, y, xs, ys, self.radius, cell, start, order, ncx, ncy, active, self.cap, bounds, out, count)
            most = int(count.max())
            if most < self.cap:   # a full row may have written into the next chunk's room
                break
            self.cap = most + most // 8 + 1  # compressed water: grow with some room, rescan once
        np.cumsum(count, out=ptr[1:])
        close_gaps((out,), bounds, bounds * self.cap, ptr[bounds])
        return ptr, out[:ptr[-1]]


def neighbor_list(x, y, n_rows, radius, active=None):
    """One-off search (tests, tools); the time loop keeps a NeighborSearch."""
    return NeighborSearch(radius)(x, y, n_rows, active)

"""MPS particle operators (Koshizuka & Oka 1996) as numba kernels over flat arrays.

Every kernel computes rows i < n_rows (owned particles) from a CSR neighbour list whose columns
may be ghosts; it filters neighbours by its own radius. No MPI here.
"""
import numpy as np
from numba import njit, prange

from ..particles import FLUID, DUMMY

DIM = 2


@njit(cache=True, inline="always")
def weight(r, re):
    """w(r) = re/r - 1 for 0 < r <= re, else 0."""
    if r <= 0.0 or r > re:
        return 0.0
    return re / r - 1.0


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
def _dist(x, y, i, j):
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
    r = _dist(x, y, i, j)
    return weight(r, re), r


@njit(cache=True, parallel=True)
def number_density(x, y, kind, n_rows, ptr, idx, re, out, wet, w_pair):
    """n_i = sum_j w_ij over all kinds; wet[i] = 1 where a fluid particle is within re (a wetted wall).
    w_pair[k] keeps w of pair k (idx order): the PPE and the gradient at these positions reuse it."""
    for i in prange(n_rows):
        s = 0.0
        touched = 0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            r = _dist(x, y, i, j)
            w = weight(r, re)
            w_pair[k] = w
            s += w
            if kind[j] == FLUID and r <= re:
                touched = 1
        out[i] = s
        wet[i] = touched


@njit(cache=True, parallel=True)
def viscous_acceleration(x, y, u, v, kind, n_rows, ptr, idx, re, coef, nu, ax, ay):
    """nu <lap u>_i for fluid rows (both components in one pass), 0 elsewhere, with
    <lap f>_i = coef * sum_j (f_j - f_i) w_ij, coef = 2d/(lambda n0), over all kinds."""
    for i in prange(n_rows):
        su = 0.0
        sv = 0.0
        if kind[i] == FLUID:
            for k in range(ptr[i], ptr[i + 1]):
                j = idx[k]
                w = weight(_dist(x, y, i, j), re)
                su += (u[j] - u[i]) * w
                sv += (v[j] - v[i]) * w
        ax[i] = nu * coef * su
        ay[i] = nu * coef * sv


@njit(cache=True, parallel=True)
def explicit_step(x, y, u, v, kind, n_rows, ax, ay, gx, gy, dt):
    """u* = u + dt (a_visc + g); r* = r + dt u*, for fluid rows."""
    for i in prange(n_rows):
        if kind[i] != FLUID:
            continue
        u[i] += dt * (ax[i] + gx)
        v[i] += dt * (ay[i] + gy)
        x[i] += dt * u[i]
        y[i] += dt * v[i]


@njit(cache=True, parallel=True)
def collision(x, y, u, v, kind, n_rows, ptr, idx, dist, wall_dist, restitution, dt, parts):
    """Koshizuka's collision model: a fluid particle closer than `dist` to another fluid particle (or
    `wall_dist` to a wall or dummy particle: above l0/2 it cannot slip between two of them) and approaching it
    loses the approaching part of the relative normal velocity, (1+e)/2 of it against a fluid
    particle (equal masses), (1+e) of it against a wall. Jacobi form: velocities before the
    correction are read, so the result does not depend on the particle order (or rank count).

    parts (4, >= n_rows): each row's velocity change split by encounter, [du, dv] against walls and
    dummies, then [du, dv] against fluid; every row writes only its own column (no shared sums).
    The velocity update itself is the sum of both, accumulated as before."""
    du = np.zeros(n_rows)
    dv = np.zeros(n_rows)
    reach2 = max(dist, wall_dist) ** 2
    for i in prange(n_rows):
        wu = 0.0
        wv = 0.0
        fu = 0.0
        fv = 0.0
        if kind[i] == FLUID:
            for k in range(ptr[i], ptr[i + 1]):
                j = idx[k]
                rx = x[j] - x[i]
                ry = y[j] - y[i]
                r2 = rx * rx + ry * ry
                if r2 >= reach2:   # most neighbours: no square root
                    continue
                r = np.sqrt(r2)
                if r >= (dist if kind[j] == FLUID else wall_dist) or r <= 0.0:
                    continue
                ex = rx / r
                ey = ry / r
                vn = (u[i] - u[j]) * ex + (v[i] - v[j]) * ey  # > 0: approaching
                if vn <= 0.0:
                    continue
                f = (1.0 + restitution) * (0.5 if kind[j] == FLUID else 1.0) * vn
                du[i] -= f * ex
                dv[i] -= f * ey
                if kind[j] == FLUID:
                    fu -= f * ex
                    fv -= f * ey
                else:
                    wu -= f * ex
                    wv -= f * ey
        parts[0, i] = wu
        parts[1, i] = wv
        parts[2, i] = fu
        parts[3, i] = fv
    for i in prange(n_rows):
        u[i] += du[i]
        v[i] += dv[i]
        x[i] += dt * du[i]
        y[i] += dt * dv[i]


@njit(cache=True, parallel=True)
def ppe_rows(x, y, kind, rows, ptr, idx, re, coef, col, solved, shift, dirichlet_diag, lo, hi, bounds, base,
             dcols, dvals, dcount, ocols, ovals, ocount, w_pair):
    """Rows of -lap p = rhs, split as PETSc's MPIAIJ wants them: columns this rank owns, [lo, hi),
    in local numbering (dcols), the others in global numbering (ocols), each part sorted. Row r is
    particle rows[r], with dcount[r] and ocount[r] entries; the rows of chunk c (bounds[c] to
    bounds[c+1]) are written one after the other from base[c] in both parts.

    A solved row: -<lap p>_i = coef * sum_j w_ij (p_i - p_j) over pressure-carrying neighbours
    (fluid and wall); a neighbour on the free surface (p = 0) adds to the diagonal only. A
    free-surface row is the Dirichlet row p_i = 0 (diagonal only), so the matrix stays symmetric
    and the same size from step to step; `shift` (relative) keeps a cluster without any p = 0
    neighbour non-singular. w_pair: the pair weights at radius re if the density pass has them
    (same radius), else empty.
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
                for k in range(ptr[i], ptr[i + 1]):
                    j = idx[k]
                    if kind[j] == DUMMY:
                        continue
                    w = w_pair[k] if reuse else weight(_dist(x, y, i, j), re)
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


@njit(cache=True, parallel=True)
def correct(x, y, u, v, kind, gx, gy, n_rows, dt, rho):
    """u' = -(dt/rho) grad p; u += u'; r += dt u' for fluid rows."""
    for i in prange(n_rows):
        if kind[i] != FLUID:
            continue
        du = -dt / rho * gx[i]
        dv = -dt / rho * gy[i]
        u[i] += du
        v[i] += dv
        x[i] += dt * du
        y[i] += dt * dv


@njit(cache=True)
def health(x, y, u, v, p, kind, n_rows, xb, yb, x0, x1, y0, y1, dt, l0, out, where):
    """The step's checks in one pass over the owned rows: out = [any non-finite value, any particle
    moving more than l0 in a step, any fluid particle outside [x0, x1] x [y0, y1], the fastest
    finite speed, the largest squared displacement from (xb, yb)]; where = the particle of each
    check (the first non-finite, the fastest, the first outside), -1 for none."""
    bad = 0.0
    fast = 0.0
    gone = 0.0
    top = -1.0
    moved = 0.0
    where[:] = -1
    for i in range(n_rows):
        if not (np.isfinite(x[i]) and np.isfinite(y[i]) and np.isfinite(u[i]) and np.isfinite(v[i])
                and np.isfinite(p[i])):
            if bad == 0.0:
                where[0] = i
            bad = 1.0
            continue
        s = np.hypot(u[i], v[i])
        if s > top:
            top = s
            where[1] = i
        if kind[i] == FLUID and (x[i] < x0 or x[i] > x1 or y[i] < y0 or y[i] > y1) and gone == 0.0:
            gone = 1.0
            where[2] = i
        moved = max(moved, (x[i] - xb[i]) ** 2 + (y[i] - yb[i]) ** 2)
    if top * dt > l0:
        fast = 1.0
    else:
        where[1] = -1
    out[0] = bad
    out[1] = fast
    out[2] = gone
    out[3] = max(top, 0.0)
    out[4] = moved

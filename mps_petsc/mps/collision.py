"""The collision guard: Koshizuka's model for particles closer than a set distance, and the
separation of fluid pairs that overlap all the same."""
import numpy as np
from numba import njit, prange

from ..particles import FLUID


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
def close_pair_shifts(x, y, kind, n_rows, ptr, idx, gap, gid, shift, wall_gap=0.0):
    """Moves that open every fluid pair closer than `gap` to `gap`: each partner goes half the
    shortfall along their line (so the pair's centre stays put). Particles cannot overlap, but at a
    Courant number near 1 a splash particle can run into the water's top row within one step, where
    the weight's 1/r singularity would then turn the pair into a pressure spike. Jacobi form on the
    positions as given (the same on every rank, ghosts included); coincident particles part along x,
    the lower gid to the left. A fluid particle closer than `wall_gap` to a wall or dummy particle
    moves the whole shortfall away from it (collision.wall_separation): in the paper's flume a surface
    particle driven into the wall face at 3 m/s came within 0.25 l0 of the wall's particles and was
    thrown up at 56 m/s. shift (3, >= n_rows): dx, dy and 1 where a row moved."""
    g2 = gap * gap
    for i in prange(n_rows):
        sx = 0.0
        sy = 0.0
        moved = 0.0
        if kind[i] == FLUID:
            for k in range(ptr[i], ptr[i + 1]):
                j = idx[k]
                rx = x[j] - x[i]
                ry = y[j] - y[i]
                r2 = rx * rx + ry * ry
                if kind[j] != FLUID:
                    # a wall or dummy particle closer than wall_gap: the fluid particle takes all of it
                    if r2 < wall_gap * wall_gap and r2 > 0.0:
                        r = np.sqrt(r2)
                        sx -= (wall_gap - r) * rx / r
                        sy -= (wall_gap - r) * ry / r
                        moved = 1.0
                    continue
                if r2 >= g2:
                    continue
                r = np.sqrt(r2)
                if r > 0.0:
                    ex = rx / r
                    ey = ry / r
                else:
                    ex = 1.0 if gid[i] < gid[j] else -1.0
                    ey = 0.0
                h = 0.5 * (gap - r)
                sx -= h * ex
                sy -= h * ey
                moved = 1.0
        shift[0, i] = sx
        shift[1, i] = sy
        shift[2, i] = moved
